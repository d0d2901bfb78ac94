/* Mallat pyramid with Daubechies db10 (docs/design.md §6), the same conventions as PyWavelets'
 * wavedec/waverec for the modes 'symmetric' (half-sample symmetric extension) and
 * 'periodization'. Host only: heap allocation. */
#ifndef GIS_HOST_WAVELET_H
#define GIS_HOST_WAVELET_H

#include <stddef.h>

typedef enum { WV_SYMMETRIC = 0, WV_PERIODIZATION = 1 } wv_mode;

#define WV_MAX_LEVELS 32

/* Coefficients [cA_n, cD_n, ..., cD_1] as wavedec returns them. */
typedef struct {
    int levels;
    size_t n_signal;
    size_t len[WV_MAX_LEVELS + 1]; /* len[0]: cA_n, len[k]: cD_{n+1-k} */
    double *c[WV_MAX_LEVELS + 1];
} wv_coeffs;

/* PyWavelets' dwt_max_level: floor(log2(n / (filter_length − 1))), 0 if n is too short. */
int wv_max_level(size_t n);

/* Decompose x (n samples) into levels; 0 ok, −1 on bad arguments or memory. */
int wv_wavedec(const double *x, size_t n, int levels, wv_mode mode, wv_coeffs *out);

/* Reconstruct into y (n_signal samples; waverec's output trimmed to the input length). */
int wv_waverec(const wv_coeffs *c, wv_mode mode, double *y);

/* Deep copy. */
int wv_copy(const wv_coeffs *src, wv_coeffs *dst);

void wv_free(wv_coeffs *c);

#endif
