/* The fixed-lag smoother's interface (gis/gis_lag.h) on analytic flights: what it refuses,
 * that a refused epoch changes nothing, when and what it gives out, and that its estimate
 * is a smoother's (its σ below the filter's at the same epoch, and the truth within it).
 * Its values against the numpy reference are in test_fixtures.c (*.lag.csv). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gis/gis_lag.h"
#include "gis_kalman.h"
#include "gis_lag_hooks.h"
#include "tcommon.h"
#include "tflight.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static gis_filter filter;
static gis_lag lag;
static gis_lag before; /* a copy, to see that a refused epoch changes nothing */

static double seconds(gis_time t)
{
    return (double)t.sec + (double)t.frac;
}

static void test_init_refuses_what_it_cannot_hold_and_accepts_the_bound(void)
{
    gis_lag_config c = {GIS_R(120.0), GIS_R(10.0)};
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_init(NULL, &c));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_init(&lag, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    TEST_ASSERT_EQUAL_INT(0, gis_lag_count(&lag));
    c.lag_s = GIS_R(0.0);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_lag_init(&lag, &c));
    c.lag_s = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_lag_init(&lag, &c));
    c.lag_s = GIS_R(INFINITY);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_lag_init(&lag, &c));
    c.lag_s = GIS_R(60.0);
    c.spacing_s = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_lag_init(&lag, &c));
    c.spacing_s = GIS_R(-1.0);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_lag_init(&lag, &c));
    c.spacing_s = GIS_R(0.0);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_lag_init(&lag, &c));
    /* ceil(lag / spacing) + 1 snapshots: exactly GIS_LAG_MAX_SNAPSHOTS is accepted, one
     * more is not */
    c.spacing_s = GIS_R(1.0);
    c.lag_s = GIS_R(GIS_LAG_MAX_SNAPSHOTS - 1);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    c.lag_s = GIS_R(GIS_LAG_MAX_SNAPSHOTS - 1) + GIS_R(0.5);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_lag_init(&lag, &c));
}

static void test_window_and_step_refuse_bad_arguments(void)
{
    gis_lag_config c = {GIS_R(60.0), GIS_R(10.0)};
    gis_lag_estimate e;
    gis_input in;
    gis_output out;
    gis_lag_output lo;
    tflight fl;
    gis_config cfg;
    tflight_paper(&fl);
    tc_input(&fl, 0.0, &in);
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_lag_window(&lag, 0, &e));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_window(&lag, 0, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_step(NULL, &filter, &in, &out, &lo));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_step(&lag, NULL, &in, &out, &lo));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_step(&lag, &filter, NULL, &out, &lo));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_step(&lag, &filter, &in, NULL, &lo));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_step(&lag, &filter, &in, &out, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_lag_window(NULL, 0, &e));
    TEST_ASSERT_EQUAL_INT(0, gis_lag_count(NULL));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_step(&lag, &filter, &in, &out, &lo));
    TEST_ASSERT_EQUAL_INT(1, gis_lag_count(&lag)); /* the first epoch's snapshot */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_window(&lag, 0, &e));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_lag_window(&lag, 1, &e));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_lag_window(&lag, -1, &e));
}

/* The paper's flight with a constant 20 mGal anomaly and rddot noise, 10 Hz, through the
 * smoother with lag_s and spacing_s; checks every estimate given out. */
