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

int cmd_post(int argc, char **argv)
{
    const char *in_path = NULL, *out_path = NULL, *method = DEFAULT_METHOD;
    wv_mode mode = WV_SYMMETRIC;
    th_kind kind = TH_SOFT;
    int kind_given = 0;
    double cutoff = 120.0;
    int levels_opt = 0;
    csv_reader rd;
    char err[1024];
    double vals[CSV_MAX_COLUMNS];
    unsigned char empty[CSV_MAX_COLUMNS];
    double *t = NULL, *z = NULL, *sig = NULL, *rts = NULL, *res = NULL;
    post_row *pr = NULL;
    post_method pm = PM_RTS;
    long long origin = 0;
    size_t n = 0, cap = 0, i0, i1, m, i;
    int ct, cg, cs, cr, cdg, crs;
    out_file of;
    double lam[WV_MAX_LEVELS + 1] = {0};
    double phi_value = NAN;
    int levels = 0;
    int a;
    int st;

    for (a = 0; a < argc; ++a) {
        if (strcmp(argv[a], "-o") == 0 && a + 1 < argc) {
            out_path = argv[++a];
        } else if (strcmp(argv[a], "--method") == 0 && a + 1 < argc) {
            method = argv[++a];
        } else if (strcmp(argv[a], "--mode") == 0 && a + 1 < argc) {
            const char *v = argv[++a];
            if (strcmp(v, "symmetric") == 0) {
                mode = WV_SYMMETRIC;
            } else if (strcmp(v, "periodization") == 0) {
                mode = WV_PERIODIZATION;
            } else {
                fprintf(stderr, "gis post: --mode takes symmetric or periodization\n");
                return 2;
            }
        } else if (strcmp(argv[a], "--threshold") == 0 && a + 1 < argc) {
            const char *v = argv[++a];
            kind_given = 1;
            if (strcmp(v, "hard") == 0) {
                kind = TH_HARD;
            } else if (strcmp(v, "soft") == 0) {
                kind = TH_SOFT;
            } else {
                fprintf(stderr, "gis post: --threshold takes hard or soft\n");
                return 2;
            }
        } else if (strcmp(argv[a], "--cutoff") == 0 && a + 1 < argc) {
            char *e;
            cutoff = strtod(argv[++a], &e);
            if (*e != '\0' || !(cutoff > 0.0) || !isfinite(cutoff)) {
                fprintf(stderr, "gis post: --cutoff takes a period in seconds > 0\n");
                return 2;
            }
        } else if (strcmp(argv[a], "--levels") == 0 && a + 1 < argc) {
            levels_opt = atoi(argv[++a]);
            if (levels_opt < 1 || levels_opt > WV_MAX_LEVELS) {
                fprintf(stderr, "gis post: --levels takes 1..%d\n", WV_MAX_LEVELS);
                return 2;
            }
        } else if (strcmp(argv[a], "-h") == 0 || strcmp(argv[a], "--help") == 0) {
            usage_post();
            return 0;
        } else if (argv[a][0] == '-' && argv[a][1] != '\0') {
            fprintf(stderr, "gis post: unknown or incomplete option '%s'\n", argv[a]);
            usage_post();
            return 2;
        } else if (!in_path) {
            in_path = argv[a];
        } else {
            fprintf(stderr, "gis post: unexpected argument '%s'\n", argv[a]);
            return 2;
        }
    }
    if (!in_path || !out_path) {
        usage_post();
        return 2;
    }
    {
        size_t k;
        for (k = 0; k < sizeof post_methods / sizeof post_methods[0]; ++k) {
            if (strcmp(method, post_methods[k].name) == 0) {
                pm = post_methods[k].id;
                break;
            }
        }
        if (k == sizeof post_methods / sizeof post_methods[0]) {
            fprintf(stderr, "gis post: unknown method '%s'\n", method);
            usage_post();
            return 2;
        }
    }
    if (!kind_given && pm == PM_PHI) {
        kind = TH_HARD; /* the paper's thresholding */
    }
    {
        const char *inputs[1] = {in_path};
        if (out_is_an_input(out_path, inputs, 1)) {
            fprintf(stderr, "gis post: the output %s is the input (the same file); refusing to "
                    "overwrite it\n", out_path);
            return 2;
        }
    }
    if (csv_open(&rd, in_path, err, sizeof err) != 0) {
        fprintf(stderr, "gis post: %s\n", err);
        csv_close(&rd);
        return 1;
    }
    ct = csv_column(&rd, "t");
    cg = csv_column(&rd, "g3");
    cs = csv_column(&rd, "g3_sigma");
    cr = csv_column(&rd, "g3_rts");
    cdg = csv_column(&rd, "dg_ref");
    crs = csv_column(&rd, "g3_rts_sigma");
    if (ct < 0 || cg < 0 || cs < 0 || (pm == PM_RTS && cr < 0)) {
        fprintf(stderr, "gis post: %s:%ld: header lacks '%s'%s\n", in_path, rd.line,
                ct < 0 ? "t" : cg < 0 ? "g3" : cs < 0 ? "g3_sigma" : "g3_rts",
                cr < 0 && ct >= 0 && cg >= 0 && cs >= 0 ? " (run gis run --smooth)" : "");
        csv_close(&rd);
        return 1;
    }
    rd.time_col = ct;
    for (;;) {
        int got = csv_next(&rd, vals, empty, err, sizeof err);
        if (got < 0) {
            fprintf(stderr, "gis post: %s\n", err);
            goto fail_read;
        }
        if (got == 0) {
            break;
        }
        if (n == cap) {
            size_t nc = cap ? 2 * cap : 65536;
            double *nt = realloc(t, nc * sizeof(double));
            double *nz = nt ? realloc(z, nc * sizeof(double)) : NULL;
            double *ns = nz ? realloc(sig, nc * sizeof(double)) : NULL;
            double *nr = ns ? realloc(rts, nc * sizeof(double)) : NULL;
            post_row *np = nr ? realloc(pr, nc * sizeof(post_row)) : NULL;
            if (nt) t = nt;
            if (nz) z = nz;
            if (ns) sig = ns;
            if (nr) rts = nr;
            if (np) pr = np;
            if (!nt || !nz || !ns || !nr || !np) {
                fprintf(stderr, "gis post: out of memory at %zu epochs\n", n);
                goto fail_read;
            }
            cap = nc;
        }
        if (n == 0) {
            origin = rd.time_sec;
        }
        pr[n].t_sec = rd.time_sec;
        pr[n].t_frac = rd.time_frac;
        pr[n].dg_ref = cdg >= 0 ? vals[cdg] : NAN;
        pr[n].rts_sigma = crs >= 0 ? vals[crs] : NAN;
        t[n] = (double)(rd.time_sec - origin) + rd.time_frac; /* s since the first row */
        z[n] = vals[cg];
        sig[n] = vals[cs];
        rts[n] = cr >= 0 ? vals[cr] : NAN;
        if (n > 0 && !(t[n] > t[n - 1])) {
            fprintf(stderr, "gis post: %s:%ld: t not strictly increasing\n", in_path, rd.line);
            goto fail_read;
        }
        ++n;
    }
    csv_close(&rd);
    /* the finite stretch (rows before the filter started carry nan) */
    for (i0 = 0; i0 < n && !isfinite(z[i0]); ++i0) {
    }
    for (i1 = n; i1 > i0 && !isfinite(z[i1 - 1]); --i1) {
    }
    m = i1 - i0;
    if (m < 64) {
        fprintf(stderr, "gis post: %s: %zu finite g3 values, too few to process\n", in_path, m);
        goto fail;
    }
    {
        const double dt = (t[i1 - 1] - t[i0]) / (double)(m - 1);
        for (i = i0 + 1; i < i1; ++i) {
            if (!isfinite(z[i]) || !isfinite(sig[i])) {
                fprintf(stderr, "gis post: %s: g3 or g3_sigma not finite at t = %.3f s inside the line\n",
                        in_path, t[i]);
                goto fail;
            }
            if (fabs((t[i] - t[i - 1]) - dt) > 1e-6 * dt + 1e-9) {
                fprintf(stderr, "gis post: %s: epochs not uniform (dt %.6f s at t = %.3f s, mean %.6f s)\n",
                        in_path, t[i] - t[i - 1], t[i], dt);
                goto fail;
            }
        }
        res = malloc(n * sizeof(double));
        if (!res) {
            fprintf(stderr, "gis post: out of memory\n");
            goto fail;
        }
        for (i = 0; i < n; ++i) {
            res[i] = NAN;
        }
        if (pm == PM_RTS) {
            memcpy(res + i0, rts + i0, m * sizeof(double));
        } else if (pm == PM_BUTTERWORTH) {
            if (butterworth(z + i0, m, dt, cutoff, res + i0) != 0) {
                fprintf(stderr, "gis post: out of memory\n");
                goto fail;
            }
        } else {
            wv_coeffs c;
            const double *zz = z + i0;
            int k;
            levels = levels_opt ? levels_opt : wv_max_level(m);
            if (levels < 1 || wv_wavedec(zz, m, levels, mode, &c) != 0) {
                fprintf(stderr, "gis post: wavelet decomposition failed (%zu samples)\n", m);
                goto fail;
            }
            if (pm == PM_PHI) {
                /* the paper: start from l_k = max|H_k| (all details removed), then a
                 * coordinate search: each level in turn tries PHI_GRID thresholds from
                 * max|H_k| down to max|H_k|/1000 (geometric), keeping the one that
                 * minimises Φ; sweeps repeat until nothing changes */
                int sweep;
                double *zt = malloc(m * sizeof(double));
                if (!zt) {
                    wv_free(&c);
                    goto fail;
                }
                for (k = 1; k <= levels; ++k) {
                    lam[k] = max_abs(c.c[k], c.len[k]);
                }
                if (reconstruct(&c, lam, kind, mode, zt) != 0) {
                    free(zt);
                    wv_free(&c);
                    fprintf(stderr, "gis post: wavelet reconstruction failed (out of memory)\n");
                    goto fail;
                }
                phi_value = phi_criterion(zz, zt, m);
                for (sweep = 0; sweep < PHI_SWEEPS; ++sweep) {
                    int changed = 0;
                    for (k = 1; k <= levels; ++k) {
                        const double top = max_abs(c.c[k], c.len[k]);
                        int g;
                        for (g = 0; g <= PHI_GRID; ++g) {
                            const double save = lam[k];
                            double v;
                            lam[k] = top * pow(1e-3, (double)g / PHI_GRID);
                            if (reconstruct(&c, lam, kind, mode, zt) != 0) {
                    free(zt);
                    wv_free(&c);
                    fprintf(stderr, "gis post: wavelet reconstruction failed (out of memory)\n");
                    goto fail;
                }
                            v = phi_criterion(zz, zt, m);
                            if (v < phi_value - 1e-15) {
                                phi_value = v;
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
                free(zt);
            } else if (pm == PM_DISCREPANCY) {
                /* λ_k = κ max|H_k|, κ by bisection so that ‖z − z̃‖² = Σ σ_i² */
                double target = 0.0, lo = 0.0, hi = 1.0;
                double *zt = malloc(m * sizeof(double));
                int it;
                if (!zt) {
                    wv_free(&c);
                    goto fail;
                }
                for (i = 0; i < m; ++i) {
                    target += sig[i0 + i] * sig[i0 + i];
                }
                for (it = 0; it < 50; ++it) {
                    const double kap = 0.5 * (lo + hi);
                    double e = 0.0;
                    for (k = 1; k <= levels; ++k) {
                        lam[k] = kap * max_abs(c.c[k], c.len[k]);
                    }
                    if (reconstruct(&c, lam, kind, mode, zt) != 0) {
                    free(zt);
                    wv_free(&c);
                    fprintf(stderr, "gis post: wavelet reconstruction failed (out of memory)\n");
                    goto fail;
                }
                    for (i = 0; i < m; ++i) {
                        e += (zz[i] - zt[i]) * (zz[i] - zt[i]);
                    }
                    if (e > target) {
                        hi = kap;
                    } else {
                        lo = kap;
                    }
                }
                for (k = 1; k <= levels; ++k) {
                    lam[k] = lo * max_abs(c.c[k], c.len[k]);
                }
                free(zt);
            } else {
                for (k = 1; k <= levels; ++k) {
                    const double s = mad_sigma(c.c[k], c.len[k]);
                    if (pm == PM_UNIVERSAL) {
                        lam[k] = s * sqrt(2.0 * log((double)m));
                    } else if (pm == PM_SURE) {
                        double *x = malloc(c.len[k] * sizeof(double));
                        size_t j;
                        if (!x) {
                            wv_free(&c);
                            goto fail;
                        }
                        for (j = 0; j < c.len[k]; ++j) {
                            x[j] = s > 0 ? c.c[k][j] / s : 0.0;
                        }
                        lam[k] = s * sure_threshold(x, c.len[k]);
                        free(x);
                    } else { /* bayes */
                        double var = 0.0;
                        size_t j;
                        for (j = 0; j < c.len[k]; ++j) {
                            var += c.c[k][j] * c.c[k][j];
                        }
                        var = var / (double)c.len[k] - s * s;
                        lam[k] = var > 0.0 ? s * s / sqrt(var) : max_abs(c.c[k], c.len[k]);
                    }
                }
            }
            st = reconstruct(&c, lam, kind, mode, res + i0);
            if (pm != PM_PHI) {
                phi_value = phi_criterion(zz, res + i0, m);
            }
            wv_free(&c);
            if (st != 0) {
                fprintf(stderr, "gis post: wavelet reconstruction failed\n");
                goto fail;
            }
        }
    }
    if (out_open(&of, out_path, err, sizeof err) != 0) {
        fprintf(stderr, "gis post: %s\n", err);
        goto fail;
    }
    fprintf(of.fp, "# format=gis-estimate/1\n# producer=gis post --method %s\n# %s\n# source=%s\n",
            method, gis_build_description(), in_path);
    if (pm == PM_BUTTERWORTH) {
        fprintf(of.fp, "# zero-phase 4th-order Butterworth (forward-backward), cut-off period %g s\n", cutoff);
    } else if (pm != PM_RTS) {
        int k;
        fprintf(of.fp, "# db10, mode %s, %s thresholds, %d levels; Phi = %.6e\n# thresholds m/s^2 (level 1 = finest):",
                mode == WV_SYMMETRIC ? "symmetric" : "periodization", kind == TH_HARD ? "hard" : "soft",
                levels, phi_value);
        for (k = levels; k >= 1; --k) {
            fprintf(of.fp, " %.4e", lam[k]);
        }
        fputc('\n', of.fp);
    }
    fprintf(of.fp, "# columns: t s (as in the input); g3 m/s^2 final estimate (G_true - G_normal, Up); "
            "g3_causal m/s^2 the input\n");
    if (cdg >= 0) {
        fprintf(of.fp, "#   dg mGal: gravity disturbance of the final estimate, dg_ref - 1e5 g3 (positive "
                "where gravity is stronger, relative to WGS84 normal gravity at the point's ellipsoidal "
                "height)%s\n", pm == PM_RTS ? "; dg_sigma mGal its standard deviation" : "");
    }
    fprintf(of.fp, "t,g3,g3_causal%s\n", cdg < 0 ? "" : pm == PM_RTS ? ",dg,dg_sigma" : ",dg");
    for (i = 0; i < n; ++i) {
        char b1[40], b2[40], b3[40];
        out_format_time(b1, pr[i].t_sec, pr[i].t_frac);
        out_format_real(b2, res[i]);
        out_format_real(b3, z[i]);
        fprintf(of.fp, "%s,%s,%s", b1, b2, b3);
        if (cdg >= 0) {
            out_format_real(b2, pr[i].dg_ref - 1e5 * res[i]);
            fprintf(of.fp, ",%s", b2);
            if (pm == PM_RTS) {
                out_format_real(b3, 1e5 * pr[i].rts_sigma);
                fprintf(of.fp, ",%s", b3);
            }
        }
        fputc('\n', of.fp);
    }
    if (out_commit(&of, err, sizeof err) != 0) {
        fprintf(stderr, "gis post: %s\n", err);
        goto fail;
    }
    fprintf(stderr, "gis post: %zu epochs, method %s -> %s\n", n, method, out_path);
    free(t);
    free(z);
    free(sig);
    free(rts);
    free(res);
    free(pr);
    return 0;
fail_read:
    csv_close(&rd);
fail:
    free(t);
    free(z);
    free(sig);
    free(rts);
    free(res);
    free(pr);
    return 1;
}
