/* gis sim SCENARIO.ini -o DIR [--noise off] [--seed N]
 *
 * Integrates the scenario's truth with CVODE (truth_sim.h), derives the sensor streams
 * from it with the scenario's error models (sensor_sim.h, gnss_stream.h), and writes
 * DIR/stream.csv (gis-stream/1), DIR/truth.csv (gis-truth/1), DIR/masses.csv, and the same
 * line as a logger and a receiver deliver it, DIR/imu.csv and DIR/gnss.pos
 * (sim_solution.h). The output is the same bit for bit for a given scenario, seed and
 * build. Files appear only when complete. */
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

#include "gnss_stream.h"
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

#define N_OUT 5 /* stream, truth, masses, imu, gnss.pos */

static void put(FILE *fp, double v, int last)
{
    if (isnan(v)) {
        fputs(last ? "nan\n" : "nan,", fp);
    } else {
        fprintf(fp, last ? "%.17g\n" : "%.17g,", v);
    }
}

/* Everything one gis sim holds; sim_cleanup releases it (the one cleanup path). */
typedef struct {
    const char *scn_path, *dir;
    int noise;
    int seed_given;
    unsigned long long seed;
    scenario scn;
    char path[N_OUT][4200];
    out_file of[N_OUT];
    int opened;        /* outputs open, of[0..opened) */
    truth_sim *ts;
    gnss_chain gc;
    long n, gnss_step, n_fixes;
    long *outlier_at;
    double *outlier_sign;
    sim_channel accel, gyro;
    sim_rng rng_gnss;
    char err[1024];
} sim_ctx;

static void sim_cleanup(sim_ctx *c)
{
    int i;
    for (i = 0; i < c->opened; ++i) {
        out_abort(&c->of[i]);
    }
    c->opened = 0;
    truth_sim_free(c->ts);
    c->ts = NULL;
    gnss_chain_free(&c->gc);
    free(c->outlier_at);
    free(c->outlier_sign);
    c->outlier_at = NULL;
    c->outlier_sign = NULL;
}

/* -1: go on; otherwise the exit status. */
static int sim_parse_args(sim_ctx *c, int argc, char **argv)
{
    int i;
    for (i = 0; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "-o") == 0 && i + 1 < argc) {
            c->dir = argv[++i];
        } else if (strcmp(a, "--noise") == 0 && i + 1 < argc) {
            const char *v = argv[++i];
            if (strcmp(v, "off") != 0 && strcmp(v, "on") != 0) {
                fprintf(stderr, "gis sim: --noise takes on or off\n");
                return 2;
            }
            c->noise = strcmp(v, "on") == 0;
        } else if (strcmp(a, "--seed") == 0 && i + 1 < argc) {
            char *end;
            const char *v = argv[++i];
            c->seed = strtoull(v, &end, 10);
            if (*v == '\0' || *end != '\0' || v[0] == '-') {
                fprintf(stderr, "gis sim: --seed takes a whole number >= 0\n");
                return 2;
            }
            c->seed_given = 1;
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage_sim();
            return 0;
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "gis sim: unknown or incomplete option '%s'\n", a);
            usage_sim();
            return 2;
        } else if (!c->scn_path) {
            c->scn_path = a;
        } else {
            fprintf(stderr, "gis sim: unexpected argument '%s'\n", a);
            return 2;
        }
    }
    if (!c->scn_path || !c->dir) {
        usage_sim();
        return 2;
    }
    return -1;
}