static void run_and_check(double lag_s, double spacing_s, gis_scheme scheme, long epochs)
{
    gis_lag_config c;
    gis_config cfg;
    tflight fl;
    unsigned long long seed = 7u;
    long given = 0;
    long k;
    double last_sigma = 0.0;
    double sum_z2 = 0.0;
    static double filt_sigma[40000]; /* s: the filter's σ of g3 at each epoch */
    c.lag_s = (gis_real)lag_s;
    c.spacing_s = (gis_real)spacing_s;
    tflight_paper(&fl);
    fl.g3_const = 2e-4;
    gis_config_default(&cfg, scheme);
    if (scheme == GIS_SCHEME_RADIUS_3D) {
        cfg.sensors.radius_sigma = GIS_R(0.03); /* the noise added below (default: 1 m) */
    }
    TEST_ASSERT_TRUE(epochs <= 40000);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    for (k = 0; k < epochs; ++k) {
        gis_input in;
        gis_output out;
        gis_lag_output lo;
        const double t = 0.1 * (double)k;
        tc_input(&fl, t, &in);
        in.rddot += 5e-4 * tflight_gauss(&seed);
        in.r += 0.03 * tflight_gauss(&seed);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_step(&lag, &filter, &in, &out, &lo));
        filt_sigma[k] = (double)out.g_sigma[2];
        TEST_ASSERT_TRUE(lo.window <= (int)ceil(lag_s / spacing_s) + 1);
        if (lo.valid) {
            const double t_ref = seconds(lo.est.t);
            const long k_ref = (long)floor(t_ref * 10.0 + 0.5);
            const double z = (lo.est.g3 - 2e-4) / lo.est.g3_sigma;
            TEST_ASSERT_EQUAL_INT(0, lo.closed);
            /* given out at its lag, one snapshot per spacing, in order */
            TEST_ASSERT_DOUBLE_WITHIN(1e-6, lag_s, t - t_ref);
            TEST_ASSERT_DOUBLE_WITHIN(1e-6, spacing_s * (double)given, t_ref);
            /* a smoother's: below the filter's σ at that epoch (the data after it count);
             * the filter's own σ there is its P_gg before any of them */
            TEST_ASSERT_TRUE(lo.est.g3_sigma < filt_sigma[k_ref]);
            /* given f3 it can only be smaller; the default f3 prior (0.1 mGal) leaves it
             * nearly σ (measured 0.998-0.9995 of it on the fixtures) */
            TEST_ASSERT_TRUE(lo.est.g3_sigma_tied <= lo.est.g3_sigma);
            TEST_ASSERT_TRUE(lo.est.g3_sigma_tied > 0.9 * lo.est.g3_sigma);
            sum_z2 += z * z;
            last_sigma = (double)lo.est.g3_sigma;
            ++given;
        }
    }
    TEST_ASSERT_EQUAL_INT((int)floor((0.1 * (double)(epochs - 1) - lag_s) / spacing_s + 1e-9) + 1,
                          (int)given);
    /* honest σ: the normalised errors average 1 (a constant anomaly: the estimates are
     * correlated, so a loose band, 0.05 to 4, which a σ off by a factor 2 or a sign flip
     * of the smoother's update (errors of many σ) leaves) */
    printf("lag %.0f s, %s: %ld estimates, mean z^2 %.3f\n", lag_s, scheme == GIS_SCHEME_RADIUS_3D ? "radius-3d" : "dalembert-2d", given, sum_z2 / (double)given);
    TEST_ASSERT_TRUE(sum_z2 / (double)given > 0.05 && sum_z2 / (double)given < 4.0);
    TEST_ASSERT_TRUE(last_sigma > 0.0);
}

static void test_gives_each_snapshot_out_at_its_lag_smoothed_2d(void)
{
    run_and_check(60.0, 10.0, GIS_SCHEME_DALEMBERT_2D, 6000);
}

static void test_gives_each_snapshot_out_at_its_lag_smoothed_radius_3d(void)
{
#ifdef GIS_SINGLE_PRECISION
    TEST_IGNORE_MESSAGE("radius-3d needs double precision (|q| - r at 0.5 m in float)");
#endif
    run_and_check(120.0, 10.0, GIS_SCHEME_RADIUS_3D, 6000);
}

/* A vertical accelerometer bias of 30 mGal beside the constant 20 mGal anomaly, and f3's
 * prior said as 30 mGal: the line's offset is shared between g3 and f3 (only g3 − f3 is
 * seen), so σ of the lagged g3 is mostly the offset's and the errors are off by some part
 * of the bias, while the σ given f3 states the error about the line's mean: the normalised
 * errors about their mean average 1 (loose band, 0.05 to 4: the estimates are correlated;
 * a sign flip of the conditioning gives σ_tied > σ, the plain σ gives some 0.01). */
