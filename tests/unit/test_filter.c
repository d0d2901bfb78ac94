/* The flight filter end to end on analytic flights: convergence, covariance health over
 * many epochs, refusal of bad inputs without side effects, gaps, rates and outliers. */
#include <math.h>
#include <string.h>

#include "gis/gis_filter.h"
#include "gis_filter_impl.h" /* white-box: which prediction form ran */
#include "tcommon.h"
#include "tflight.h"
#include "unity.h"

#ifndef GIS_TEST_LONG_EPOCHS
#define GIS_TEST_LONG_EPOCHS 1000000L
#endif

void setUp(void) {}
void tearDown(void) {}

static gis_filter filter;

/* Run the filter on the flight from t = 0 at rate_hz for n epochs, GNSS every
 * gnss_every-th epoch and none in [gap0, gap1). Returns the last output. */
static gis_output run(const tflight *fl, gis_scheme scheme, double rate_hz, long n,
                      int gnss_every, double gap0, double gap1)
{
    gis_config cfg;
    gis_output out;
    long k;
    gis_config_default(&cfg, scheme);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    memset(&out, 0, sizeof out);
    for (k = 0; k < n; ++k) {
        gis_input in;
        const double t = (double)k / rate_hz;
        tc_input(fl, t, &in);
        in.has_gnss = (k % gnss_every == 0) && !(t >= gap0 && t < gap1);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
    }
    return out;
}

static void test_converges_to_a_constant_anomaly_without_noise(void)
{
    tflight fl;
    gis_output out;
    tflight_paper(&fl);
    fl.g3_const = 2e-4; /* 20 mGal */
    out = run(&fl, GIS_SCHEME_DALEMBERT_2D, 10.0, 18000, 1, -1.0, -1.0);
    /* only g3 − f3 is observed; f3's prior is 1e-6 against g3's 1e-3, so g3 takes all
     * but ~1e-6 of it: 0.01 mGal. In float G3 (9.8 m/s²) itself is resolved to 6e-7 m/s²
     * (measured 2.4e-7): 0.1 mGal */
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-7, 1e-6), 2e-4, out.g[2]);
    /* while g3 converges, a small share of the first innovations goes to the weakly
     * observed δp (H = 2ω ≈ 1e-4): ~2e-5 m/s, a few cm of Schuler motion, far below
     * δp's prior σ of 0.03 m/s; 5 cm bounds it */
    TEST_ASSERT_DOUBLE_WITHIN(0.05, 0.0, out.q[0]);
    TEST_ASSERT_DOUBLE_WITHIN(0.05, 0.0, out.q[1]);
}

static void test_radius_3d_scheme_converges_to_a_constant_anomaly_without_noise(void)
{
    tflight fl;
    gis_output out;
#ifdef GIS_SINGLE_PRECISION
    /* the radius scheme measures |q| − r̃ on a 6.4e6 m radius, which float resolves to
     * 0.5 m, the measurement noise itself: the radius scheme needs double precision */
    TEST_IGNORE_MESSAGE("radius-3d needs double precision (|q| - r at 0.5 m in float)");
#endif
    tflight_paper(&fl);
    fl.g3_const = 2e-4;
    out = run(&fl, GIS_SCHEME_RADIUS_3D, 10.0, 36000, 1, -1.0, -1.0);
    /* observed through the double integral of g3 in a 1 m radius noise model: 0.1 mGal */
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, 2e-4, out.g[2]);
}