/* The scenario and its consistency. -1: go on; otherwise the exit status. */
static int sim_load(sim_ctx *c)
{
    scenario *scn = &c->scn;
    scenario_default(scn);
    if (scenario_load(c->scn_path, scn, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return 1;
    }
    if (c->seed_given) {
        scn->seed = c->seed;
    }
    if (scn->gnss_model == SCN_GNSS_CHAIN) {
        const double q1 = scn->imu_rate / scn->raw_rate;
        const double q2 = scn->raw_rate / scn->gnss_rate;
        if (fabs(q1 - floor(q1 + 0.5)) > 1e-9 || fabs(q2 - floor(q2 + 0.5)) > 1e-9 || q2 < 0.999) {
            fprintf(stderr, "gis sim: %s: [gnss] raw_rate %g Hz must divide imu_rate and be a "
                    "multiple of gnss_rate\n", c->scn_path, scn->raw_rate);
            return 1;
        }
    }
    if (scn->sol.time_offset >= 1.0 / scn->sol.rate) {
        fprintf(stderr, "gis sim: %s: [solution] time_offset %g s must be below 1/rate = %g s\n",
                c->scn_path, scn->sol.time_offset, 1.0 / scn->sol.rate);
        return 1;
    }
    c->n = (long)floor(scn->duration * scn->imu_rate + 0.5);
    c->gnss_step = (long)floor(scn->imu_rate / scn->gnss_rate + 0.5);
    return -1;
}

/* The outputs, the error processes, the chain's raw radius and the outliers. */
static int sim_prepare(sim_ctx *c)
{
    static const char *const names[N_OUT] = {"stream.csv", "truth.csv", "masses.csv", "imu.csv",
                                             "gnss.pos"};
    const scenario *scn = &c->scn;
    if (mkdir(c->dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "gis sim: %s: cannot create directory: %s\n", c->dir, strerror(errno));
        return -1;
    }
    for (c->opened = 0; c->opened < N_OUT; ++c->opened) {
        snprintf(c->path[c->opened], sizeof c->path[c->opened], "%s/%s", c->dir, names[c->opened]);
        if (out_open(&c->of[c->opened], c->path[c->opened], c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis sim: %s\n", c->err);
            return -1;
        }
    }
    {
        const double wa[3] = {scn->accel_h_white, scn->accel_h_white, scn->accel_v_white};
        const double wg[3] = {scn->gyro.white, scn->gyro.white, scn->gyro.white};
        const double z[3] = {0.0, 0.0, 0.0};
        scn_channel off;
        memset(&off, 0, sizeof off);
        off.gm_tau = 1.0;
        sim_channel_init(&c->accel, c->noise ? &scn->accel : &off, c->noise ? wa : z, scn->seed, 1);
        sim_channel_init(&c->gyro, c->noise ? &scn->gyro : &off, c->noise ? wg : z, scn->seed, 2);
    }
    sim_rng_seed(&c->rng_gnss, scn->seed, 10);
    if (scn->gnss_model == SCN_GNSS_CHAIN &&
        gnss_chain_prepare(&c->gc, scn, c->n, c->noise, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s: %s\n", c->scn_path, c->err);
        return -1;
    }
    if (c->noise && scn->outliers > 0 &&
        gnss_pick_outliers(scn, c->n, c->gnss_step, &c->outlier_at, &c->outlier_sign, c->err,
                           sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s: %s\n", c->scn_path, c->err);
        return -1;
    }
    c->ts = truth_sim_new(scn, c->err, sizeof c->err);
    if (!c->ts) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
    }
    return 0;
}

/* Headers (units and the scenario), the masses, and the GNSS solution file. */
static int sim_write_headers(sim_ctx *c)
{
    const scenario *scn = &c->scn;
    char tt[48];
    int i;
    fprintf(c->of[0].fp,
            "# format=gis-stream/1\n# producer=gis sim (CVODE truth, rtol %g)\n# scenario=%s\n"
            "# seed=%llu\n# noise=%s\n# gnss_model=%s\n"
            "# units: t s; f1 f2 f3 m/s^2 specific force, platform E N U; w1 w2 w3 rad/s absolute\n"
            "#   platform rate; r m, rdot m/s, rddot m/s^2 GNSS radius and derivatives (nan: no\n"
            "#   GNSS); lat deg geocentric; dw1 dw2 dw3 rad/s^2 (exact: the paper's Delta = 0)\n"
            "t,f1,f2,f3,w1,w2,w3,r,rdot,rddot,lat,dw1,dw2,dw3\n",
            TRUTH_RTOL, c->scn_path, scn->seed, c->noise ? "on" : "off",
            scn->gnss_model == SCN_GNSS_CHAIN ? "chain" : "white");
    fprintf(c->of[1].fp,
            "# format=gis-truth/1\n# producer=gis sim: CVODE (Adams), rtol %g, atol %g m / %g m/s\n"
            "# scenario=%s\n# seed=%llu\n"
            "# units: t s; g1 g2 g3 m/s^2 anomaly G_true - G_normal, platform E N U; r m; lat lon deg\n"
            "#   geocentric; q m; p m/s; w rad/s; dw rad/s^2; F m/s^2 true specific force; rdot m/s;\n"
            "#   rddot m/s^2; gn1 gn2 gn3 m/s^2 normal field; gnss 1 where the stream has GNSS\n"
            "t,g1,g2,g3,r,lat,lon,q1,q2,q3,p1,p2,p3,w1,w2,w3,dw1,dw2,dw3,F1,F2,F3,rdot,rddot,"
            "gn1,gn2,gn3,gnss\n",
            TRUTH_RTOL, TRUTH_ATOL_POS, TRUTH_ATOL_VEL, c->scn_path, scn->seed);
    sim_solution_format_time(tt, sizeof tt, scn, 0.0);
    fprintf(c->of[3].fp,
            "# format=gis-stream/1\n# producer=gis sim (CVODE truth, rtol %g)\n"
            "# scenario=%s\n# seed=%llu\n# noise=%s\n",
            TRUTH_RTOL, c->scn_path, scn->seed, c->noise ? "on" : "off");
    if (scn->sol.imu_gps_seconds) {
        fputs("# time=gps-seconds\n", c->of[3].fp);
    } else {
        fprintf(c->of[3].fp, "# time=gps-week-seconds week=%.0f\n", scn->sol.start_week);
    }
    fprintf(c->of[3].fp,
            "# sim_t0=%s (the t of truth.csv's t = 0)\n"
            "# units: t s (GPS time base above); f1 f2 f3 m/s^2 specific force, platform E N U;\n"
            "#   w1 w2 w3 rad/s absolute platform rate; dw1 dw2 dw3 rad/s^2\n"
            "t,f1,f2,f3,w1,w2,w3,dw1,dw2,dw3\n", tt);
    c->n_fixes = sim_solution_write(c->of[4].fp, scn, c->noise, c->scn_path, c->err, sizeof c->err);
    if (c->n_fixes < 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
    }
    {
        double pos[SCN_MAX_MASSES][3], gm[SCN_MAX_MASSES];
        const int nm = truth_sim_masses(c->ts, pos, gm, SCN_MAX_MASSES);
        fprintf(c->of[2].fp, "# point masses fixed to the Earth: Earth-fixed Cartesian x y z (m), "
                "geocentric lon lat (deg), radius (m), GM (m^3/s^2)\nx,y,z,lon,lat,radius,gm\n");
        for (i = 0; i < nm; ++i) {
            const double rr = sqrt(pos[i][0] * pos[i][0] + pos[i][1] * pos[i][1] + pos[i][2] * pos[i][2]);
            fprintf(c->of[2].fp, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", pos[i][0], pos[i][1],
                    pos[i][2], atan2(pos[i][1], pos[i][0]) * 180.0 / PI,
                    asin(pos[i][2] / rr) * 180.0 / PI, rr, gm[i]);
        }
    }
    return 0;
}

/* The stream's GNSS at IMU epoch k (NaN without); returns 1 when it has GNSS. */
static int sim_gnss_at(sim_ctx *c, long k, double t, const truth_epoch *te, double gnss[3])
{
    const scenario *scn = &c->scn;
    int have = 0;
    long j;
    gnss[0] = gnss[1] = gnss[2] = NAN;
    if (k % c->gnss_step != 0 || scn_in_gap(scn, t)) {
        return 0;
    }
    if (scn->gnss_model == SCN_GNSS_WHITE) {
        const double e0 = sim_rng_gauss(&c->rng_gnss);
        const double e1 = sim_rng_gauss(&c->rng_gnss);
        const double e2 = sim_rng_gauss(&c->rng_gnss);
        gnss[0] = te->r + (c->noise ? scn->r_white * e0 : 0.0);
        gnss[1] = te->rdot + (c->noise ? scn->rdot_white * e1 : 0.0);
        gnss[2] = te->rddot + (c->noise ? scn->rddot_white * e2 : 0.0);
        have = 1;
    } else {
        have = gnss_chain_at(&c->gc, k / c->gc.step, gnss) == 0;
        if (!have) {
            gnss[0] = gnss[1] = gnss[2] = NAN;
        }
    }
    for (j = 0; j < (c->outlier_at ? c->scn.outliers : 0) && have; ++j) {
        if (c->outlier_at[j] == k) {
            gnss[2] += c->outlier_sign[j] * scn->outlier_size;
        }
    }
    return have;
}

/* One IMU epoch into the stream, the truth and the IMU log. */
static int sim_epoch(sim_ctx *c, long k)
{
    const scenario *scn = &c->scn;
    const double t = (double)k / scn->imu_rate;
    truth_epoch te;
    double ea[3], eg[3], gnss[3];
    char tt[48];
    int have;
    int i;
    if (truth_sim_at(c->ts, t, &te, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
    }
    sim_channel_next(&c->accel, 1.0 / scn->imu_rate, ea);
    sim_channel_next(&c->gyro, 1.0 / scn->imu_rate, eg);
    have = sim_gnss_at(c, k, t, &te, gnss);
    put(c->of[0].fp, t, 0);
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, te.f[i] + ea[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, te.w[i] + eg[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, gnss[i], 0);
    }
    put(c->of[0].fp, have ? te.lat * 180.0 / PI : NAN, 0);
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, te.dw[i], i == 2);
    }
    /* the IMU log: the same samples, t in the GPS time base of [solution] */
    sim_solution_format_time(tt, sizeof tt, scn, t);
    fprintf(c->of[3].fp, "%s,", tt);
    for (i = 0; i < 3; ++i) {
        put(c->of[3].fp, te.f[i] + ea[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[3].fp, te.w[i] + eg[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[3].fp, te.dw[i], i == 2);
    }
    {
        const double row[] = {t, te.g[0], te.g[1], te.g[2], te.r, te.lat * 180.0 / PI,
                              te.lon * 180.0 / PI, te.q[0], te.q[1], te.q[2], te.p[0],
                              te.p[1], te.p[2], te.w[0], te.w[1], te.w[2], te.dw[0],
                              te.dw[1], te.dw[2], te.f[0], te.f[1], te.f[2], te.rdot,
                              te.rddot, te.g_normal[0], te.g_normal[1], te.g_normal[2],
                              (double)have};
        const size_t nr = sizeof row / sizeof row[0];
        size_t j;
        for (j = 0; j < nr; ++j) {
            put(c->of[1].fp, row[j], j + 1 == nr);
        }
    }
    return 0;
}

static int sim_run(sim_ctx *c)
{
    const int is_tty = isatty(STDERR_FILENO);
    double last_progress = now_s();
    long k;
    for (k = 0; k < c->n; ++k) {
        if (sim_epoch(c, k) != 0) {
            return -1;
        }
        if (is_tty && (k & 0x3FF) == 0 && now_s() - last_progress > 0.5) {
            fprintf(stderr, "\rgis sim: %5.1f %% (%ld of %ld epochs)",
                    100.0 * (double)k / (double)c->n, k, c->n);
            last_progress = now_s();
        }
    }
    if (is_tty) {
        fprintf(stderr, "\r%70s\r", "");
    }
    return 0;
}

/* Every output renamed into place, or none left behind. */
static int sim_commit(sim_ctx *c, double t0)
{
    long steps, nf;
    int i;
    truth_sim_stats(c->ts, &steps, &nf);
    for (i = 0; i < N_OUT; ++i) {
        if (out_commit(&c->of[i], c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis sim: %s\n", c->err);
            for (++i; i < N_OUT; ++i) {
                out_abort(&c->of[i]);
            }
            c->opened = 0;
            return -1;
        }
    }
    c->opened = 0;
    fprintf(stderr, "gis sim: %ld epochs (%.0f s at %g Hz), %ld CVODE steps, %ld rhs "
            "evaluations; %.2f s -> %s/{stream,truth,masses,imu}.csv and gnss.pos (%ld fixes)\n",
            c->n, c->scn.duration, c->scn.imu_rate, steps, nf, now_s() - t0, c->dir, c->n_fixes);
    return 0;
}

int cmd_sim(int argc, char **argv)
{
    static sim_ctx ctx;
    const double t0 = now_s();
    int rc;
    memset(&ctx, 0, sizeof ctx);
    ctx.noise = 1;
    if ((rc = sim_parse_args(&ctx, argc, argv)) >= 0 || (rc = sim_load(&ctx)) >= 0) {
        return rc;
    }
    rc = sim_prepare(&ctx) == 0 && sim_write_headers(&ctx) == 0 && sim_run(&ctx) == 0 &&
                 sim_commit(&ctx, t0) == 0
             ? 0
             : 1;
    sim_cleanup(&ctx);
    return rc;
}