static void test_the_sigma_given_f3_states_the_error_about_the_line_s_offset(void)
{
    const gis_lag_config c = {GIS_R(60.0), GIS_R(10.0)};
    const double bias = 3e-4;
    gis_config cfg;
    tflight fl;
    unsigned long long seed = 11u;
    static double err[1000], sig[1000], sig_tied[1000];
    long n = 0;
    long k;
    long j;
    double mean = 0.0;
    double z2 = 0.0;
    double z2_plain = 0.0;
    tflight_paper(&fl);
    fl.g3_const = 2e-4;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.anomaly.f3_sigma0 = GIS_R(3e-4);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    for (k = 0; k < 9000; ++k) {
        gis_input in;
        gis_output out;
        gis_lag_output lo;
        tc_input(&fl, 0.1 * (double)k, &in);
        in.f[2] += (gis_real)bias;
        in.rddot += 5e-4 * tflight_gauss(&seed);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_step(&lag, &filter, &in, &out, &lo));
        if (lo.valid && n < 1000) {
            err[n] = (double)lo.est.g3 - 2e-4;
            sig[n] = (double)lo.est.g3_sigma;
            sig_tied[n] = (double)lo.est.g3_sigma_tied;
            TEST_ASSERT_TRUE(sig_tied[n] < 0.5 * sig[n]);
            mean += err[n];
            ++n;
        }
    }
    TEST_ASSERT_TRUE(n > 50);
    mean /= (double)n;
    for (j = 0; j < n; ++j) {
        z2 += (err[j] - mean) * (err[j] - mean) / (sig_tied[j] * sig_tied[j]);
        z2_plain += (err[j] - mean) * (err[j] - mean) / (sig[j] * sig[j]);
    }
    printf("offset of the lagged g3 %.3g mGal (bias %.3g); about it, mean z^2 %.3f given f3, "
           "%.4f with the whole sigma\n", 1e5 * mean, 1e5 * bias, z2 / (double)n,
           z2_plain / (double)n);
    TEST_ASSERT_TRUE(fabs(mean) > 0.05 * bias); /* an offset there is, of the bias' size */
    TEST_ASSERT_TRUE(z2 / (double)n > 0.05 && z2 / (double)n < 4.0);
}

/* The filter (2D scheme, cfg) and a 30 s lag every 5 s over the first `epochs` epochs of
 * the flight at 10 Hz. */
static void start_and_run(const tflight *fl, gis_config *cfg, long epochs)
{
    const gis_lag_config c = {GIS_R(30.0), GIS_R(5.0)};
    gis_input in;
    gis_output out;
    gis_lag_output lo;
    long k;
    gis_config_default(cfg, GIS_SCHEME_DALEMBERT_2D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    for (k = 0; k < epochs; ++k) {
        tc_input(fl, 0.1 * (double)k, &in);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_step(&lag, &filter, &in, &out, &lo));
    }
}

static void test_a_refused_epoch_changes_neither_the_filter_nor_the_lag(void)
{
    gis_config cfg;
    tflight fl;
    gis_input in;
    gis_output out;
    gis_lag_output lo;
    static gis_filter filter_before;
    tflight_paper(&fl);
    start_and_run(&fl, &cfg, 400);
    before = lag;
    filter_before = filter;
    tc_input(&fl, 40.0, &in);
    in.f[2] = GIS_R(NAN);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_lag_step(&lag, &filter, &in, &out, &lo));
    TEST_ASSERT_EQUAL_MEMORY(&before, &lag, sizeof lag);
    TEST_ASSERT_EQUAL_MEMORY(&filter_before, &filter, sizeof filter);
}