static void test_mechanises_through_a_one_minute_gnss_gap_with_gnss_at_1_hz(void)
{
    tflight fl;
    gis_output out;
    tflight_paper(&fl);
    fl.heading = 0.4;
    fl.g3_const = -1e-4;
    out = run(&fl, GIS_SCHEME_DALEMBERT_2D, 10.0, 12000, 10, 600.0, 660.0);
#ifdef GIS_SINGLE_PRECISION
    /* float: p1 ≈ ω2 r (380 m/s) is held to 3e-5 m/s, and the weakly observed horizontal
     * offset walks off with that rounding (measured q1 = −42 m, 7σ, against 0.2 mm in
     * double): held to 10σ here, a known limit of the single-precision build; the
     * anomaly is not affected beyond 0.12σ (measured): 0.25σ */
    TEST_ASSERT_DOUBLE_WITHIN(10.0 * out.q_sigma[0], 0.0, out.q[0]);
    TEST_ASSERT_DOUBLE_WITHIN(10.0 * out.q_sigma[1], 0.0, out.q[1]);
    TEST_ASSERT_DOUBLE_WITHIN(0.25 * out.g_sigma[2], -1e-4, out.g[2]);
#else
    TEST_ASSERT_DOUBLE_WITHIN(0.01, 0.0, out.q[0]);
    TEST_ASSERT_DOUBLE_WITHIN(0.01, 0.0, out.q[1]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-7, -1e-4, out.g[2]);
#endif
}

/* gis_filter_last_model writes out the prediction's Φ and Q for both forms: the 2D
 * scheme's block form and the radius scheme's general form. Φ keeps 1 on an inhibited
 * state's diagonal, Q is positive on the anomaly's, and Φ couples δq1 to δp1 by dt. */
static void test_last_model_gives_phi_and_q_of_both_prediction_forms(void)
{
    static const gis_scheme schemes[2] = {GIS_SCHEME_DALEMBERT_2D, GIS_SCHEME_RADIUS_3D};
    tflight fl;
    int k;
    tflight_paper(&fl);
    for (k = 0; k < 2; ++k) {
        static gis_filter_model fm;
        (void)run(&fl, schemes[k], 10.0, 50, 1, -1.0, -1.0);
        gis_filter_last_model(&filter, &fm);
        TEST_ASSERT_EQUAL_INT(k == 0, gis_impl(&filter)->block_predict);
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-9, 1e-6), 0.1, fm.phi.m[GIS_DQ1][GIS_DP1]);
        TEST_ASSERT_EQUAL_DOUBLE(1.0, fm.phi.m[GIS_G1][GIS_G1]);
        TEST_ASSERT_EQUAL_DOUBLE(0.0, fm.q.m[GIS_G1][GIS_G1]);
        TEST_ASSERT_TRUE(fm.q.m[GIS_G3][GIS_G3] > 0.0);
        TEST_ASSERT_TRUE(fm.q.m[GIS_DP1][GIS_DP1] > 0.0);
    }
}

static void test_covariance_stays_symmetric_and_positive_definite(void)
{
    tflight fl;
    gis_config cfg;
    gis_output out;
    unsigned long long seed = 42u;
    long k;
    tflight_paper(&fl);
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    for (k = 0; k < GIS_TEST_LONG_EPOCHS; ++k) {
        gis_input in;
        tc_input(&fl, 0.1 * (double)k, &in);
        /* the paper's r̈ noise, so that updates move the state */
        in.rddot += 5e-4 * tflight_gauss(&seed);
        in.has_gnss = (k % 50) < 45; /* GNSS dropouts keep the prediction honest too */
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
        if (k % 997 == 0 || k == GIS_TEST_LONG_EPOCHS - 1) {
            TEST_ASSERT_TRUE(tc_covariance_ok(&filter));
        }
    }
    TEST_ASSERT_TRUE(out.g_sigma[2] > 0.0 && out.g_sigma[2] < 1e-4);
}

