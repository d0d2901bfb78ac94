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

#include "cli_args.h"
#include "csv_read.h"
#include "denoise.h"
#include "out_file.h"
#include "wavelet.h"

#define DEFAULT_METHOD "rts"

static void usage_post(void)
{
    fprintf(stderr, "usage: gis post EST.csv -o FINAL.csv [--method phi|universal|sure|bayes|"
                    "discrepancy|butterworth|rts] [--mode symmetric|periodization] "
                    "[--threshold hard|soft] [--cutoff SECONDS] [--levels N]\n"
                    "  default method: %s (chosen by measurement, README.md)\n", DEFAULT_METHOD);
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
    double rts_sigma_tied; /* m/s², its σ given f3 (the line's offset apart), NaN without */
} post_row;

/* Everything one gis post holds; post_cleanup releases it (the one cleanup path). */
typedef struct {
    const char *in_path, *out_path, *method;
    post_method pm;
    wv_mode mode;
    denoise_threshold kind;
    int kind_given;
    double cutoff;  /* s */
    int levels_opt;
    /* the line: t (s since the first row), z = g3 and sig = g3_sigma (m/s²), rts, res */
    size_t n, cap;
    double *t, *z, *sig, *rts, *res;
    post_row *pr;
    int have_dg;
    int have_tied;  /* the input has g3_rts_sigma_tied */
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

/* -1: go on; otherwise the exit status. */
static int post_parse_args(post_ctx *c, int argc, char **argv)
{
    int periodization = c->mode == WV_PERIODIZATION; /* index in "symmetric|periodization" */
    int soft = c->kind == DENOISE_SOFT;                   /* index in "hard|soft" */
    long levels = c->levels_opt;
    size_t k;
    const cli_option opts[] = {
        {"-o", CLI_TEXT, &c->out_path, NULL, 0, 0, NULL, NULL},
        {"--method", CLI_TEXT, &c->method, NULL, 0, 0, NULL, NULL},
        {"--mode", CLI_CHOICE, &periodization, "symmetric|periodization", 0, 0, NULL, NULL},
        {"--threshold", CLI_CHOICE, &soft, "hard|soft", 0, 0, NULL, &c->kind_given},
        {"--cutoff", CLI_REAL, &c->cutoff, NULL, 0, 0, "a period in seconds", NULL},
        {"--levels", CLI_LONG, &levels, NULL, 1, WV_MAX_LEVELS, "the decomposition's levels", NULL},
    };
    const int rc = cli_parse("post", usage_post, opts, sizeof opts / sizeof opts[0], argc, argv,
                             &c->in_path);
    if (rc >= 0) {
        return rc;
    }
    c->mode = periodization ? WV_PERIODIZATION : WV_SYMMETRIC;
    c->kind = soft ? DENOISE_SOFT : DENOISE_HARD;
    c->levels_opt = (int)levels;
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
        c->kind = DENOISE_HARD; /* the paper's thresholding */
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
    static const char *const names[7] = {"t", "g3", "g3_sigma", "g3_rts", "dg_ref", "g3_rts_sigma",
                                         "g3_rts_sigma_tied"};
    long long origin = 0;
    int col[7];
    int ct, cg, cs, cr, cdg, crs, crt, got, k;
    if (csv_open(&rd, c->in_path, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis post: %s\n", c->err);
        csv_close(&rd);
        return -1;
    }
    for (k = 0; k < 7; ++k) {
        col[k] = csv_column(&rd, names[k]);
    }
    ct = col[0], cg = col[1], cs = col[2], cr = col[3], cdg = col[4], crs = col[5], crt = col[6];
    c->have_dg = cdg >= 0;
    c->have_tied = crt >= 0;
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
        c->pr[n].rts_sigma_tied = crt >= 0 ? vals[crt] : NAN;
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
    {
        const denoise_job job = {&w, zz, c->sig + c->i0, c->m, c->levels, c->kind, c->mode};
        st = c->pm == PM_PHI           ? denoise_phi_search(&job, c->lam, zt, &c->phi_value)
             : c->pm == PM_DISCREPANCY ? denoise_discrepancy(&job, c->lam, zt)
                                       : denoise_levelwise(&job,
                                                           c->pm == PM_UNIVERSAL ? DENOISE_UNIVERSAL
                                                           : c->pm == PM_SURE    ? DENOISE_SURE
                                                                                 : DENOISE_BAYES,
                                                           c->lam);
    }
    if (st == 0) {
        st = denoise_reconstruct(&w, c->lam, c->kind, c->mode, c->res + c->i0);
    }
    if (st == 0 && c->pm != PM_PHI) {
        c->phi_value = denoise_phi(zz, c->res + c->i0, c->m);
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
        if (denoise_butterworth(c->z + c->i0, c->m, c->dt, c->cutoff, c->res + c->i0) != 0) {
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
                c->kind == DENOISE_HARD ? "hard" : "soft", c->levels, c->phi_value);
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
                "height)%s%s\n", rts ? "; dg_sigma mGal its standard deviation" : "",
                rts && c->have_tied ? "; dg_sigma_tied mGal its standard deviation given f3, the "
                "line's offset (the accelerometer bias) apart, what a survey's ties leave" : "");
    }
    fprintf(fp, "t,g3,g3_causal%s%s\n", !c->have_dg ? "" : rts ? ",dg,dg_sigma" : ",dg",
            c->have_dg && rts && c->have_tied ? ",dg_sigma_tied" : "");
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
            if (rts && c->have_tied) {
                out_format_real(b3, 1e5 * c->pr[i].rts_sigma_tied);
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
    ctx.kind = DENOISE_SOFT;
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
