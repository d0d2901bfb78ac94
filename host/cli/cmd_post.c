/* gis post EST.csv -o FINAL.csv [--method NAME] [--mode symmetric|periodization]
 *          [--threshold hard|soft] [--cutoff SECONDS] [--column NAME]
 *
 * A posteriori processing of the causal estimate (docs/design.md §6, §8): the whole line is
 * held in memory (8 bytes per epoch per column: about 100 MB for a 3.6 M-epoch line).
 * Methods: phi (the paper: Mallat pyramid db10, level-wise thresholds minimising
 * Φ(l) = |(z − z̃)ᵀ z̃| / (‖z − z̃‖ ‖z‖) starting from l_k = max|H_k|), universal, sure,
 * bayes, discrepancy (thresholds scaled until ‖z − z̃‖² = Σ g3_sigma²), butterworth (the
 * classic zero-phase low-pass), rts (the smoothed column of gis run --smooth). No method
 * uses the truth. */
#define _POSIX_C_SOURCE 200809L
#include "commands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv_read.h"
#include "out_file.h"
#include "wavelet.h"

#define DEFAULT_METHOD "rts"
#define PHI_GRID 40      /* thresholds tried per level in the Φ search */
#define PHI_SWEEPS 8     /* coordinate sweeps over the levels */

typedef enum { TH_HARD, TH_SOFT } th_kind;

static void usage_post(void)
{
    fprintf(stderr, "usage: gis post EST.csv -o FINAL.csv [--method phi|universal|sure|bayes|"
                    "discrepancy|butterworth|rts] [--mode symmetric|periodization] "
                    "[--threshold hard|soft] [--cutoff SECONDS] [--levels N]\n"
                    "  default method: %s (chosen by measurement, README.md)\n", DEFAULT_METHOD);
}

static double threshold_one(double v, double lam, th_kind k)
{
    if (k == TH_HARD) {
        return fabs(v) > lam ? v : 0.0;
    }
    return v > lam ? v - lam : (v < -lam ? v + lam : 0.0);
}

