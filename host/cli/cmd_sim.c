/* gis sim SCENARIO.ini -o DIR [--noise off] [--seed N]
 *
 * Integrates the scenario's truth with CVODE (truth_sim.h), derives the sensor streams
 * from it with the scenario's error models (sensor_sim.h, gnss_stream.h), and writes
 * DIR/stream.csv (gis-stream/1), DIR/truth.csv (gis-truth/1), DIR/masses.csv, and the same
 * line as a logger and a receiver deliver it, DIR/imu.csv and DIR/gnss.pos
 * (sim_solution.h); with a [strapdown] section also DIR/imu_body.csv (gis-imu/1, the
 * body-frame increments of a strapdown IMU) and DIR/imu_ref.csv (a perfect platform with the
 * same sensors), strapdown_sim.h. The output is the same bit for bit for a given scenario, seed and
 * build. Files appear only when complete. */
#define _POSIX_C_SOURCE 200809L
#include "commands.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli_args.h"
#include "clock.h"
#include "gnss_stream.h"
#include "out_file.h"
#include "scenario.h"
#include "sensor_sim.h"
#include "sim_output.h"
#include "strapdown_sim.h"
#include "truth_sim.h"

#define PI 3.14159265358979323846

static void usage_sim(void)
{
    fprintf(stderr, "usage: gis sim SCENARIO.ini -o DIR [--noise off] [--seed N]\n");
}

/* Everything one gis sim holds; sim_cleanup releases it (the one cleanup path). */
typedef struct {
    const char *scn_path, *dir;
    int noise;
    int seed_given;
    unsigned long long seed;
    scenario scn;
    sim_output out;
    truth_sim *ts;
    gnss_chain gc;
    long n, gnss_step, n_fixes;
    long *outlier_at;
    double *outlier_sign;
    sim_channel accel, gyro;
    strapdown_sensors sds;
    strapdown_sensors platform_sensors; /* [imu] grade: the platform IMU's sensors */
    sim_rng rng_gnss;
    char err[1024];
} sim_ctx;

