/* Streaming reader of the project's CSV files (DESIGN.md §7): '#' comment lines
 * (key=value metadata allowed), a header of column names, then rows of numbers.
 * One row is held at a time, so files of any length are read in constant memory. */
#ifndef GIS_HOST_CSV_READ_H
#define GIS_HOST_CSV_READ_H

#include <stdio.h>

#define CSV_MAX_COLUMNS 64
#define CSV_MAX_NAME 48

typedef struct {
    FILE *fp;
    const char *path;
    long line;                 /* 1-based number of the line last read */
    char *buf;                 /* the line last read */
    size_t cap;
    int ncols;
    char names[CSV_MAX_COLUMNS][CSV_MAX_NAME];
    char format[64];           /* value of a "# format=" comment, "" if none */
    long field_pos[CSV_MAX_COLUMNS]; /* 1-based character column of each field, last row */
    long size_bytes;           /* file size for progress, -1 if unknown */
    long offset_bytes;         /* bytes read so far */
} csv_reader;

/* Open path and read up to the header. On error writes a message naming file:line
 * into err and returns -1. */
int csv_open(csv_reader *rd, const char *path, char *err, size_t errlen);

/* Index of column name, or -1. */
int csv_column(const csv_reader *rd, const char *name);

/* Read the next row into values[ncols]. An empty field is NaN and has empty[i] = 1.
 * Returns 1 for a row, 0 at end of file, -1 on error (message in err with
 * file:line:column, the column being the 1-based character position of the field). */
int csv_next(csv_reader *rd, double *values, unsigned char *empty, char *err, size_t errlen);

void csv_close(csv_reader *rd);

#endif
