#include "denoise.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double threshold_one(double v, double lam, denoise_threshold k)
{
    if (k == DENOISE_HARD) {
        return fabs(v) > lam ? v : 0.0;
    }
    return v > lam ? v - lam : (v < -lam ? v + lam : 0.0);
}

/* z̃ = P(z): details of level k thresholded at lam[k], then reconstructed into out */
int denoise_reconstruct(const wv_coeffs *c, const double *lam, denoise_threshold kind,
                        wv_mode mode,
                       double *out)
{
    wv_coeffs t;
    int k;
    size_t i;
    int st;
    if (wv_copy(c, &t) != 0) {
        return -1;
    }
    for (k = 1; k <= t.levels; ++k) {
        for (i = 0; i < t.len[k]; ++i) {
            t.c[k][i] = threshold_one(t.c[k][i], lam[k], kind);
        }
    }
    st = wv_waverec(&t, mode, out);
    wv_free(&t);
    return st;
}

double denoise_phi(const double *z, const double *zt, size_t n)
{
    double dot = 0.0, nr = 0.0, nz = 0.0;
    size_t i;
    for (i = 0; i < n; ++i) {
        const double r = z[i] - zt[i];
        dot += r * zt[i];
        nr += r * r;
        nz += z[i] * z[i];
    }
    if (nr == 0.0 || nz == 0.0) {
        return 0.0;
    }
    return fabs(dot) / (sqrt(nr) * sqrt(nz));
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* median absolute deviation / 0.6745: the usual robust noise σ of a detail level */
double denoise_mad_sigma(const double *d, size_t n)
{
    double *t;
    double m;
    size_t i;
    if (n == 0) {
        return 0.0;
    }
    t = malloc(n * sizeof(double));
    if (t == NULL) {
        return 0.0;
    }
    for (i = 0; i < n; ++i) {
        t[i] = fabs(d[i]);
    }
    qsort(t, n, sizeof(double), cmp_double);
    m = n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
    free(t);
    return m / 0.6745;
}

static double max_abs(const double *d, size_t n)
{
    double m = 0.0;
    size_t i;
    for (i = 0; i < n; ++i) {
        m = fabs(d[i]) > m ? fabs(d[i]) : m;
    }
    return m;
}

/* SURE threshold for unit-variance data x (n values), soft thresholding */
double denoise_sure_threshold(const double *x, size_t n)
{
    double *a = malloc(n * sizeof(double));
    double best = 0.0, best_risk = INFINITY, cum = 0.0;
    size_t i;
    if (!a) {
        return 0.0;
    }
    for (i = 0; i < n; ++i) {
        a[i] = x[i] * x[i];
    }
    qsort(a, n, sizeof(double), cmp_double);
    for (i = 0; i < n; ++i) {
        /* λ² = a[i]: risk = n − 2 (i + 1) + Σ_{k≤i} a[k] + (n − i − 1) a[i] */
        double risk;
        cum += a[i];
        risk = (double)n - 2.0 * (double)(i + 1) + cum + (double)(n - i - 1) * a[i];
        if (risk < best_risk) {
            best_risk = risk;
            best = sqrt(a[i]);
        }
    }
    free(a);
    return best;
}

/* 4th-order Butterworth low-pass by the bilinear transform, as two biquads; applied
 * forward and backward (zero phase) over odd-reflection padding. */
int denoise_butterworth(const double *x, size_t n, double dt, double cutoff_s, double *y)
{
    const double fc = 1.0 / cutoff_s;
    const double wc = tan(3.14159265358979323846 * fc * dt); /* pre-warped */
    const double q[2] = {1.0 / (2.0 * cos(3.14159265358979323846 / 8.0)),
                         1.0 / (2.0 * cos(3.0 * 3.14159265358979323846 / 8.0))};
    double b[2][3], a[2][3];
    size_t pad = (size_t)(3.0 * cutoff_s / dt);
    size_t m, i;
    double *w;
    int s, pass;
    if (pad > n - 1) {
        pad = n - 1;
    }
    m = n + 2 * pad;
    w = malloc(m * sizeof(double));
    if (!w) {
        return -1;
    }
    for (s = 0; s < 2; ++s) {
        const double k = wc * wc;
        const double norm = 1.0 / (1.0 + wc / q[s] + k);
        b[s][0] = k * norm;
        b[s][1] = 2.0 * b[s][0];
        b[s][2] = b[s][0];
        a[s][1] = 2.0 * (k - 1.0) * norm;
        a[s][2] = (1.0 - wc / q[s] + k) * norm;
    }
    for (i = 0; i < pad; ++i) {
        w[pad - 1 - i] = 2.0 * x[0] - x[i + 1];
        w[pad + n + i] = 2.0 * x[n - 1] - x[n - 2 - i];
    }
    memcpy(w + pad, x, n * sizeof(double));
    for (pass = 0; pass < 2; ++pass) {
        for (s = 0; s < 2; ++s) {
            /* direct form II transposed, started at the steady state of the first sample */
            double z1, z2;
            const double x0 = w[pass == 0 ? 0 : m - 1];
            z1 = x0 * (1.0 - b[s][0]);
            z2 = x0 * (b[s][2] - a[s][2]);
            for (i = 0; i < m; ++i) {
                const size_t k = pass == 0 ? i : m - 1 - i;
                const double in = w[k];
                const double out = b[s][0] * in + z1;
                z1 = b[s][1] * in - a[s][1] * out + z2;
                z2 = b[s][2] * in - a[s][2] * out;
                w[k] = out;
            }
        }
    }
    memcpy(y, w + pad, n * sizeof(double));
    free(w);
    return 0;
}

/* The paper: start from l_k = max|H_k| (all details removed), then a coordinate search:
 * each level in turn tries DENOISE_PHI_GRID thresholds from max|H_k| down to max|H_k|/1000
 * (geometric), keeping the one that minimises Φ; sweeps repeat until nothing changes. */
int denoise_phi_search(const denoise_job *j, double *lam, double *zt, double *phi_value)
{
    int k;
    int sweep;
    for (k = 1; k <= j->levels; ++k) {
        lam[k] = max_abs(j->w->c[k], j->w->len[k]);
    }
    if (denoise_reconstruct(j->w, lam, j->kind, j->mode, zt) != 0) {
        return -1;
    }
    *phi_value = denoise_phi(j->z, zt, j->m);
    for (sweep = 0; sweep < DENOISE_PHI_SWEEPS; ++sweep) {
        int changed = 0;
        for (k = 1; k <= j->levels; ++k) {
            const double top = max_abs(j->w->c[k], j->w->len[k]);
            int g;
            for (g = 0; g <= DENOISE_PHI_GRID; ++g) {
                const double save = lam[k];
                double v;
                lam[k] = top * pow(1e-3, (double)g / DENOISE_PHI_GRID);
                if (denoise_reconstruct(j->w, lam, j->kind, j->mode, zt) != 0) {
                    return -1;
                }
                v = denoise_phi(j->z, zt, j->m);
                if (v < *phi_value - 1e-15) {
                    *phi_value = v;
                    changed = 1;
                } else {
                    lam[k] = save;
                }
            }
        }
        if (!changed) {
            break;
        }
    }
    return 0;
}

/* λ_k = κ max|H_k|, κ by bisection so that ‖z − z̃‖² = Σ σ_i² (the filter's own budget). */
int denoise_discrepancy(const denoise_job *j, double *lam, double *zt)
{
    double target = 0.0, lo = 0.0, hi = 1.0;
    size_t i;
    int it;
    int k;
    for (i = 0; i < j->m; ++i) {
        target += j->sig[i] * j->sig[i];
    }
    for (it = 0; it < 50; ++it) {
        const double kap = 0.5 * (lo + hi);
        double e = 0.0;
        for (k = 1; k <= j->levels; ++k) {
            lam[k] = kap * max_abs(j->w->c[k], j->w->len[k]);
        }
        if (denoise_reconstruct(j->w, lam, j->kind, j->mode, zt) != 0) {
            return -1;
        }
        for (i = 0; i < j->m; ++i) {
            e += (j->z[i] - zt[i]) * (j->z[i] - zt[i]);
        }
        if (e > target) {
            hi = kap;
        } else {
            lo = kap;
        }
    }
    for (k = 1; k <= j->levels; ++k) {
        lam[k] = lo * max_abs(j->w->c[k], j->w->len[k]);
    }
    return 0;
}

/* Level-wise thresholds from the MAD σ of each level: universal, SURE, BayesShrink. */
int denoise_levelwise(const denoise_job *j, denoise_rule rule, double *lam)
{
    int k;
    for (k = 1; k <= j->levels; ++k) {
        const double s = denoise_mad_sigma(j->w->c[k], j->w->len[k]);
        size_t jj;
        if (rule == DENOISE_UNIVERSAL) {
            lam[k] = s * sqrt(2.0 * log((double)j->m));
        } else if (rule == DENOISE_SURE) {
            double *x = malloc(j->w->len[k] * sizeof(double));
            if (!x) {
                return -1;
            }
            for (jj = 0; jj < j->w->len[k]; ++jj) {
                x[jj] = s > 0 ? j->w->c[k][jj] / s : 0.0;
            }
            lam[k] = s * denoise_sure_threshold(x, j->w->len[k]);
            free(x);
        } else { /* bayes */
            double var = 0.0;
            for (jj = 0; jj < j->w->len[k]; ++jj) {
                var += j->w->c[k][jj] * j->w->c[k][jj];
            }
            var = var / (double)j->w->len[k] - s * s;
            lam[k] = var > 0.0 ? s * s / sqrt(var) : max_abs(j->w->c[k], j->w->len[k]);
        }
    }
    return 0;
}