static void test_every_refused_input_leaves_the_filter_untouched(void)
{
    tflight fl;
    gis_config cfg;
    gis_output out;
    gis_input good;
    static gis_filter before;
    int k;
    int c;
    tflight_paper(&fl);
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    for (k = 0; k < 20; ++k) {
        tc_input(&fl, 0.1 * k, &good);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &good, &out));
    }
    tc_input(&fl, 2.0, &good);
    for (c = 0; c < 31; ++c) {
        gis_input bad = good;
        gis_status expect = GIS_ERR_RANGE;
        switch (c) {
        case 0: bad.f[0] = NAN; expect = GIS_ERR_NONFINITE; break;
        case 1: bad.f[2] = INFINITY; expect = GIS_ERR_NONFINITE; break;
        case 2: bad.w[1] = NAN; expect = GIS_ERR_NONFINITE; break;
        case 3: bad.dw[2] = -INFINITY; expect = GIS_ERR_NONFINITE; break;
        case 4: bad.r = NAN; expect = GIS_ERR_NONFINITE; break;
        case 5: bad.rdot = INFINITY; expect = GIS_ERR_NONFINITE; break;
        case 6: bad.rddot = NAN; expect = GIS_ERR_NONFINITE; break;
        case 7: bad.lat = NAN; expect = GIS_ERR_NONFINITE; break;
        case 8: bad.t.frac = NAN; expect = GIS_ERR_NONFINITE; break;
        case 9: bad.t = tc_time(1.9); expect = GIS_ERR_TIME; break;  /* dt = 0 */
        case 10: bad.t = tc_time(1.5); expect = GIS_ERR_TIME; break; /* dt < 0 */
        case 11: bad.t = tc_time(1e4); expect = GIS_ERR_TIME; break; /* dt > dt_max */
        case 12: bad.f[1] = 100.5; break;
        case 13: bad.f[2] = -101.0; break;
        case 14: bad.w[0] = 0.5; break;
        case 15: bad.dw[0] = 0.1; break;
        case 16: bad.r = 5.9e6; break;
        case 17: bad.r = 6.7e6; break;
        case 18: bad.rdot = 600.0; break;
        case 19: bad.rddot = 150.0; break;
        case 20: bad.lat = 1.6; break;
        case 21: bad.lat = -1.6; break;
        case 22: bad.f[0] = NAN; bad.has_gnss = 0; expect = GIS_ERR_NONFINITE; break;
        case 23: bad.t.frac = INFINITY; expect = GIS_ERR_NONFINITE; break;
        case 24: bad.dw[1] = NAN; bad.has_dw = 1; expect = GIS_ERR_NONFINITE; break;
        case 25: bad.t.frac = 1.0; break;                       /* fraction not in [0, 1) */
        case 26: bad.r_sigma = NAN; expect = GIS_ERR_NONFINITE; break;
        case 27: bad.r_sigma = -0.01; break;
        /* out of range at an epoch with neither GNSS nor ω̇: the fault is named past the
         * tests that only those fields have */
        case 29: bad.f[1] = 100.5; bad.has_gnss = 0; bad.has_dw = 0; break;
        default: break;
        }
        if (c == 28 || c == 30) {
            /* a NaN GNSS field is ignored when has_gnss = 0, and a NaN ω̇ when has_dw = 0:
             * accepted, not refused */
            if (c == 28) {
                bad.r = NAN;
                bad.has_gnss = 0;
            } else {
                bad.dw[0] = NAN;
                bad.has_dw = 0;
            }
            before = filter;
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&before, &bad, &out));
            continue;
        }
        before = filter;
        TEST_ASSERT_EQUAL_INT_MESSAGE(expect, gis_filter_step(&filter, &bad, &out), "status");
        TEST_ASSERT_EQUAL_MEMORY_MESSAGE(&before, &filter, sizeof filter, "filter changed");
    }
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_step(&filter, 0, &out));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &good, &out));
    /* the horizontal velocity: ignored without gnss_vh_sigma, checked with it */
    {
        gis_input bad = good;
        bad.t = tc_time(2.1);
        bad.vh[0] = NAN;
        before = filter;
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&before, &bad, &out));
        cfg.sensors.gnss_vh_sigma = GIS_R(0.05);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
        for (k = 0; k < 20; ++k) {
            tc_input(&fl, 0.1 * k, &good);
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &good, &out));
        }
        for (c = 0; c < 4; ++c) {
            tc_input(&fl, 2.0, &bad);
            if (c < 2) {
                bad.vh[c] = NAN;
            } else {
                bad.vh[c - 2] = (gis_real)(c == 2 ? 2000.5 : -2001.0);
            }
            before = filter;
            TEST_ASSERT_EQUAL_INT(c < 2 ? GIS_ERR_NONFINITE : GIS_ERR_RANGE,
                                  gis_filter_step(&filter, &bad, &out));
            TEST_ASSERT_EQUAL_MEMORY_MESSAGE(&before, &filter, sizeof filter, "filter changed");
        }
        bad.has_gnss = 0; /* no GNSS this epoch: vh is not read */
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &bad, &out));
        tc_input(&fl, 2.1, &bad);
        bad.vh[0] = NAN;
        bad.has_vh = 0; /* GNSS without a velocity: the radius alone, vh not read */
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &bad, &out));
        for (c = 0; c < 2; ++c) { /* and none reported */
            TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)out.vh_innovation[c]);
            TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)out.vh_innovation_sigma[c]);
        }
        /* a velocity 50 m/s off (a wrong sign of the Earth's turn, say) is gated, not
         * followed: the computed east momentum stays within 0.1 m/s of the truth */
        {
            tflight_state s;
            tc_input(&fl, 2.2, &bad);
            bad.vh[0] += (gis_real)50.0;
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &bad, &out));
            tflight_eval(&fl, 2.2, &s);
            TEST_ASSERT_DOUBLE_WITHIN(0.1, s.p[0], (double)out.p[0]);
            /* both innovations reported, the gated one too: y = p − ṽ, so −50 m/s east
             * within the momentum's error, and √S at least the velocity's σ 0.05 m/s */
            TEST_ASSERT_DOUBLE_WITHIN(0.2, -50.0, (double)out.vh_innovation[0]);
            TEST_ASSERT_DOUBLE_WITHIN(0.2, 0.0, (double)out.vh_innovation[1]);
            for (c = 0; c < 2; ++c) {
                TEST_ASSERT_TRUE((double)out.vh_innovation_sigma[c] >= 0.05 * (1.0 - 1e-6));
                TEST_ASSERT_TRUE((double)out.vh_innovation_sigma[c] < 1.0);
            }
        }
    }
}

