/* Row-by-row reader of the fixture CSV files (tests only: uses stdio). Works natively and
 * on the emulated Cortex-M7, where semihosting serves the files. */
#ifndef TFIXTURE_H
#define TFIXTURE_H

#include <stdio.h>

#define TFX_MAX_COLS 48

typedef struct {
    FILE *fp;
    int ncol;
    char names[TFX_MAX_COLS][24];
    double v[TFX_MAX_COLS];
    char scheme[32]; /* value of a "# scheme=" comment */
    char line[4096];
} tfx_csv;

int tfx_open(tfx_csv *c, const char *path); /* 0 ok */
int tfx_next(tfx_csv *c);                   /* 1 row, 0 end, -1 error */
int tfx_col(const tfx_csv *c, const char *name);
void tfx_close(tfx_csv *c);

#endif
