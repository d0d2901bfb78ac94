/* Streaming reader of the project's CSV files (docs/design.md §7): '#' comment lines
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
    char time_base[32];        /* value of a "# time=" comment (gps-week-seconds,
                                  gps-seconds, ...), "" if none */
    long week;                 /* value of a "# week=" comment (GPS week), -1 if none */
    char meta[2048];           /* the "# key=value" comment lines, one per line ('\n'),
                                  for csv_meta; those past its size are not kept */
    int time_col;              /* column whose text is also split exactly (csv_split_time),
                                  -1 for none; set after csv_open */
    long data_offset;          /* byte offset of the first line after the header */
    int blank_sep;             /* 1: fields separated by blanks (a headerless text form,
                                  csv_open_kfgins), 0: by commas */
    long long time_sec;        /* s, whole seconds of that field in the last row */
    double time_frac;          /* s, its fraction, in [0, 1) */
} csv_reader;

/* Split a decimal number's text into whole seconds and a fraction without the rounding of
 * a double: "1449999999.123456789" keeps every digit (a double holds 2.4e-7 s there).
 * 0 ok, -1 not a number. */
int csv_split_time(const char *text, long long *sec, double *frac);

/* Open path and read up to the header. On error writes a message naming file:line
 * into err and returns -1. */
int csv_open(csv_reader *rd, const char *path, char *err, size_t errlen);

/* Open a KF-GINS IMU text file: no header, seven blank-separated columns per line (GPS
 * seconds of week, Δθ x y z in rad, Δv x y z in m/s, front-right-down), read as a
 * gis-imu/1 log of that GPS week with axes frd (columns t, dthx, dthy, dthz, dvx, dvy,
 * dvz). A first data line of another shape is refused naming the format. 0 ok; −1 with
 * the message in err. */
int csv_open_kfgins(csv_reader *rd, const char *path, long week, char *err, size_t errlen);

/* The value of a "# key=value" comment line (trimmed) into out: 1 found, 0 not. */
int csv_meta(const csv_reader *rd, const char *key, char *out, size_t len);

/* Index of column name, or -1. */
int csv_column(const csv_reader *rd, const char *name);

/* Read the next row into values[ncols]. An empty field is NaN and has empty[i] = 1.
 * Returns 1 for a row, 0 at end of file, -1 on error (message in err with
 * file:line:column, the column being the 1-based character position of the field). */
int csv_next(csv_reader *rd, double *values, unsigned char *empty, char *err, size_t errlen);

/* The first and last value of column col among the data rows, split as csv_split_time
 * does, read from the head and the tail of the file (a few kB whatever its length) through
 * a handle of its own, so that a long run can be refused before it starts. 0 ok; -1 when
 * either row cannot be read that way (the full read then reports the cause). */
int csv_time_span(const csv_reader *rd, int col, long long *first_sec, double *first_frac,
                  long long *last_sec, double *last_frac);

/* The mean interval (s) of column col over the first n + 1 data rows, read through a
 * handle of its own (the reader is not moved): the sampling interval of an IMU log, known
 * before the first epoch. 0 ok; −1 when fewer than two rows can be read that way. */
int csv_head_interval(const csv_reader *rd, int col, int n, double *interval);

void csv_close(csv_reader *rd);

#endif