/* The radius scheme on the paper's flight for an hour at 10 Hz, with a 20 ug bias on the
 * east accelerometer: the largest error of the computed east velocity over the last half
 * hour (m/s), with and without the GNSS horizontal velocity (the true one, σ 0.05 m/s). */
static double east_velocity_error(double vh_sigma)
{
    gis_config cfg;
    gis_output out;
    tflight fl;
    double worst = 0.0;
    long k;
    tflight_paper(&fl);
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    cfg.sensors.gnss_vh_sigma = (gis_real)vh_sigma;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    for (k = 0; k < 36000; ++k) {
        gis_input in;
        tflight_state s;
        const double t = 0.1 * (double)k;
        tc_input(&fl, t, &in);
        in.f[0] += (gis_real)2e-4;
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
        tflight_eval(&fl, t, &s);
        if (t > 1800.0 && fabs((double)out.p[0] - s.p[0]) > worst) {
            worst = fabs((double)out.p[0] - s.p[0]);
        }
    }
    return worst;
}

static void test_gnss_horizontal_velocity_holds_the_horizontal_channel(void)
{
    double free_channel;
    double held;
#ifdef GIS_SINGLE_PRECISION
    TEST_IGNORE_MESSAGE("radius-3d needs double precision (|q| - r at 0.5 m in float)");
#endif
    /* with the radius only, the bias drives a Schuler oscillation of amplitude b/ω_s =
     * 2e-4/1.24e-3 = 0.16 m/s that nothing observes; the velocity update holds it within
     * its σ/√(updates per correlation time) — 0.01 m/s bounds it (a sign error in the
     * update's residual makes it diverge instead) */
    free_channel = east_velocity_error(0.0);
    held = east_velocity_error(0.05);
    TEST_ASSERT_TRUE_MESSAGE(free_channel > 0.05, "the radius alone does not hold it");
    TEST_ASSERT_TRUE_MESSAGE(held < 0.01, "the velocity update holds it");
}

