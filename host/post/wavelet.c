#include "wavelet.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gis_db10.h"

#define F GIS_DB10_LEN

int wv_max_level(size_t n)
{
    int lev = 0;
    if (n < F - 1) {
        return 0;
    }
    /* floor(log2(n / (F − 1))) without floating-point edge effects */
    while (((size_t)(F - 1) << (lev + 1)) <= n) {
        ++lev;
    }
    return lev;
}

/* Half-sample symmetric extension: index m of the extended signal mapped into [0, n). */
static size_t sym_index(long m, size_t n)
{
    const long p = 2 * (long)n;
    long r = m % p;
    if (r < 0) {
        r += p;
    }
    return (size_t)(r < (long)n ? r : p - 1 - r);
}

/* Sample m of the extended signal. Symmetric: half-sample reflection. Periodization:
 * an odd n is padded with its last sample to n' = n + 1, then the signal repeats. */
static double extended(const double *x, size_t n, wv_mode mode, long m)
{
    if (mode == WV_SYMMETRIC) {
        return x[sym_index(m, n)];
    } else {
        const long np = (long)(n + (n % 2));
        long k = m % np;
        if (k < 0) {
            k += np;
        }
        return (size_t)k < n ? x[k] : x[n - 1];
    }
}

/* One analysis step: approximation a and detail d of x (n samples),
 * c[o] = Σ_j f[j] x_ext[first + 2o − j] with first = 1 and floor((n + F − 1)/2) outputs
 * (symmetric), or first = F/2 and ceil(n/2) outputs (periodization). */
static int dwt_step(const double *x, size_t n, wv_mode mode, double **a, double **d, size_t *len)
{
    const size_t m = mode == WV_SYMMETRIC ? (n + F - 1) / 2 : (n + (n % 2)) / 2;
    const long first = mode == WV_SYMMETRIC ? 1 : F / 2;
    size_t o;
    int j;
    *a = malloc(m * sizeof(double));
    *d = malloc(m * sizeof(double));
    if (!*a || !*d) {
        free(*a); /* one of them may have been allocated */
        free(*d);
        *a = *d = NULL;
        return -1;
    }
    for (o = 0; o < m; ++o) {
        double sa = 0.0;
        double sd = 0.0;
        for (j = 0; j < F; ++j) {
            const double v = extended(x, n, mode, first + 2 * (long)o - j);
            sa += gis_db10_dec_lo[j] * v;
            sd += gis_db10_dec_hi[j] * v;
        }
        (*a)[o] = sa;
        (*d)[o] = sd;
    }
    *len = m;
    return 0;
}

/* One synthesis step from a and d (m coefficients each) into y. Symmetric: the 'valid'
 * part of the full convolution of the zero-upsampled coefficients, 2m − F + 2 samples
 * from index F − 2. Periodization: circular, 2m samples, shifted by F/2 − 1. */
static size_t idwt_step(const double *a, const double *d, size_t m, wv_mode mode, double *y)
{
    size_t k;
    if (mode == WV_SYMMETRIC) {
        const size_t len = 2 * m - F + 2;
        for (k = 0; k < len; ++k) {
            /* full[idx] = Σ_j rec[j] u[idx − j], u[2i] = c[i]; idx = k + F − 2 */
            const long idx = (long)k + F - 2;
            double s = 0.0;
            int j;
            for (j = (int)(idx % 2); j < F; j += 2) {
                const long i2 = idx - j;
                if (i2 >= 0 && i2 / 2 < (long)m) {
                    s += gis_db10_rec_lo[j] * a[i2 / 2] + gis_db10_rec_hi[j] * d[i2 / 2];
                }
            }
            y[k] = s;
        }
        return len;
    } else {
        const long mm = (long)(2 * m);
        for (k = 0; k < 2 * m; ++k) {
            const long idx = ((long)k + F / 2 - 1) % mm;
            double s = 0.0;
            int j;
            for (j = 0; j < F; ++j) {
                long i2 = (idx - j) % mm;
                if (i2 < 0) {
                    i2 += mm;
                }
                if (i2 % 2 == 0) {
                    s += gis_db10_rec_lo[j] * a[i2 / 2] + gis_db10_rec_hi[j] * d[i2 / 2];
                }
            }
            y[k] = s;
        }
        return 2 * m;
    }
}

int wv_wavedec(const double *x, size_t n, int levels, wv_mode mode, wv_coeffs *out)
{
    double *cur = NULL;
    size_t cur_n = n;
    int lev;
    memset(out, 0, sizeof *out);
    if (levels < 1 || levels > WV_MAX_LEVELS || n < 2) {
        return -1;
    }
    out->levels = levels;
    out->n_signal = n;
    for (lev = 0; lev < levels; ++lev) {
        double *a;
        double *d;
        size_t m;
        if (dwt_step(lev == 0 ? x : cur, cur_n, mode, &a, &d, &m) != 0) {
            free(cur);
            wv_free(out);
            return -1;
        }
        free(cur);
        cur = a;
        cur_n = m;
        out->c[levels - lev] = d; /* cD_{lev+1} at position levels − lev */
        out->len[levels - lev] = m;
    }
    out->c[0] = cur;
    out->len[0] = cur_n;
    return 0;
}

int wv_waverec(const wv_coeffs *c, wv_mode mode, double *y)
{
    size_t cap = 2 * c->n_signal + 4 * F;
    double *a = malloc(cap * sizeof(double));
    double *b = malloc(cap * sizeof(double));
    size_t an = c->len[0];
    int k;
    if (!a || !b) {
        free(a);
        free(b);
        return -1;
    }
    memcpy(a, c->c[0], an * sizeof(double));
    for (k = 1; k <= c->levels; ++k) {
        const size_t dn = c->len[k];
        double *t;
        if (an == dn + 1) {
            an = dn; /* as waverec: an approximation one longer than its detail is trimmed */
        }
        if (an != dn) {
            free(a);
            free(b);
            return -1;
        }
        an = idwt_step(a, c->c[k], dn, mode, b);
        t = a;
        a = b;
        b = t;
    }
    if (an < c->n_signal) {
        free(a);
        free(b);
        return -1;
    }
    memcpy(y, a, c->n_signal * sizeof(double));
    free(a);
    free(b);
    return 0;
}

int wv_copy(const wv_coeffs *src, wv_coeffs *dst)
{
    int k;
    *dst = *src;
    for (k = 0; k <= src->levels; ++k) {
        dst->c[k] = malloc(src->len[k] * sizeof(double));
        if (!dst->c[k]) {
            dst->levels = k - 1;
            wv_free(dst);
            return -1;
        }
        memcpy(dst->c[k], src->c[k], src->len[k] * sizeof(double));
    }
    return 0;
}

void wv_free(wv_coeffs *c)
{
    int k;
    for (k = 0; k <= c->levels && k <= WV_MAX_LEVELS; ++k) {
        free(c->c[k]);
        c->c[k] = NULL;
    }
    c->levels = 0;
}
