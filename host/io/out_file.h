/* Output files that are never left half-written: data go to a temporary file beside the
 * target, which is renamed over it only when everything was written and flushed. */
#ifndef GIS_HOST_OUT_FILE_H
#define GIS_HOST_OUT_FILE_H

#include <stddef.h>
#include <stdio.h>

typedef struct {
    FILE *fp;
    char final_path[4096];
    char tmp_path[4200];
} out_file;

/* 0 ok, -1 with message. */
int out_open(out_file *of, const char *path, char *err, size_t errlen);
/* Flush, close and rename; 0 ok, -1 with message (the temporary is removed). */
int out_commit(out_file *of, char *err, size_t errlen);
/* Close and remove the temporary (after an error). */
void out_abort(out_file *of);

/* Commit, with lines (each ending in a newline) inserted before the first line of the
 * temporary that does not start with '#': a header's last lines, known only once the data
 * are written. The data are copied once into a second temporary. 0 ok, -1 with message
 * (both temporaries removed). */
int out_commit_with_header(out_file *of, const char *lines, char *err, size_t errlen);

/* Begin rewriting of (a temporary written through its FILE*) into a new temporary for
 * out_path, merged, with columns appended to its rows: of is reread from its start, and
 * its header (the '#' lines and the column line after them) copied to merged. Then read
 * the data rows from of->fp, write them to merged, out_abort(of) and keep merged. 0, or −1
 * with the message (merged not left open). */
int out_rewrite_begin(out_file *of, out_file *merged, const char *out_path, char *err,
                      size_t errlen);

/* 1 when out_path names an existing file that is the same file (device and inode, so
 * links and other spellings count) as one of the n inputs (NULL entries skipped): writing
 * it would replace the user's input. */
int out_is_an_input(const char *out_path, const char *const *inputs, int n);

/* Append the shortest text that reads back as v to within 1e-12 relative
 * ("%.12e"-like, 13 significant digits; "nan", "inf"). Returns chars written. */
int out_format_real(char *buf, double v);

/* Write a non-negative integer in decimal; returns chars written (buf: 21 bytes). */
int out_format_count(char *buf, unsigned long long v);

/* Append a time split into whole seconds and a fraction in [0, 1) (csv_split_time) with
 * its digits: the whole seconds as an integer, then up to 12 decimals (1 ps), trailing
 * zeros dropped. buf needs 40 bytes. Returns chars written. */
int out_format_time(char *buf, long long sec, double frac);

#endif
