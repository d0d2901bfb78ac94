/* The branches the flight scenarios do not reach: NULL arguments, the optional models
 * (horizontal anomaly states, Gauss–Markov anomaly), a stationary platform at the speed
 * floor, given and tiny initial momentum σ, the forced update after too many gated ones,
 * per-epoch σ out of range, a negative time fraction, and the Kalman core's refusals and
 * finiteness check. */
#include <math.h>
#include <string.h>

#include "gis/gis_field.h"
#include "gis/gis_filter.h"
#include "gis_filter_impl.h" /* white-box: the ground speed, the Kalman core */
#include "tcommon.h"
#include "tflight.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static gis_filter filter;

/* n epochs of the paper flight at 10 Hz with cfg; returns the last output. */
static gis_output fly(const gis_config *cfg, long n)
{
    tflight fl;
    gis_output out;
    long k;
    tflight_paper(&fl);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, cfg));
    memset(&out, 0, sizeof out);
    for (k = 0; k < n; ++k) {
        gis_input in;
        tc_input(&fl, 0.1 * (double)k, &in);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
    }
    return out;
}

static void test_null_arguments_are_refused(void)
{
    gis_config cfg;
    gis_input in;
    gis_output out;
    tflight fl;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    tflight_paper(&fl);
    tc_input(&fl, 0.0, &in);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_init(0, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_init(&filter, 0));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_step(0, &in, &out));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_step(&filter, 0, &out));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_filter_step(&filter, &in, 0));
}

static void test_horizontal_anomaly_states_are_estimated_when_enabled(void)
{
    gis_config cfg;
    gis_output out;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.anomaly.estimate_g12 = 1;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_config_check(&cfg));
    gis_filter_state st;
    out = fly(&cfg, 600);
    gis_filter_get_state(&filter, &st);
    TEST_ASSERT_TRUE(st.active[GIS_G1] && st.active[GIS_G2]);
    TEST_ASSERT_TRUE(out.g_sigma[0] > 0.0 && out.g_sigma[0] < cfg.anomaly.g12_sigma0);
}

static void test_gauss_markov_anomaly_keeps_its_stationary_variance_bounded(void)
{
    gis_config cfg;
    gis_output out;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.anomaly.kind = GIS_ANOMALY_GAUSS_MARKOV;
    out = fly(&cfg, 3000);
    /* a Gauss–Markov prior never lets g3's σ exceed its stationary σ (plus the start) */
    TEST_ASSERT_TRUE(out.g_sigma[2] > 0.0);
    TEST_ASSERT_TRUE(out.g_sigma[2] <= cfg.anomaly.g3_sigma0);
}

static void test_a_stationary_platform_uses_the_speed_floor_and_given_momentum_sigma(void)
{
    gis_config cfg;
    gis_input in;
    gis_output out;
    long k;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.p_sigma0 = 0.05; /* given: not derived from the gyro and radius spec */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    memset(&in, 0, sizeof in);
    in.f[2] = 9.8;
    in.has_gnss = 1;
    in.r = 6.4e6;
    in.lat = 0.0; /* at the equator the Earth rate is all in ω2: ground speed 0 */
    in.w[1] = GIS_EARTH_RATE;
    for (k = 0; k < 20; ++k) {
        in.t = tc_time(0.1 * (double)k);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
    }
    TEST_ASSERT_EQUAL_DOUBLE(cfg.anomaly.min_speed, gis_impl(&filter)->speed);
    TEST_ASSERT_TRUE(out.p_sigma[0] <= 0.05);
}

static void test_a_vanishing_momentum_spec_is_floored_at_1e_6(void)
{
    gis_config cfg;
    gis_input in;
    gis_output out;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.sensors.gyro_sigma = 0.0;
    cfg.align_s = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    memset(&in, 0, sizeof in);
    in.f[2] = 9.8;
    in.has_gnss = 1;
    in.r = 6.4e6;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1e-6, out.p_sigma[0]);
}

static void test_after_too_many_gated_updates_one_is_forced(void)
{
    tflight fl;
    gis_config cfg;
    gis_output out;
    long k;
    int forced = 0;
    int gated = 0;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.gate_max_rejects = 3;
    tflight_paper(&fl);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    for (k = 0; k < 200; ++k) {
        gis_input in;
        tc_input(&fl, 0.1 * (double)k, &in);
        if (k >= 100) {
            in.rddot += 0.5; /* 1000 σ: every update is beyond the gate */
        }
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_step(&filter, &in, &out));
        gated += (out.flags & GIS_FLAG_GATED) != 0;
        forced += (out.flags & GIS_FLAG_FORCED) != 0;
    }
    TEST_ASSERT_TRUE(gated > 0);
    TEST_ASSERT_TRUE(forced > 0);
}

static void test_out_of_range_sigma_and_time_fraction_are_refused(void)
{
    tflight fl;
    gis_config cfg;
    gis_input in;
    gis_output out;
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    tflight_paper(&fl);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    tc_input(&fl, 0.0, &in);
    in.r_sigma = 2.0 * GIS_MAX_RADIUS_SIGMA;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_filter_step(&filter, &in, &out));
    in.r_sigma = 0.0;
    in.t.frac = -0.25;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_filter_step(&filter, &in, &out));
}

static void test_kalman_refuses_a_zero_innovation_variance_and_detects_non_finite_state(void)
{
    gis_kf kf;
    gis_real h[GIS_NX];
    gis_kf_update_result res;
    int i;
    memset(&kf, 0, sizeof kf);
    memset(h, 0, sizeof h);
    for (i = 0; i < GIS_NX; ++i) {
        kf.active[i] = 1;
    }
    gis_kf_activate(&kf);
    h[GIS_G3] = 1.0;
    /* P = 0 and R = 0: S = 0, nothing to divide by */
    gis_kf_update_scalar(&kf, h, 1.0, 0.0, 5.0, 0, &res, NULL);
    TEST_ASSERT_EQUAL_INT(GIS_KF_REFUSED, res.outcome);
    TEST_ASSERT_EQUAL_DOUBLE(-1.0, res.nis);
    TEST_ASSERT_TRUE(gis_kf_is_finite(&kf));
    kf.x[GIS_F3] = NAN;
    TEST_ASSERT_FALSE(gis_kf_is_finite(&kf));
    kf.x[GIS_F3] = 0.0;
    kf.p[GIS_DQ1][GIS_G3] = INFINITY;
    TEST_ASSERT_FALSE(gis_kf_is_finite(&kf));
    /* +Inf and −Inf together (their sum is NaN), and a lone −Inf */
    kf.p[GIS_G3][GIS_DQ1] = -INFINITY;
    TEST_ASSERT_FALSE(gis_kf_is_finite(&kf));
    kf.p[GIS_DQ1][GIS_G3] = 0.0;
    TEST_ASSERT_FALSE(gis_kf_is_finite(&kf));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_null_arguments_are_refused);
    RUN_TEST(test_horizontal_anomaly_states_are_estimated_when_enabled);
    RUN_TEST(test_gauss_markov_anomaly_keeps_its_stationary_variance_bounded);
    RUN_TEST(test_a_stationary_platform_uses_the_speed_floor_and_given_momentum_sigma);
    RUN_TEST(test_a_vanishing_momentum_spec_is_floored_at_1e_6);
    RUN_TEST(test_after_too_many_gated_updates_one_is_forced);
    RUN_TEST(test_out_of_range_sigma_and_time_fraction_are_refused);
    RUN_TEST(test_kalman_refuses_a_zero_innovation_variance_and_detects_non_finite_state);
    return UNITY_END();
}