static void test_a_restart_closes_the_window_and_drains_it_first(void)
{
    gis_config cfg;
    tflight fl;
    gis_input in;
    gis_output out;
    gis_lag_output lo;
    gis_lag_estimate held[GIS_LAG_MAX_SNAPSHOTS];
    int n_held;
    int i;
    long k;
    tflight_paper(&fl);
    fl.g3_const = 1e-4;
    start_and_run(&fl, &cfg, 1000);
    n_held = gis_lag_count(&lag);
    TEST_ASSERT_EQUAL_INT(6, n_held); /* 70 ... 95 s: the last 30 s at 5 s */
    for (i = 0; i < n_held; ++i) {
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_window(&lag, i, &held[i]));
    }
    /* the caller's restart after a gap beyond dt_max: the filter only */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    for (k = 0; k < n_held + 2; ++k) {
        tc_input(&fl, 200.0 + 0.1 * (double)k, &in);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_step(&lag, &filter, &in, &out, &lo));
        if (k < n_held) {
            /* the closed ones first, one per epoch, as they were: the new stretch does
             * not move them */
            TEST_ASSERT_EQUAL_INT(1, lo.valid);
            TEST_ASSERT_EQUAL_INT(1, lo.closed);
            TEST_ASSERT_EQUAL_DOUBLE(seconds(held[k].t), seconds(lo.est.t));
            TEST_ASSERT_EQUAL_DOUBLE(held[k].g3, lo.est.g3);
            TEST_ASSERT_EQUAL_DOUBLE(held[k].g3_sigma, lo.est.g3_sigma);
        } else {
            TEST_ASSERT_EQUAL_INT(0, lo.valid);
        }
    }
    /* the new stretch's first snapshot, at the restart's epoch, is all that is left */
    TEST_ASSERT_EQUAL_INT(1, gis_lag_count(&lag));
}

/* A lag joined to a filter that has run alone: its first snapshot is taken at the first
 * epoch stepped with it (Cov(δx, z) = P's column of g3 then, whenever that is), and it is
 * given out at its lag like any other; a gated outlier on the way moves nothing. */
static void joined_to_a_running_filter(gis_scheme scheme)
{
    gis_lag_config c = {GIS_R(30.0), GIS_R(10.0)};
    gis_config cfg;
    tflight fl;
    gis_input in;
    gis_output out;
    gis_lag_output lo;
    long k;
    int given = 0;
    tflight_paper(&fl);
    fl.g3_const = 2e-4;
    gis_config_default(&cfg, scheme);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    for (k = 0; k < 300; ++k) {
        tc_input(&fl, 0.1 * (double)k, &in);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
    }
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    for (k = 300; k < 1000; ++k) {
        tc_input(&fl, 0.1 * (double)k, &in);
        if (k == 805) {
            /* a gross outlier of this epoch's measurement (after the 60 s of alignment, whose
             * updates would move them, and between snapshots), gated: the snapshots unmoved */
            if (scheme == GIS_SCHEME_RADIUS_3D) {
                in.r += GIS_R(50.0);
            } else {
                in.rddot += GIS_R(5.0);
            }
            before = lag;
        }
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_step(&lag, &filter, &in, &out, &lo));
        if (k == 805) {
            int i;
            TEST_ASSERT_TRUE((out.flags & GIS_FLAG_GATED) != 0);
            for (i = 0; i < lag.count; ++i) {
                TEST_ASSERT_EQUAL_DOUBLE(before.snap[i].z, lag.snap[i].z);
                TEST_ASSERT_EQUAL_DOUBLE(before.snap[i].v, lag.snap[i].v);
            }
        }
        if (lo.valid) {
            TEST_ASSERT_DOUBLE_WITHIN(1e-6, 30.0 + 10.0 * (double)given, seconds(lo.est.t));
            TEST_ASSERT_DOUBLE_WITHIN(1e-6, 30.0, 0.1 * (double)k - seconds(lo.est.t));
            TEST_ASSERT_DOUBLE_WITHIN(4.0 * lo.est.g3_sigma, 2e-4, lo.est.g3);
            ++given;
        }
    }
    TEST_ASSERT_EQUAL_INT(4, given); /* the snapshots of 30, 40, 50 and 60 s, by 99.9 s */
}

static void test_a_lag_joined_to_a_running_filter_2d(void)
{
    joined_to_a_running_filter(GIS_SCHEME_DALEMBERT_2D);
}