static void test_horizontal_acceleration_adds_vertical_process_noise(void)
{
    gis_config cfg;
    gis_filter_model model;
    gis_output out;
    gis_input in;
    tflight fl;
    double q0;
    double expect;
    const gis_filter_impl *impl = gis_impl(&filter);
    int k;
    tflight_paper(&fl);
    for (k = 0; k < 2; ++k) {
        gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
        cfg.sensors.accel_v_coupling = k == 0 ? GIS_R(0.0) : GIS_R(0.02);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
        tc_input(&fl, 0.0, &in);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
        tc_input(&fl, 0.1, &in);
        in.f[0] += (gis_real)3.0; /* a turn's 3 m/s² of horizontal acceleration */
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
        gis_filter_last_model(&filter, &model);
        if (k == 0) {
            q0 = (double)model.q.m[GIS_DP3][GIS_DP3];
            continue;
        }
        /* σ² = σ_v² + c² |f_h + g_h|² per sample, entering δṗ3 as σ² dt² (docs/design.md
         * §11b); the horizontal acceleration f + g of the linearisation point */
        {
            const double a1 = (double)in.f[0] + (double)impl->point.g[0];
            const double a2 = (double)in.f[1] + (double)impl->point.g[1];
            expect = q0 + 0.02 * 0.02 * (a1 * a1 + a2 * a2) * 0.01;
            TEST_ASSERT_TRUE(a1 * a1 + a2 * a2 > 8.0);
        }
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-12, 1e-6) * expect, expect,
                                  (double)model.q.m[GIS_DP3][GIS_DP3]);
    }
}

static void test_first_epoch_without_gnss_is_refused_as_not_initialised(void)
{
    tflight fl;
    gis_config cfg;
    gis_output out;
    gis_input in;
    tflight_paper(&fl);
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    tc_input(&fl, 0.0, &in);
    in.has_gnss = 0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NOT_INITIALISED, gis_filter_step(&filter, &in, &out));
    in.has_gnss = 1;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
    TEST_ASSERT_TRUE((out.flags & GIS_FLAG_INIT) != 0u);
}

static void test_gross_rddot_outlier_is_gated_and_leaves_the_estimate(void)
{
    tflight fl;
    gis_output out;
    gis_output after;
    gis_input in;
    tflight_paper(&fl);
    fl.g3_const = 3e-4;
    out = run(&fl, GIS_SCHEME_DALEMBERT_2D, 10.0, 6000, 1, -1.0, -1.0);
    tc_input(&fl, 600.0, &in);
    in.rddot += 0.05; /* 100 σ of the paper's r̈ noise */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &after));
    TEST_ASSERT_TRUE((after.flags & GIS_FLAG_GATED) != 0u);
    TEST_ASSERT_TRUE((after.flags & GIS_FLAG_UPDATED) == 0u);
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, out.g[2], after.g[2]);
    TEST_ASSERT_TRUE(after.nis > 25.0);
}

static void test_configuration_out_of_range_is_refused(void)
{
    gis_config cfg;
    static gis_filter untouched;
    memset(&untouched, 0x5a, sizeof untouched);
    filter = untouched;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.sensors.rddot_sigma = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_init(&filter, &cfg));
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.dt_max = 100.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_init(&filter, &cfg));
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.anomaly.g3_sigma0 = NAN;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_init(&filter, &cfg));
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    cfg.sensors.accel_v_coupling = GIS_R(-0.01);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_init(&filter, &cfg));
    cfg.sensors.accel_v_coupling = GIS_R(1.5); /* 1 m/s² of f3 per m/s² of manoeuvre at most */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_init(&filter, &cfg));
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    cfg.sensors.gnss_vh_sigma = GIS_R(-0.05);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_init(&filter, &cfg));
    TEST_ASSERT_EQUAL_MEMORY(&untouched, &filter, sizeof filter);
}

/* The two-part time: a line whose clock reads GPS seconds since 1980 (1.4e9 s, where a
 * double keeps 2.4e-7 s and a float 128 s) gives exactly the estimate of the same line
 * counted from 0, because differences are formed from the whole seconds first. */
