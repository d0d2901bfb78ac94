/* gis sim SCENARIO.ini -o DIR [--noise off] [--seed N]
 *
 * Integrates the scenario's truth with CVODE (truth_sim.h), derives the sensor streams
 * from it with the scenario's error models (sensor_sim.h), and writes DIR/stream.csv
 * (gis-stream/1), DIR/truth.csv (gis-truth/1) and DIR/masses.csv. The output is the same
 * bit for bit for a given scenario, seed and build. Files appear only when complete. */
#define _POSIX_C_SOURCE 200809L
#include "commands.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "out_file.h"
#include "scenario.h"
#include "sensor_sim.h"
#include "sim_solution.h"
#include "truth_sim.h"

#define PI 3.14159265358979323846

static void usage_sim(void)
{
    fprintf(stderr, "usage: gis sim SCENARIO.ini -o DIR [--noise off] [--seed N]\n");
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int in_gap(const scenario *s, double t)
{
    int k;
    for (k = 0; k < s->n_gaps; ++k) {
        if (t >= s->gaps[k][0] && t < s->gaps[k][1]) {
            return 1;
        }
    }
    return 0;
}

#define N_OUT 5 /* stream, truth, masses, imu, gnss.pos */

static void put(FILE *fp, double v, int last)
{
    if (isnan(v)) {
        fputs(last ? "nan\n" : "nan,", fp);
    } else {
        fprintf(fp, last ? "%.17g\n" : "%.17g,", v);
    }
}

/* Raw-radius GNSS chain (scenario.h): raw radius at raw_rate with white and Gauss–Markov
 * errors, smoothed by a centred least-squares quadratic over the window. */
typedef struct {
    long n_raw;
    long step;       /* IMU epochs per raw epoch */
    int half;        /* samples on each side of the centre */
    double *raw;     /* measured raw radius, NaN in gaps */
    double w[3][41 * 20 + 1]; /* weights giving r, ṙ, r̈ at the centre */
} gnss_chain;

static int chain_weights(gnss_chain *gc, double rate)
{
    /* normal equations of [1 τ τ²] over τ_j = j/rate, j = −m..m; by symmetry the odd
     * moments vanish: r = (S4 Σy − S2 Σyτ²)/(S0 S4 − S2²), ṙ = Σyτ/S2,
     * r̈ = 2 (S0 Σyτ² − S2 Σy)/(S0 S4 − S2²) */
    const int m = gc->half;
    double s0 = 0, s2 = 0, s4 = 0, det;
    int j;
    for (j = -m; j <= m; ++j) {
        const double tau = j / rate;
        s0 += 1.0;
        s2 += tau * tau;
        s4 += tau * tau * tau * tau;
    }
    det = s0 * s4 - s2 * s2;
    if (m < 2 || !(det > 0.0)) {
        return -1;
    }
    for (j = -m; j <= m; ++j) {
        const double tau = j / rate;
        gc->w[0][j + m] = (s4 - s2 * tau * tau) / det;
        gc->w[1][j + m] = tau / s2;
        gc->w[2][j + m] = 2.0 * (s0 * tau * tau - s2) / det;
    }
    return 0;
}

/* Smoothed r, ṙ, r̈ at raw index c; 0 ok, -1 when the window is incomplete. */
static int chain_at(const gnss_chain *gc, long c, double out[3])
{
    int j;
    if (c - gc->half < 0 || c + gc->half >= gc->n_raw) {
        return -1;
    }
    out[0] = out[1] = out[2] = 0.0;
    for (j = -gc->half; j <= gc->half; ++j) {
        const double y = gc->raw[c + j];
        if (isnan(y)) {
            return -1;
        }
        out[0] += gc->w[0][j + gc->half] * y;
        out[1] += gc->w[1][j + gc->half] * y;
        out[2] += gc->w[2][j + gc->half] * y;
    }
    return 0;
}

int cmd_sim(int argc, char **argv)
{
    const char *scn_path = NULL;
    const char *dir = NULL;
    int noise = 1;
    int seed_given = 0;
    unsigned long long seed = 0;
    scenario scn;
    char err[1024];
    char path[N_OUT][4200];
    out_file of[N_OUT];
    long n_fixes = 0;
    int opened = 0;
    truth_sim *ts = NULL;
    gnss_chain gc;
    long n, k, gnss_step, n_outliers = 0;
    long *outlier_at = NULL;
    double *outlier_sign = NULL;
    sim_channel accel, gyro;
    sim_rng rng_gnss, rng_pick, rng_chain;
    double raw_gm = 0.0;
    int is_tty = isatty(STDERR_FILENO);
    double t0 = now_s(), last_progress = t0;
    int i;

    memset(&gc, 0, sizeof gc);
    for (i = 0; i < argc; ++i) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) {
            dir = argv[++i];
        } else if (strcmp(argv[i], "--noise") == 0 && i + 1 < argc) {
            const char *v = argv[++i];
            if (strcmp(v, "off") == 0) {
                noise = 0;
            } else if (strcmp(v, "on") == 0) {
                noise = 1;
            } else {
                fprintf(stderr, "gis sim: --noise takes on or off\n");
                return 2;
            }
        } else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
            char *end;
            const char *v = argv[++i];
            seed = strtoull(v, &end, 10);
            if (*v == '\0' || *end != '\0' || v[0] == '-') {
                fprintf(stderr, "gis sim: --seed takes a whole number >= 0\n");
                return 2;
            }
            seed_given = 1;
        } else if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            usage_sim();
            return 0;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "gis sim: unknown or incomplete option '%s'\n", argv[i]);
            usage_sim();
            return 2;
        } else if (!scn_path) {
            scn_path = argv[i];
        } else {
            fprintf(stderr, "gis sim: unexpected argument '%s'\n", argv[i]);
            return 2;
        }
    }
    if (!scn_path || !dir) {
        usage_sim();
        return 2;
    }
    scenario_default(&scn);
    if (scenario_load(scn_path, &scn, err, sizeof err) != 0) {
        fprintf(stderr, "gis sim: %s\n", err);
        return 1;
    }
    if (seed_given) {
        scn.seed = seed;
    }
    if (scn.gnss_model == SCN_GNSS_CHAIN) {
        const double q1 = scn.imu_rate / scn.raw_rate;
        const double q2 = scn.raw_rate / scn.gnss_rate;
        if (fabs(q1 - floor(q1 + 0.5)) > 1e-9 || fabs(q2 - floor(q2 + 0.5)) > 1e-9 || q2 < 0.999) {
            fprintf(stderr, "gis sim: %s: [gnss] raw_rate %g Hz must divide imu_rate and be a "
                    "multiple of gnss_rate\n", scn_path, scn.raw_rate);
            return 1;
        }
    }
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "gis sim: %s: cannot create directory: %s\n", dir, strerror(errno));
        return 1;
    }
    snprintf(path[0], sizeof path[0], "%s/stream.csv", dir);
    snprintf(path[1], sizeof path[1], "%s/truth.csv", dir);
    snprintf(path[2], sizeof path[2], "%s/masses.csv", dir);
    snprintf(path[3], sizeof path[3], "%s/imu.csv", dir);
    snprintf(path[4], sizeof path[4], "%s/gnss.pos", dir);
    if (scn.sol.time_offset >= 1.0 / scn.sol.rate) {
        fprintf(stderr, "gis sim: %s: [solution] time_offset %g s must be below 1/rate = %g s\n",
                scn_path, scn.sol.time_offset, 1.0 / scn.sol.rate);
        return 1;
    }
    for (opened = 0; opened < N_OUT; ++opened) {
        if (out_open(&of[opened], path[opened], err, sizeof err) != 0) {
            fprintf(stderr, "gis sim: %s\n", err);
            goto fail;
        }
    }
    n = (long)floor(scn.duration * scn.imu_rate + 0.5);
    gnss_step = (long)floor(scn.imu_rate / scn.gnss_rate + 0.5);
    {
        const double wa[3] = {scn.accel_h_white, scn.accel_h_white, scn.accel_v_white};
        const double wg[3] = {scn.gyro.white, scn.gyro.white, scn.gyro.white};
        const double z[3] = {0.0, 0.0, 0.0};
        scn_channel off;
        memset(&off, 0, sizeof off);
        off.gm_tau = 1.0;
        sim_channel_init(&accel, noise ? &scn.accel : &off, noise ? wa : z, scn.seed, 1);
        sim_channel_init(&gyro, noise ? &scn.gyro : &off, noise ? wg : z, scn.seed, 2);
    }
    sim_rng_seed(&rng_gnss, scn.seed, 10);
    sim_rng_seed(&rng_pick, scn.seed, 11);
    sim_rng_seed(&rng_chain, scn.seed, 12);

    /* pass 1 for the GNSS chain: the raw radius at raw epochs */
    if (scn.gnss_model == SCN_GNSS_CHAIN) {
        truth_epoch te;
        gc.step = (long)floor(scn.imu_rate / scn.raw_rate + 0.5);
        gc.n_raw = (n + gc.step - 1) / gc.step;
        gc.half = (int)floor(0.5 * scn.window * scn.raw_rate);
        if (gc.half > 20 * 20 || chain_weights(&gc, scn.raw_rate) != 0) {
            fprintf(stderr, "gis sim: %s: [gnss] window %g s gives an unusable smoothing "
                    "window at %g Hz\n", scn_path, scn.window, scn.raw_rate);
            goto fail;
        }
        gc.raw = malloc((size_t)gc.n_raw * sizeof *gc.raw);
        ts = truth_sim_new(&scn, err, sizeof err);
        if (!gc.raw || !ts) {
            fprintf(stderr, "gis sim: %s\n", gc.raw ? err : "out of memory");
            goto fail;
        }
        for (k = 0; k < gc.n_raw; ++k) {
            const double t = (double)(k * gc.step) / scn.imu_rate;
            double a;
            if (truth_sim_at(ts, t, &te, err, sizeof err) != 0) {
                fprintf(stderr, "gis sim: %s\n", err);
                goto fail;
            }
            a = exp(-1.0 / (scn.raw_rate * scn.raw_gm_tau));
            raw_gm = k == 0 ? scn.raw_gm_sigma * sim_rng_gauss(&rng_chain)
                            : a * raw_gm + scn.raw_gm_sigma * sqrt(1.0 - a * a) * sim_rng_gauss(&rng_chain);
            gc.raw[k] = te.r + (noise ? raw_gm + scn.raw_white * sim_rng_gauss(&rng_chain) : 0.0);
            if (in_gap(&scn, t)) {
                gc.raw[k] = NAN;
            }
        }
        truth_sim_free(ts);
        ts = NULL;
    }
    /* the epochs that get a gross r̈ outlier, drawn among the GNSS epochs */
    if (noise && scn.outliers > 0) {
        long n_gnss = (n + gnss_step - 1) / gnss_step;
        outlier_at = malloc((size_t)scn.outliers * sizeof *outlier_at);
        outlier_sign = malloc((size_t)scn.outliers * sizeof *outlier_sign);
        if (!outlier_at || !outlier_sign || n_gnss < 20 + scn.outliers) {
            fprintf(stderr, "gis sim: %s: [gnss] outliers: too many for %ld GNSS epochs\n",
                    scn_path, n_gnss);
            goto fail;
        }
        while (n_outliers < scn.outliers) {
            long pick = 10 + (long)(sim_rng_uniform(&rng_pick) * (double)(n_gnss - 10));
            long j;
            int dup = 0;
            for (j = 0; j < n_outliers; ++j) {
                dup |= outlier_at[j] == pick * gnss_step;
            }
            if (!dup) {
                outlier_sign[n_outliers] = sim_rng_uniform(&rng_pick) < 0.5 ? -1.0 : 1.0;
                outlier_at[n_outliers++] = pick * gnss_step;
            }
        }
    }
    ts = truth_sim_new(&scn, err, sizeof err);
    if (!ts) {
        fprintf(stderr, "gis sim: %s\n", err);
        goto fail;
    }
    /* headers: units and the scenario */
    fprintf(of[0].fp,
            "# format=gis-stream/1\n# producer=gis sim (CVODE truth, rtol %g)\n# scenario=%s\n"
            "# seed=%llu\n# noise=%s\n# gnss_model=%s\n"
            "# units: t s; f1 f2 f3 m/s^2 specific force, platform E N U; w1 w2 w3 rad/s absolute\n"
            "#   platform rate; r m, rdot m/s, rddot m/s^2 GNSS radius and derivatives (nan: no\n"
            "#   GNSS); lat deg geocentric; dw1 dw2 dw3 rad/s^2 (exact: the paper's Delta = 0)\n"
            "t,f1,f2,f3,w1,w2,w3,r,rdot,rddot,lat,dw1,dw2,dw3\n",
            TRUTH_RTOL, scn_path, scn.seed, noise ? "on" : "off",
            scn.gnss_model == SCN_GNSS_CHAIN ? "chain" : "white");
    fprintf(of[1].fp,
            "# format=gis-truth/1\n# producer=gis sim: CVODE (Adams), rtol %g, atol %g m / %g m/s\n"
            "# scenario=%s\n# seed=%llu\n"
            "# units: t s; g1 g2 g3 m/s^2 anomaly G_true - G_normal, platform E N U; r m; lat lon deg\n"
            "#   geocentric; q m; p m/s; w rad/s; dw rad/s^2; F m/s^2 true specific force; rdot m/s;\n"
            "#   rddot m/s^2; gn1 gn2 gn3 m/s^2 normal field; gnss 1 where the stream has GNSS\n"
            "t,g1,g2,g3,r,lat,lon,q1,q2,q3,p1,p2,p3,w1,w2,w3,dw1,dw2,dw3,F1,F2,F3,rdot,rddot,"
            "gn1,gn2,gn3,gnss\n",
            TRUTH_RTOL, TRUTH_ATOL_POS, TRUTH_ATOL_VEL, scn_path, scn.seed);
    {
        char tt[48];
        sim_solution_format_time(tt, sizeof tt, &scn, 0.0);
        fprintf(of[3].fp,
                "# format=gis-stream/1\n# producer=gis sim (CVODE truth, rtol %g)\n"
                "# scenario=%s\n# seed=%llu\n# noise=%s\n",
                TRUTH_RTOL, scn_path, scn.seed, noise ? "on" : "off");
        if (scn.sol.imu_gps_seconds) {
            fputs("# time=gps-seconds\n", of[3].fp);
        } else {
            fprintf(of[3].fp, "# time=gps-week-seconds week=%.0f\n", scn.sol.start_week);
        }
        fprintf(of[3].fp,
                "# sim_t0=%s (the t of truth.csv's t = 0)\n"
                "# units: t s (GPS time base above); f1 f2 f3 m/s^2 specific force, platform E N U;\n"
                "#   w1 w2 w3 rad/s absolute platform rate; dw1 dw2 dw3 rad/s^2\n"
                "t,f1,f2,f3,w1,w2,w3,dw1,dw2,dw3\n", tt);
        n_fixes = sim_solution_write(of[4].fp, &scn, noise, scn_path, err, sizeof err);
        if (n_fixes < 0) {
            fprintf(stderr, "gis sim: %s\n", err);
            goto fail;
        }
    }
    {
        double pos[SCN_MAX_MASSES][3], gm[SCN_MAX_MASSES];
        int nm = truth_sim_masses(ts, pos, gm, SCN_MAX_MASSES);
        fprintf(of[2].fp, "# point masses fixed to the Earth: Earth-fixed Cartesian x y z (m), "
                "geocentric lon lat (deg), radius (m), GM (m^3/s^2)\nx,y,z,lon,lat,radius,gm\n");
        for (i = 0; i < nm; ++i) {
            const double rr = sqrt(pos[i][0] * pos[i][0] + pos[i][1] * pos[i][1] + pos[i][2] * pos[i][2]);
            fprintf(of[2].fp, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", pos[i][0], pos[i][1],
                    pos[i][2], atan2(pos[i][1], pos[i][0]) * 180.0 / PI,
                    asin(pos[i][2] / rr) * 180.0 / PI, rr, gm[i]);
        }
    }
    for (k = 0; k < n; ++k) {
        const double t = (double)k / scn.imu_rate;
        truth_epoch te;
        double ea[3], eg[3], gnss[3] = {NAN, NAN, NAN};
        double lat_deg = NAN;
        int have = 0;
        long j;
        if (truth_sim_at(ts, t, &te, err, sizeof err) != 0) {
            fprintf(stderr, "gis sim: %s\n", err);
            goto fail;
        }
        sim_channel_next(&accel, 1.0 / scn.imu_rate, ea);
        sim_channel_next(&gyro, 1.0 / scn.imu_rate, eg);
        if (k % gnss_step == 0 && !in_gap(&scn, t)) {
            if (scn.gnss_model == SCN_GNSS_WHITE) {
                const double e0 = sim_rng_gauss(&rng_gnss);
                const double e1 = sim_rng_gauss(&rng_gnss);
                const double e2 = sim_rng_gauss(&rng_gnss);
                gnss[0] = te.r + (noise ? scn.r_white * e0 : 0.0);
                gnss[1] = te.rdot + (noise ? scn.rdot_white * e1 : 0.0);
                gnss[2] = te.rddot + (noise ? scn.rddot_white * e2 : 0.0);
                have = 1;
            } else {
                have = chain_at(&gc, k / gc.step, gnss) == 0;
                if (!have) {
                    gnss[0] = gnss[1] = gnss[2] = NAN;
                }
            }
            for (j = 0; j < n_outliers && have; ++j) {
                if (outlier_at[j] == k) {
                    gnss[2] += outlier_sign[j] * scn.outlier_size;
                }
            }
            if (have) {
                lat_deg = te.lat * 180.0 / PI;
            }
        }
        put(of[0].fp, t, 0);
        for (i = 0; i < 3; ++i) {
            put(of[0].fp, te.f[i] + ea[i], 0);
        }
        for (i = 0; i < 3; ++i) {
            put(of[0].fp, te.w[i] + eg[i], 0);
        }
        put(of[0].fp, gnss[0], 0);
        put(of[0].fp, gnss[1], 0);
        put(of[0].fp, gnss[2], 0);
        put(of[0].fp, lat_deg, 0);
        put(of[0].fp, te.dw[0], 0);
        put(of[0].fp, te.dw[1], 0);
        put(of[0].fp, te.dw[2], 1);
        {
            /* the IMU log: the same samples, t in the GPS time base of [solution] */
            char tt[48];
            sim_solution_format_time(tt, sizeof tt, &scn, t);
            fprintf(of[3].fp, "%s,", tt);
            for (i = 0; i < 3; ++i) {
                put(of[3].fp, te.f[i] + ea[i], 0);
            }
            for (i = 0; i < 3; ++i) {
                put(of[3].fp, te.w[i] + eg[i], 0);
            }
            put(of[3].fp, te.dw[0], 0);
            put(of[3].fp, te.dw[1], 0);
            put(of[3].fp, te.dw[2], 1);
        }
        {
            const double row[] = {t, te.g[0], te.g[1], te.g[2], te.r, te.lat * 180.0 / PI,
                                  te.lon * 180.0 / PI, te.q[0], te.q[1], te.q[2], te.p[0],
                                  te.p[1], te.p[2], te.w[0], te.w[1], te.w[2], te.dw[0],
                                  te.dw[1], te.dw[2], te.f[0], te.f[1], te.f[2], te.rdot,
                                  te.rddot, te.g_normal[0], te.g_normal[1], te.g_normal[2],
                                  (double)have};
            const size_t nr = sizeof row / sizeof row[0];
            size_t c;
            for (c = 0; c < nr; ++c) {
                put(of[1].fp, row[c], c + 1 == nr);
            }
        }
        if (is_tty && (k & 0x3FF) == 0) {
            double tn = now_s();
            if (tn - last_progress > 0.5) {
                fprintf(stderr, "\rgis sim: %5.1f %% (%ld of %ld epochs)", 100.0 * (double)k / (double)n, k, n);
                last_progress = tn;
            }
        }
    }
    if (is_tty) {
        fprintf(stderr, "\r%70s\r", "");
    }
    {
        long steps, nf;
        truth_sim_stats(ts, &steps, &nf);
        for (i = 0; i < N_OUT; ++i) {
            if (out_commit(&of[i], err, sizeof err) != 0) {
                fprintf(stderr, "gis sim: %s\n", err);
                for (++i; i < N_OUT; ++i) {
                    out_abort(&of[i]);
                }
                opened = 0;
                goto fail;
            }
        }
        fprintf(stderr, "gis sim: %ld epochs (%.0f s at %g Hz), %ld CVODE steps, %ld rhs "
                "evaluations; %.2f s -> %s/{stream,truth,masses,imu}.csv and gnss.pos (%ld fixes)\n",
                n, scn.duration, scn.imu_rate, steps, nf, now_s() - t0, dir, n_fixes);
    }
    truth_sim_free(ts);
    free(gc.raw);
    free(outlier_at);
    free(outlier_sign);
    return 0;
fail:
    for (i = 0; i < opened; ++i) {
        out_abort(&of[i]);
    }
    truth_sim_free(ts);
    free(gc.raw);
    free(outlier_at);
    free(outlier_sign);
    return 1;
}
