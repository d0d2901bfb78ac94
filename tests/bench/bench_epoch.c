/* Per-epoch cost of the flight filter alone (mechanisation + predict + update), for
 * `make bench`: the stream is read into memory first, then replayed through
 * gis_filter_step REPS times; prints the median and spread of ns per epoch.
 *   bench_epoch STREAM.csv REPS [--callgrind] [--radius] [--lag LAG_S SPACING_S]
 * --callgrind: one pass, no timing; --radius: the radius-3d scheme (default dalembert-2d);
 * --lag: through gis_lag_step with the fixed-lag smoother of g3 (gis/gis_lag.h). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "csv_read.h"
#include "gis/gis_filter.h"
#include "gis/gis_lag.h"

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* kept out of line so that callgrind attributes the per-epoch call alone */
static gis_status one_epoch(gis_filter *f, gis_lag *lag, const gis_input *in, gis_output *out)
{
    gis_lag_output lo;
    return lag != NULL ? gis_lag_step(lag, f, in, out, &lo) : gis_filter_step(f, in, out);
}

int main(int argc, char **argv)
{
    csv_reader rd;
    char err[1024];
    double v[CSV_MAX_COLUMNS];
    unsigned char e[CSV_MAX_COLUMNS];
    gis_input *in = NULL;
    size_t n = 0, cap = 0;
    int reps, r, c[14];
    static const char *names[14] = {"t", "f1", "f2", "f3", "w1", "w2", "w3", "r", "rdot", "rddot", "lat", "dw1", "dw2", "dw3"};
    static gis_filter filter;
    static gis_lag lag;
    gis_lag_config lag_cfg = {0.0, 0.0};
    int radius = 0;
    int a;
    gis_config cfg;
    gis_output out;
    double *ns;
    int callgrind;
    size_t k;
    if (argc < 3) {
        fprintf(stderr, "usage: bench_epoch STREAM.csv REPS [--callgrind]\n");
        return 2;
    }
    reps = atoi(argv[2]);
    callgrind = 0;
    for (a = 3; a < argc; ++a) {
        if (strcmp(argv[a], "--callgrind") == 0) {
            callgrind = 1;
        } else if (strcmp(argv[a], "--radius") == 0) {
            radius = 1;
        } else if (strcmp(argv[a], "--lag") == 0 && a + 2 < argc) {
            lag_cfg.lag_s = atof(argv[a + 1]);
            lag_cfg.spacing_s = atof(argv[a + 2]);
            a += 2;
        } else {
            fprintf(stderr, "bench_epoch: unknown option %s\n", argv[a]);
            return 2;
        }
    }
    if (csv_open(&rd, argv[1], err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    for (k = 0; k < 14; ++k) {
        c[k] = csv_column(&rd, names[k]);
    }
    while (csv_next(&rd, v, e, err, sizeof err) == 1) {
        gis_input *p;
        if (n == cap) {
            cap = cap ? 2 * cap : 4096;
            in = realloc(in, cap * sizeof *in);
            if (!in) {
                return 1;
            }
        }
        p = &in[n++];
        p->t.sec = (int64_t)floor(v[c[0]]);
        p->t.frac = v[c[0]] - floor(v[c[0]]);
        for (k = 0; k < 3; ++k) {
            p->f[k] = v[c[1 + k]];
            p->w[k] = v[c[4 + k]];
            p->dw[k] = c[11 + k] >= 0 ? v[c[11 + k]] : 0.0;
        }
        p->has_dw = c[11] >= 0;
        p->r = v[c[7]];
        p->rdot = v[c[8]];
        p->rddot = v[c[9]];
        p->lat = v[c[10]] * (3.14159265358979323846 / 180.0);
        p->has_gnss = !isnan(p->r) && !isnan(p->rddot);
        p->r_sigma = 0.0;
    }
    csv_close(&rd);
    ns = malloc((size_t)reps * sizeof(double));
    gis_config_default(&cfg, radius ? GIS_SCHEME_RADIUS_3D : GIS_SCHEME_DALEMBERT_2D);
    for (r = 0; r < (callgrind ? 1 : reps); ++r) {
        struct timespec t0, t1;
        gis_filter_init(&filter, &cfg);
        if (lag_cfg.lag_s > 0.0 && gis_lag_init(&lag, &lag_cfg) != GIS_OK) {
            fprintf(stderr, "bench_epoch: lag %g s at a spacing of %g s needs more than %d snapshots\n",
                    lag_cfg.lag_s, lag_cfg.spacing_s, GIS_LAG_MAX_SNAPSHOTS);
            return 2;
        }
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (k = 0; k < n; ++k) {
            one_epoch(&filter, lag_cfg.lag_s > 0.0 ? &lag : NULL, &in[k], &out);
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        ns[r] = ((double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec)) / (double)n;
    }
    if (!callgrind) {
        qsort(ns, (size_t)reps, sizeof(double), cmp);
        printf("epochs=%zu reps=%d median_ns=%.1f min_ns=%.1f max_ns=%.1f g3_last=%.6e\n", n, reps,
               ns[reps / 2], ns[0], ns[reps - 1], out.g[2]);
    } else {
        printf("epochs=%zu g3_last=%.6e\n", n, out.g[2]);
    }
    free(ns);
    free(in);
    return 0;
}