static void test_a_lag_joined_to_a_running_filter_radius_3d(void)
{
#ifdef GIS_SINGLE_PRECISION
    TEST_IGNORE_MESSAGE("radius-3d needs double precision (|q| - r at 0.5 m in float)");
#endif
    joined_to_a_running_filter(GIS_SCHEME_RADIUS_3D);
}

/* The filter's conditioning scales a capped state's row of P; the smoother scales the
 * same row of its map T by the factor the conditioning reported, once: the factor is
 * reset, so a later conditioning that caps nothing moves no row. */
static void test_a_capped_variance_scales_the_map_once(void)
{
    gis_lag_config c = {GIS_R(120.0), GIS_R(10.0)};
    gis_kf kf;
    gis_real floor_v[GIS_NX];
    gis_real cap_v[GIS_NX];
    int i;
    int j;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &c));
    memset(&kf, 0, sizeof kf);
    for (i = 0; i < GIS_NX; ++i) {
        kf.active[i] = (unsigned char)(i != GIS_G1 && i != GIS_G2);
        kf.p[i][i] = 1.0;
        floor_v[i] = 1e-6;
        cap_v[i] = 2.0;
    }
    /* capped to 2: its row scaled by √(2/8) = 0.5; f3 is 7th in the compact order (g1, g2
     * inactive), not at its index in the layout */
    kf.p[GIS_F3][GIS_F3] = 8.0;
    gis_kf_activate(&kf);
    TEST_ASSERT_EQUAL_INT(1, gis_kf_condition(&kf, floor_v, cap_v, lag.cap_scale));
    gis_lag_condition(&lag, &kf);
    for (i = 0; i < kf.n_active; ++i) {
        for (j = 0; j < kf.n_active; ++j) {
            const double expected = i != j ? 0.0 : (kf.idx[i] == GIS_F3 ? 0.5 : 1.0);
            TEST_ASSERT_EQUAL_DOUBLE(expected, lag.map[lag.map_cur][i][j]);
        }
        TEST_ASSERT_EQUAL_DOUBLE(1.0, lag.cap_scale[i]);
    }
    TEST_ASSERT_EQUAL_INT(0, gis_kf_condition(&kf, floor_v, cap_v, lag.cap_scale));
    gis_lag_condition(&lag, &kf);
    TEST_ASSERT_EQUAL_INT(GIS_F3, kf.idx[7]);
    TEST_ASSERT_EQUAL_DOUBLE(0.5, lag.map[lag.map_cur][7][7]);
    TEST_ASSERT_EQUAL_DOUBLE(1.0, lag.map[lag.map_cur][0][0]);
}

static void test_its_storage_is_far_below_the_board_budget(void)
{
    /* RAM on a Cortex-M7 for 120 s: the limit is 64 kB; the whole gis_lag (its snapshots,
     * the map T and its scratch) for GIS_LAG_MAX_SNAPSHOTS = 16, double precision, is
     * 5.4 kB (2.8 kB in single precision) */
    TEST_ASSERT_TRUE(sizeof(gis_lag) < 8192u);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_init_refuses_what_it_cannot_hold_and_accepts_the_bound);
    RUN_TEST(test_window_and_step_refuse_bad_arguments);
    RUN_TEST(test_gives_each_snapshot_out_at_its_lag_smoothed_2d);
    RUN_TEST(test_gives_each_snapshot_out_at_its_lag_smoothed_radius_3d);
    RUN_TEST(test_the_sigma_given_f3_states_the_error_about_the_line_s_offset);
    RUN_TEST(test_a_refused_epoch_changes_neither_the_filter_nor_the_lag);
    RUN_TEST(test_a_restart_closes_the_window_and_drains_it_first);
    RUN_TEST(test_a_lag_joined_to_a_running_filter_2d);
    RUN_TEST(test_a_lag_joined_to_a_running_filter_radius_3d);
    RUN_TEST(test_a_capped_variance_scales_the_map_once);
    RUN_TEST(test_its_storage_is_far_below_the_board_budget);
    return UNITY_END();
}