/* z̃ = P(z): details of level k thresholded at lam[k], then reconstructed into out */
static int reconstruct(const wv_coeffs *c, const double *lam, th_kind kind, wv_mode mode,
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

static double phi_criterion(const double *z, const double *zt, size_t n)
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
static double mad_sigma(const double *d, size_t n)
{
    double *t = malloc(n * sizeof(double));
    double m;
    size_t i;
    if (!t || n == 0) {
        free(t);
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
static double sure_threshold(const double *x, size_t n)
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
static int butterworth(const double *x, size_t n, double dt, double cutoff_s, double *y)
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

/* The methods of gis post (docs/design.md §6), by name. */
typedef enum { PM_PHI, PM_UNIVERSAL, PM_SURE, PM_BAYES, PM_DISCREPANCY, PM_BUTTERWORTH, PM_RTS } post_method;
static const struct {
    const char *name;
    post_method id;
} post_methods[] = {{"phi", PM_PHI},   {"universal", PM_UNIVERSAL},       {"sure", PM_SURE},
                    {"bayes", PM_BAYES}, {"discrepancy", PM_DISCREPANCY}, {"butterworth", PM_BUTTERWORTH},
                    {"rts", PM_RTS}};

/* What a row carries besides the series processed: its time as written (whole seconds
 * and fraction, so GPS-second time bases keep their digits) and, from a --gnss run, the
 * reference difference and the smoother's σ for the dg columns. */
typedef struct {
    long long t_sec;  /* s */
    double t_frac;    /* s */
    double dg_ref;    /* mGal, NaN without */
    double rts_sigma; /* m/s², NaN without */
} post_row;

/* Everything one gis post holds; post_cleanup releases it (the one cleanup path). */
typedef struct {
    const char *in_path, *out_path, *method;
    post_method pm;
    wv_mode mode;
    th_kind kind;
    int kind_given;
    double cutoff;  /* s */
    int levels_opt;
    /* the line: t (s since the first row), z = g3 and sig = g3_sigma (m/s²), rts, res */
    size_t n, cap;
    double *t, *z, *sig, *rts, *res;
    post_row *pr;
    int have_dg;
    size_t i0, m;   /* the finite stretch: m values from i0 */
    double dt;      /* s */
    double lam[WV_MAX_LEVELS + 1];
    double phi_value;
    int levels;
    out_file of;
    int of_open;
    char err[1024];
} post_ctx;

static void post_cleanup(post_ctx *c)
{
    free(c->t);
    free(c->z);
    free(c->sig);
    free(c->rts);
    free(c->res);
    free(c->pr);
    if (c->of_open) {
        out_abort(&c->of);
    }
}

static int post_choice(const char *v, const char *a, const char *b, int *out, const char *opt)
{
    if (strcmp(v, a) == 0 || strcmp(v, b) == 0) {
        *out = strcmp(v, b) == 0;
        return 0;
    }
    fprintf(stderr, "gis post: %s takes %s or %s\n", opt, a, b);
    return -1;
}

/* -1: go on; otherwise the exit status. */
static int post_parse_args(post_ctx *c, int argc, char **argv)
{
    int a;
    int v;
    size_t k;
    for (a = 0; a < argc; ++a) {
        const char *o = argv[a];
        const int has_value = a + 1 < argc;
        if (strcmp(o, "-o") == 0 && has_value) {
            c->out_path = argv[++a];
        } else if (strcmp(o, "--method") == 0 && has_value) {
            c->method = argv[++a];
        } else if (strcmp(o, "--mode") == 0 && has_value) {
            if (post_choice(argv[++a], "symmetric", "periodization", &v, "--mode") != 0) {
                return 2;
            }
            c->mode = v ? WV_PERIODIZATION : WV_SYMMETRIC;
        } else if (strcmp(o, "--threshold") == 0 && has_value) {
            if (post_choice(argv[++a], "hard", "soft", &v, "--threshold") != 0) {
                return 2;
            }
            c->kind = v ? TH_SOFT : TH_HARD;
            c->kind_given = 1;
        } else if (strcmp(o, "--cutoff") == 0 && has_value) {
            char *e;
            c->cutoff = strtod(argv[++a], &e);
            if (*e != '\0' || !(c->cutoff > 0.0) || !isfinite(c->cutoff)) {
                fprintf(stderr, "gis post: --cutoff takes a period in seconds > 0\n");
                return 2;
            }
        } else if (strcmp(o, "--levels") == 0 && has_value) {
            c->levels_opt = atoi(argv[++a]);
            if (c->levels_opt < 1 || c->levels_opt > WV_MAX_LEVELS) {
                fprintf(stderr, "gis post: --levels takes 1..%d\n", WV_MAX_LEVELS);
                return 2;
            }
        } else if (strcmp(o, "-h") == 0 || strcmp(o, "--help") == 0) {
            usage_post();
            return 0;
        } else if (o[0] == '-' && o[1] != '\0') {
            fprintf(stderr, "gis post: unknown or incomplete option '%s'\n", o);
            usage_post();
            return 2;
        } else if (!c->in_path) {
            c->in_path = o;
        } else {
            fprintf(stderr, "gis post: unexpected argument '%s'\n", o);
            return 2;
        }
    }
    if (!c->in_path || !c->out_path) {
        usage_post();
        return 2;
    }
    for (k = 0; k < sizeof post_methods / sizeof post_methods[0]; ++k) {
        if (strcmp(c->method, post_methods[k].name) == 0) {
            break;
        }
    }
    if (k == sizeof post_methods / sizeof post_methods[0]) {
        fprintf(stderr, "gis post: unknown method '%s'\n", c->method);
        usage_post();
        return 2;
    }
    c->pm = post_methods[k].id;
    if (!c->kind_given && c->pm == PM_PHI) {
        c->kind = TH_HARD; /* the paper's thresholding */
    }
    {
        const char *inputs[1] = {c->in_path};
        if (out_is_an_input(c->out_path, inputs, 1)) {
            fprintf(stderr, "gis post: the output %s is the input (the same file); refusing to "
                    "overwrite it\n", c->out_path);
            return 2;
        }
    }
    return -1;
}

static int post_grow(post_ctx *c)
{
    const size_t nc = c->cap ? 2 * c->cap : 65536;
    double *nt = realloc(c->t, nc * sizeof(double));
    double *nz = nt ? realloc(c->z, nc * sizeof(double)) : NULL;
    double *ns = nz ? realloc(c->sig, nc * sizeof(double)) : NULL;
    double *nr = ns ? realloc(c->rts, nc * sizeof(double)) : NULL;
    post_row *np = nr ? realloc(c->pr, nc * sizeof(post_row)) : NULL;
    c->t = nt ? nt : c->t;
    c->z = nz ? nz : c->z;
    c->sig = ns ? ns : c->sig;
    c->rts = nr ? nr : c->rts;
    c->pr = np ? np : c->pr;
    if (!np) {
        fprintf(stderr, "gis post: out of memory at %zu epochs\n", c->n);
        return -1;
    }
    c->cap = nc;
    return 0;
}

/* The estimate file into memory (about 72 bytes an epoch). */
static int post_read(post_ctx *c)
{
    csv_reader rd;
    double vals[CSV_MAX_COLUMNS];
    unsigned char empty[CSV_MAX_COLUMNS];
    static const char *const names[6] = {"t", "g3", "g3_sigma", "g3_rts", "dg_ref", "g3_rts_sigma"};
    long long origin = 0;
    int col[6];
    int ct, cg, cs, cr, cdg, crs, got, k;
    if (csv_open(&rd, c->in_path, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis post: %s\n", c->err);
        csv_close(&rd);
        return -1;
    }
    for (k = 0; k < 6; ++k) {
        col[k] = csv_column(&rd, names[k]);
    }
    ct = col[0], cg = col[1], cs = col[2], cr = col[3], cdg = col[4], crs = col[5];
    c->have_dg = cdg >= 0;
    if (ct < 0 || cg < 0 || cs < 0 || (c->pm == PM_RTS && cr < 0)) {
        fprintf(stderr, "gis post: %s:%ld: header lacks '%s'%s\n", c->in_path, rd.line,
                ct < 0 ? "t" : cg < 0 ? "g3" : cs < 0 ? "g3_sigma" : "g3_rts",
                cr < 0 && ct >= 0 && cg >= 0 && cs >= 0 ? " (run gis run --smooth)" : "");
        csv_close(&rd);
        return -1;
    }
    rd.time_col = ct;
    while ((got = csv_next(&rd, vals, empty, c->err, sizeof c->err)) == 1) {
        const size_t n = c->n;
        if (n == c->cap && post_grow(c) != 0) {
            got = -2;
            break;
        }
        origin = n == 0 ? rd.time_sec : origin;
        c->pr[n].t_sec = rd.time_sec;
        c->pr[n].t_frac = rd.time_frac;
        c->pr[n].dg_ref = cdg >= 0 ? vals[cdg] : NAN;
        c->pr[n].rts_sigma = crs >= 0 ? vals[crs] : NAN;
        c->t[n] = (double)(rd.time_sec - origin) + rd.time_frac; /* s since the first row */
        c->z[n] = vals[cg];
        c->sig[n] = vals[cs];
        c->rts[n] = cr >= 0 ? vals[cr] : NAN;
        if (n > 0 && !(c->t[n] > c->t[n - 1])) {
            fprintf(stderr, "gis post: %s:%ld: t not strictly increasing\n", c->in_path, rd.line);
            got = -2;
            break;
        }
        c->n = n + 1;
    }
    if (got == -1) {
        fprintf(stderr, "gis post: %s\n", c->err);
    }
    csv_close(&rd);
    return got < 0 ? -1 : 0;
}

/* The finite stretch (rows before the filter started carry nan) must be uniform in t. */
static int post_check_line(post_ctx *c)
{
    size_t i0, i1, i;
    for (i0 = 0; i0 < c->n && !isfinite(c->z[i0]); ++i0) {
    }
    for (i1 = c->n; i1 > i0 && !isfinite(c->z[i1 - 1]); --i1) {
    }
    c->i0 = i0;
    c->m = i1 - i0;
    if (c->m < 64) {
        fprintf(stderr, "gis post: %s: %zu finite g3 values, too few to process\n", c->in_path, c->m);
        return -1;
    }
    c->dt = (c->t[i1 - 1] - c->t[i0]) / (double)(c->m - 1);
    for (i = i0 + 1; i < i1; ++i) {
        if (!isfinite(c->z[i]) || !isfinite(c->sig[i])) {
            fprintf(stderr, "gis post: %s: g3 or g3_sigma not finite at t = %.3f s inside the line\n",
                    c->in_path, c->t[i]);
            return -1;
        }
        if (fabs((c->t[i] - c->t[i - 1]) - c->dt) > 1e-6 * c->dt + 1e-9) {
            fprintf(stderr, "gis post: %s: epochs not uniform (dt %.6f s at t = %.3f s, mean %.6f s)\n",
                    c->in_path, c->t[i] - c->t[i - 1], c->t[i], c->dt);
            return -1;
        }
    }
    return 0;
}

/* The paper: start from l_k = max|H_k| (all details removed), then a coordinate search:
 * each level in turn tries PHI_GRID thresholds from max|H_k| down to max|H_k|/1000
 * (geometric), keeping the one that minimises Φ; sweeps repeat until nothing changes. */
static int post_phi_search(post_ctx *c, const wv_coeffs *w, const double *zz, double *zt)
{
    int k;
    int sweep;
    for (k = 1; k <= c->levels; ++k) {
        c->lam[k] = max_abs(w->c[k], w->len[k]);
    }
    if (reconstruct(w, c->lam, c->kind, c->mode, zt) != 0) {
        return -1;
    }
    c->phi_value = phi_criterion(zz, zt, c->m);
    for (sweep = 0; sweep < PHI_SWEEPS; ++sweep) {
        int changed = 0;
        for (k = 1; k <= c->levels; ++k) {
            const double top = max_abs(w->c[k], w->len[k]);
            int g;
            for (g = 0; g <= PHI_GRID; ++g) {
                const double save = c->lam[k];
                double v;
                c->lam[k] = top * pow(1e-3, (double)g / PHI_GRID);
                if (reconstruct(w, c->lam, c->kind, c->mode, zt) != 0) {
                    return -1;
                }
                v = phi_criterion(zz, zt, c->m);
                if (v < c->phi_value - 1e-15) {
                    c->phi_value = v;
                    changed = 1;
                } else {
                    c->lam[k] = save;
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
static int post_discrepancy(post_ctx *c, const wv_coeffs *w, const double *zz, double *zt)
{
    double target = 0.0, lo = 0.0, hi = 1.0;
    size_t i;
    int it;
    int k;
    for (i = 0; i < c->m; ++i) {
        target += c->sig[c->i0 + i] * c->sig[c->i0 + i];
    }
    for (it = 0; it < 50; ++it) {
        const double kap = 0.5 * (lo + hi);
        double e = 0.0;
        for (k = 1; k <= c->levels; ++k) {
            c->lam[k] = kap * max_abs(w->c[k], w->len[k]);
        }
        if (reconstruct(w, c->lam, c->kind, c->mode, zt) != 0) {
            return -1;
        }
        for (i = 0; i < c->m; ++i) {
            e += (zz[i] - zt[i]) * (zz[i] - zt[i]);
        }
        if (e > target) {
            hi = kap;
        } else {
            lo = kap;
        }
    }
    for (k = 1; k <= c->levels; ++k) {
        c->lam[k] = lo * max_abs(w->c[k], w->len[k]);
    }
    return 0;
}

/* Level-wise thresholds from the MAD σ of each level: universal, SURE, BayesShrink. */
static int post_levelwise(post_ctx *c, const wv_coeffs *w)
{
    int k;
    for (k = 1; k <= c->levels; ++k) {
        const double s = mad_sigma(w->c[k], w->len[k]);
        size_t j;
        if (c->pm == PM_UNIVERSAL) {
            c->lam[k] = s * sqrt(2.0 * log((double)c->m));
        } else if (c->pm == PM_SURE) {
            double *x = malloc(w->len[k] * sizeof(double));
            if (!x) {
                return -1;
            }
            for (j = 0; j < w->len[k]; ++j) {
                x[j] = s > 0 ? w->c[k][j] / s : 0.0;
            }
            c->lam[k] = s * sure_threshold(x, w->len[k]);
            free(x);
        } else { /* bayes */
            double var = 0.0;
            for (j = 0; j < w->len[k]; ++j) {
                var += w->c[k][j] * w->c[k][j];
            }
            var = var / (double)w->len[k] - s * s;
            c->lam[k] = var > 0.0 ? s * s / sqrt(var) : max_abs(w->c[k], w->len[k]);
        }
    }
    return 0;
}

/* The wavelet methods: the thresholds, then z̃ = P(z) into res. */
static int post_wavelet(post_ctx *c)
{
    wv_coeffs w;
    const double *zz = c->z + c->i0;
    double *zt = malloc(c->m * sizeof(double));
    int st;
    c->levels = c->levels_opt ? c->levels_opt : wv_max_level(c->m);
    if (!zt || c->levels < 1 || wv_wavedec(zz, c->m, c->levels, c->mode, &w) != 0) {
        fprintf(stderr, "gis post: wavelet decomposition failed (%zu samples)\n", c->m);
        free(zt);
        return -1;
    }
    st = c->pm == PM_PHI           ? post_phi_search(c, &w, zz, zt)
         : c->pm == PM_DISCREPANCY ? post_discrepancy(c, &w, zz, zt)
                                   : post_levelwise(c, &w);
    if (st == 0) {
        st = reconstruct(&w, c->lam, c->kind, c->mode, c->res + c->i0);
    }
    if (st == 0 && c->pm != PM_PHI) {
        c->phi_value = phi_criterion(zz, c->res + c->i0, c->m);
    }
    wv_free(&w);
    free(zt);
    if (st != 0) {
        fprintf(stderr, "gis post: wavelet reconstruction failed (out of memory)\n");
    }
    return st;
}

static int post_compute(post_ctx *c)
{
    size_t i;
    c->res = malloc(c->n * sizeof(double));
    if (!c->res) {
        fprintf(stderr, "gis post: out of memory\n");
        return -1;
    }
    for (i = 0; i < c->n; ++i) {
        c->res[i] = NAN;
    }
    if (c->pm == PM_RTS) {
        memcpy(c->res + c->i0, c->rts + c->i0, c->m * sizeof(double));
        return 0;
    }
    if (c->pm == PM_BUTTERWORTH) {
        if (butterworth(c->z + c->i0, c->m, c->dt, c->cutoff, c->res + c->i0) != 0) {
            fprintf(stderr, "gis post: out of memory\n");
            return -1;
        }
        return 0;
    }
    return post_wavelet(c);
}

static int post_write(post_ctx *c)
{
    FILE *fp;
    size_t i;
    const int rts = c->pm == PM_RTS;
    if (out_open(&c->of, c->out_path, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis post: %s\n", c->err);
        return -1;
    }
    c->of_open = 1;
    fp = c->of.fp;
    fprintf(fp, "# format=gis-estimate/1\n# producer=gis post --method %s\n# %s\n# source=%s\n",
            c->method, gis_build_description(), c->in_path);
    if (c->pm == PM_BUTTERWORTH) {
        fprintf(fp, "# zero-phase 4th-order Butterworth (forward-backward), cut-off period %g s\n", c->cutoff);
    } else if (!rts) {
        int k;
        fprintf(fp, "# db10, mode %s, %s thresholds, %d levels; Phi = %.6e\n# thresholds m/s^2 (level 1 = finest):",
                c->mode == WV_SYMMETRIC ? "symmetric" : "periodization",
                c->kind == TH_HARD ? "hard" : "soft", c->levels, c->phi_value);
        for (k = c->levels; k >= 1; --k) {
            fprintf(fp, " %.4e", c->lam[k]);
        }
        fputc('\n', fp);
    }
    fprintf(fp, "# columns: t s (as in the input); g3 m/s^2 final estimate (G_true - G_normal, Up); "
            "g3_causal m/s^2 the input\n");
    if (c->have_dg) {
        fprintf(fp, "#   dg mGal: gravity disturbance of the final estimate, dg_ref - 1e5 g3 (positive "
                "where gravity is stronger, relative to WGS84 normal gravity at the point's ellipsoidal "
                "height)%s\n", rts ? "; dg_sigma mGal its standard deviation" : "");
    }
    fprintf(fp, "t,g3,g3_causal%s\n", !c->have_dg ? "" : rts ? ",dg,dg_sigma" : ",dg");
    for (i = 0; i < c->n; ++i) {
        char b1[40], b2[40], b3[40];
        out_format_time(b1, c->pr[i].t_sec, c->pr[i].t_frac);
        out_format_real(b2, c->res[i]);
        out_format_real(b3, c->z[i]);
        fprintf(fp, "%s,%s,%s", b1, b2, b3);
        if (c->have_dg) {
            out_format_real(b2, c->pr[i].dg_ref - 1e5 * c->res[i]);
            fprintf(fp, ",%s", b2);
            if (rts) {
                out_format_real(b3, 1e5 * c->pr[i].rts_sigma);
                fprintf(fp, ",%s", b3);
            }
        }
        fputc('\n', fp);
    }
    c->of_open = 0; /* out_commit consumes it, whatever it returns */
    if (out_commit(&c->of, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis post: %s\n", c->err);
        return -1;
    }
    fprintf(stderr, "gis post: %zu epochs, method %s -> %s\n", c->n, c->method, c->out_path);
    return 0;
}

int cmd_post(int argc, char **argv)
{
    post_ctx ctx;
    int rc;
    memset(&ctx, 0, sizeof ctx);
    ctx.method = DEFAULT_METHOD;
    ctx.mode = WV_SYMMETRIC;
    ctx.kind = TH_SOFT;
    ctx.cutoff = 120.0;
    ctx.phi_value = NAN;
    if ((rc = post_parse_args(&ctx, argc, argv)) >= 0) {
        return rc;
    }
    rc = post_read(&ctx) == 0 && post_check_line(&ctx) == 0 && post_compute(&ctx) == 0 &&
                 post_write(&ctx) == 0
             ? 0
             : 1;
    post_cleanup(&ctx);
    return rc;
}