static void test_a_gps_seconds_time_base_gives_the_same_estimate_as_seconds_from_zero(void)
{
    static gis_filter shifted;
    tflight fl;
    gis_config cfg;
    gis_output a;
    gis_output b;
    long k;
    tflight_paper(&fl);
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    cfg.sensors.radius_gm_sigma = 0.03;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&shifted, &cfg));
    for (k = 0; k < 3000; ++k) {
        gis_input in;
        tc_input(&fl, 0.1 * (double)k, &in);
        in.r_sigma = 0.03 + 0.01 * (double)(k % 3);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &a));
        in.t.sec += 1418601600; /* 2024-12-19 in GPS seconds */
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&shifted, &in, &b));
        TEST_ASSERT_TRUE(in.t.sec == b.t.sec);
        TEST_ASSERT_TRUE(a.g[2] == b.g[2] && a.g_sigma[2] == b.g_sigma[2] && a.q[2] == b.q[2]);
    }
}

/* The accessors of the opaque filter: the active states each scheme's configuration gives
 * (the paper's 2D scheme has no δq3, δp3 or ε_gm; radius-3d has δq3, δp3, and ε_gm when the
 * spec gives it a σ), refusals of a NULL or an unknown scheme, and the state after a step:
 * the output's σ of g3 is the square root of the state's variance, the last time is the
 * step's. */
static void test_accessors_give_the_active_states_and_the_state_after_a_step(void)
{
    static gis_filter_state st;
    gis_config cfg;
    unsigned char active[GIS_NX];
    gis_output out;
    tflight fl;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_active_states(&cfg, active));
    TEST_ASSERT_TRUE(active[GIS_DQ1] && active[GIS_DP2] && active[GIS_G3] && active[GIS_F3]);
    TEST_ASSERT_FALSE(active[GIS_DQ3] || active[GIS_DP3] || active[GIS_EG] || active[GIS_G1]);
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_active_states(&cfg, active));
    TEST_ASSERT_TRUE(active[GIS_DQ3] && active[GIS_DP3]);
    TEST_ASSERT_FALSE(active[GIS_EG]);
    cfg.sensors.radius_gm_sigma = GIS_R(0.03);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_active_states(&cfg, active));
    TEST_ASSERT_TRUE(active[GIS_EG]);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_active_states(NULL, active));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_active_states(&cfg, NULL));
    cfg.scheme = (gis_scheme)7;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_active_states(&cfg, active));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_filter_init(&filter, &cfg));
    tflight_paper(&fl);
    out = run(&fl, GIS_SCHEME_DALEMBERT_2D, 10.0, 20, 1, -1.0, -1.0);
    gis_filter_get_state(&filter, &st);
    TEST_ASSERT_TRUE(st.initialised);
    TEST_ASSERT_TRUE(st.t_last.sec == out.t.sec && st.t_last.frac == out.t.frac);
    TEST_ASSERT_EQUAL_DOUBLE(out.g_sigma[2], gis_sqrt(st.p.m[GIS_G3][GIS_G3]));
    TEST_ASSERT_EQUAL_DOUBLE(out.g[2], st.x[GIS_G3]);
    TEST_ASSERT_EQUAL_INT(0, st.active[GIS_DQ3]);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, st.p.m[GIS_DQ3][GIS_DQ3]);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_accessors_give_the_active_states_and_the_state_after_a_step);
    RUN_TEST(test_converges_to_a_constant_anomaly_without_noise);
    RUN_TEST(test_radius_3d_scheme_converges_to_a_constant_anomaly_without_noise);
    RUN_TEST(test_mechanises_through_a_one_minute_gnss_gap_with_gnss_at_1_hz);
    RUN_TEST(test_every_refused_input_leaves_the_filter_untouched);
    RUN_TEST(test_first_epoch_without_gnss_is_refused_as_not_initialised);
    RUN_TEST(test_gnss_horizontal_velocity_holds_the_horizontal_channel);
    RUN_TEST(test_horizontal_acceleration_adds_vertical_process_noise);
    RUN_TEST(test_gross_rddot_outlier_is_gated_and_leaves_the_estimate);
    RUN_TEST(test_configuration_out_of_range_is_refused);
    RUN_TEST(test_last_model_gives_phi_and_q_of_both_prediction_forms);
    RUN_TEST(test_covariance_stays_symmetric_and_positive_definite);
    RUN_TEST(test_a_gps_seconds_time_base_gives_the_same_estimate_as_seconds_from_zero);
    return UNITY_END();
}
