/* Read-ahead for csv_reader: a second thread parses rows (strtod is a third of gis run's
 * time) into a small ring of blocks while the caller filters and writes, so that the two
 * cores work in a pipeline. Rows come out in file order; errors arrive in order too. */
#ifndef GIS_HOST_CSV_PREFETCH_H
#define GIS_HOST_CSV_PREFETCH_H

#include <stddef.h>

#include "csv_read.h"

typedef struct {
    double v[CSV_MAX_COLUMNS];
    unsigned char empty[CSV_MAX_COLUMNS];
    long line;      /* 1-based line number in the file */
    long track_pos; /* 1-based character column of the tracked field on that line */
    long offset;    /* bytes read up to this row, for progress */
    long long time_sec; /* s, the reader's time_col split exactly (csv_split_time) */
    double time_frac;   /* s, in [0, 1) */
} csv_row;

typedef struct csv_prefetch csv_prefetch;

/* Start reading rd (header already read) in the background; track_col is the column
 * whose character position is kept per row. NULL if the thread cannot start. */
csv_prefetch *csv_prefetch_start(csv_reader *rd, int track_col);

/* Next row in *row (valid until the next call): 1 row, 0 end of file, −1 error (message,
 * with file:line:column, in err). */
int csv_prefetch_next(csv_prefetch *pf, const csv_row **row, char *err, size_t errlen);

/* Stop the reader (also mid-file), join it and free everything. */
void csv_prefetch_stop(csv_prefetch *pf);

#endif