static void sim_cleanup(sim_ctx *c)
{
    sim_output_abort(&c->out);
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
    int noise_off = 1 - c->noise; /* index in "on|off" */
    const cli_option opts[] = {
        {"-o", CLI_TEXT, &c->dir, NULL, 0, 0, NULL, NULL},
        {"--noise", CLI_CHOICE, &noise_off, "on|off", 0, 0, NULL, NULL},
        {"--seed", CLI_COUNT, &c->seed, NULL, 0, 0, "the noise seed", &c->seed_given},
    };
    const int rc = cli_parse("sim", usage_sim, opts, sizeof opts / sizeof opts[0], argc, argv,
                             &c->scn_path);
    if (rc >= 0) {
        return rc;
    }
    c->noise = noise_off == 0;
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
    const scenario *scn = &c->scn;
    if (sim_output_open(&c->out, c->dir, scn->sd.on, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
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
    strapdown_sensors_init(&c->sds, scn->sd.grade, scn->seed, 20u, c->noise);
    strapdown_sensors_init(&c->platform_sensors,
                           scn->imu_grade == SCN_IMU_PER_SAMPLE ? SCN_GRADE_PERFECT : scn->imu_grade,
                           scn->seed, 30u, c->noise);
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
    if (sim_output_headers(&c->out, &c->scn, c->scn_path, c->noise, c->ts, &c->n_fixes, c->err,
                           sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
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

/* The strapdown logs' row of epoch k at t: the true increments over the interval ending
 * at t (those of the first row, whose interval starts before the truth, are its rates at
 * t = 0 times the interval) through the sensors, and the reference platform's errors. The
 * increments' quadrature nodes lie before t, so this runs before the truth is taken at t. */
static int sim_strapdown_epoch(sim_ctx *c, long k, double t, double body[6], double ef[3],
                               double ew[3])
{
    const scenario *scn = &c->scn;
    const double h = 1.0 / scn->imu_rate;
    double dth[3], dv[3], dth_m[3], dv_m[3], e[3], q[4], wpb[3];
    int i;
    if (k > 0) {
        if (strapdown_true_increments(c->ts, scn, t - h, t, dth, dv, c->err, sizeof c->err) != 0) {
            return -1;
        }
    } else if (strapdown_body_rates(c->ts, scn, 0.0, dth, dv, c->err, sizeof c->err) != 0) {
        return -1;
    } else {
        for (i = 0; i < 3; ++i) {
            dth[i] *= h;
            dv[i] *= h;
        }
    }
    strapdown_measure(&c->sds, h, dth, dv, dth_m, dv_m);
    strapdown_attitude(scn, t, q, wpb);
    for (i = 0; i < 3; ++i) {
        e[i] = (dth_m[i] - dth[i]) / h;
    }
    quat_rotate(q, e, ew);
    for (i = 0; i < 3; ++i) {
        e[i] = (dv_m[i] - dv[i]) / h;
    }
    quat_rotate(q, e, ef);
    for (i = 0; i < 3; ++i) {
        body[i] = dth_m[i];
        body[3 + i] = dv_m[i];
    }
    if (scn->sd.rates) {
        /* the rates at t, with the errors of the interval's increments as rates */
        double w_b[3], f_b[3];
        if (strapdown_body_rates(c->ts, scn, t, w_b, f_b, c->err, sizeof c->err) != 0) {
            return -1;
        }
        for (i = 0; i < 3; ++i) {
            body[i] = w_b[i] + (dth_m[i] - dth[i]) / h;
            body[3 + i] = f_b[i] + (dv_m[i] - dv[i]) / h;
        }
    }
    return 0;
}

/* One IMU epoch into the stream, the truth and the IMU log. */
static int sim_epoch(sim_ctx *c, long k)
{
    const scenario *scn = &c->scn;
    const double t = (double)k / scn->imu_rate;
    truth_epoch te;
    double ea[3], eg[3], gnss[3], body[6], ef[3], ew[3];
    int have;
    if (scn->sd.on && sim_strapdown_epoch(c, k, t, body, ef, ew) != 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
    }
    if (truth_sim_at(c->ts, t, &te, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
    }
    if (scn->sd.on) {
        sim_output_strapdown(&c->out, scn, t, body, &te, ef, ew);
    }
    if (scn->imu_grade == SCN_IMU_PER_SAMPLE) {
        sim_channel_next(&c->accel, 1.0 / scn->imu_rate, ea);
        sim_channel_next(&c->gyro, 1.0 / scn->imu_rate, eg);
    } else {
        strapdown_platform_errors(&c->platform_sensors, 1.0 / scn->imu_rate, te.w, te.f, eg, ea);
    }
    have = sim_gnss_at(c, k, t, &te, gnss);
    sim_output_epoch(&c->out, scn, t, &te, ea, eg, gnss, have);
    return 0;
}

static int sim_run(sim_ctx *c)
{
    const int is_tty = isatty(STDERR_FILENO);
    double last_progress = clock_now_s();
    long k;
    for (k = 0; k < c->n; ++k) {
        if (sim_epoch(c, k) != 0) {
            return -1;
        }
        if (is_tty && (k & 0x3FF) == 0 && clock_now_s() - last_progress > 0.5) {
            fprintf(stderr, "\rgis sim: %5.1f %% (%ld of %ld epochs)",
                    100.0 * (double)k / (double)c->n, k, c->n);
            last_progress = clock_now_s();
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
    truth_sim_stats(c->ts, &steps, &nf);
    if (sim_output_commit(&c->out, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis sim: %s\n", c->err);
        return -1;
    }
    fprintf(stderr, "gis sim: %ld epochs (%.0f s at %g Hz), %ld CVODE steps, %ld rhs "
            "evaluations; %.2f s -> %s/{stream,truth,masses,imu%s}.csv and gnss%s.pos (%ld fixes)\n",
            c->n, c->scn.duration, c->scn.imu_rate, steps, nf, clock_now_s() - t0, c->dir,
            c->scn.sd.on ? ",imu_body,imu_ref" : "", c->scn.sd.on ? "{,_imu}" : "", c->n_fixes);
    return 0;
}

int cmd_sim(int argc, char **argv)
{
    static sim_ctx ctx;
    const double t0 = clock_now_s();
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
