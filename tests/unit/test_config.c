/* The configuration check refuses every field out of its range, one at a time, for both
 * schemes, and the status names are distinct texts. */
#include <math.h>
#include <string.h>

#include "gis/gis_config.h"
#include "gis/gis_filter.h"
#include "gis/gis_status.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

typedef void (*spoil_fn)(gis_config *c);

static void sc_scheme(gis_config *c) { c->scheme = (gis_scheme)7; }
static void sc_accel_h(gis_config *c) { c->sensors.accel_h_sigma = -1e-3; }
static void sc_accel_v(gis_config *c) { c->sensors.accel_v_sigma = NAN; }
static void sc_gyro(gis_config *c) { c->sensors.gyro_sigma = -1.0; }
static void sc_radius(gis_config *c) { c->sensors.radius_sigma = -1.0; }
static void sc_rdot(gis_config *c) { c->sensors.rdot_sigma = INFINITY; }
static void sc_rddot(gis_config *c) { c->sensors.rddot_sigma = -5e-4; }
static void sc_gm_sigma(gis_config *c) { c->sensors.radius_gm_sigma = -0.03; }
static void sc_gm_tau(gis_config *c) { c->sensors.radius_gm_tau = 0.0; }
static void sc_kind(gis_config *c) { c->anomaly.kind = (gis_anomaly_kind)9; }
static void sc_slope_psd(gis_config *c) { c->anomaly.g3s_psd_per_m3 = -1e-20; }
static void sc_slope_sigma0(gis_config *c) { c->anomaly.g3s_sigma0 = 0.0; }
static void sc_g3_psd(gis_config *c) { c->anomaly.g3_psd_per_m = -1e-13; }
static void sc_g3_sigma(gis_config *c) { c->anomaly.g3_sigma = NAN; }
static void sc_corr(gis_config *c) { c->anomaly.g3_corr_length_m = 0.0; }
static void sc_g3_sigma0(gis_config *c) { c->anomaly.g3_sigma0 = 0.0; }
static void sc_g12_psd(gis_config *c) { c->anomaly.g12_psd_per_m = -1.0; }
static void sc_g12_sigma0(gis_config *c) { c->anomaly.g12_sigma0 = -1.0; }
static void sc_f3_sigma0(gis_config *c) { c->anomaly.f3_sigma0 = 0.0; }
static void sc_f3_psd(gis_config *c) { c->anomaly.f3_psd = -1.0; }
static void sc_min_speed(gis_config *c) { c->anomaly.min_speed = 0.0; }
static void sc_g12_flag(gis_config *c) { c->anomaly.estimate_g12 = 2; }
static void sc_q0(gis_config *c) { c->q_sigma0 = 0.0; }
static void sc_p0(gis_config *c) { c->p_sigma0 = -1.0; }
static void sc_gate(gis_config *c) { c->gate_sigma = -5.0; }
static void sc_rejects(gis_config *c) { c->gate_max_rejects = -1; }
static void sc_align(gis_config *c) { c->align_s = NAN; }
static void sc_dt_zero(gis_config *c) { c->dt_max = 0.0; }
static void sc_dt_big(gis_config *c) { c->dt_max = GIS_DT_MAX_S * 2.0; }
static void sc_floor(gis_config *c) { c->var_floor[GIS_G3] = -1.0; }
static void sc_cap(gis_config *c) { c->var_cap[GIS_DQ1] = 0.0; }
static void sc_floor_above_cap(gis_config *c) { c->var_floor[GIS_EG] = 2.0 * c->var_cap[GIS_EG]; }

static const spoil_fn spoilers[] = {
    sc_scheme, sc_accel_h, sc_accel_v, sc_gyro, sc_radius, sc_rdot, sc_rddot, sc_gm_sigma,
    sc_gm_tau, sc_kind, sc_slope_psd, sc_slope_sigma0, sc_g3_psd, sc_g3_sigma, sc_corr,
    sc_g3_sigma0, sc_g12_psd, sc_g12_sigma0, sc_f3_sigma0, sc_f3_psd, sc_min_speed,
    sc_g12_flag, sc_q0, sc_p0, sc_gate, sc_rejects, sc_align, sc_dt_zero, sc_dt_big, sc_floor,
    sc_cap, sc_floor_above_cap};

static void test_the_defaults_of_both_schemes_pass_the_check(void)
{
    gis_config cfg;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_config_check(&cfg));
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_config_check(&cfg));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_config_check(0));
}

static void test_every_field_out_of_range_is_refused(void)
{
    size_t k;
    int scheme;
    for (scheme = 0; scheme < 2; ++scheme) {
        for (k = 0; k < sizeof spoilers / sizeof spoilers[0]; ++k) {
            gis_config cfg;
            gis_config_default(&cfg, scheme ? GIS_SCHEME_RADIUS_3D : GIS_SCHEME_DALEMBERT_2D);
            spoilers[k](&cfg);
            TEST_ASSERT_EQUAL_INT_MESSAGE(GIS_ERR_CONFIG, gis_config_check(&cfg), "a spoiled field passed");
        }
    }
}

static void test_each_scheme_needs_its_own_measurement_noise(void)
{
    gis_config cfg;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.sensors.radius_sigma = 0.0; /* not the D'Alembert measurement's */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_config_check(&cfg));
    cfg.sensors.rddot_sigma = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_config_check(&cfg));
    gis_config_default(&cfg, GIS_SCHEME_RADIUS_3D);
    cfg.sensors.rddot_sigma = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_config_check(&cfg));
    cfg.sensors.radius_sigma = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_config_check(&cfg));
}

static void test_status_names_are_distinct_texts(void)
{
    int a;
    int b;
    for (a = GIS_OK; a <= GIS_ERR_NUMERIC; ++a) {
        const char *na = gis_status_name((gis_status)a);
        TEST_ASSERT_NOT_NULL(na);
        TEST_ASSERT_TRUE(strlen(na) > 1);
        for (b = a + 1; b <= GIS_ERR_NUMERIC; ++b) {
            TEST_ASSERT_TRUE(strcmp(na, gis_status_name((gis_status)b)) != 0);
        }
    }
    TEST_ASSERT_EQUAL_STRING("unknown status", gis_status_name((gis_status)99));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_the_defaults_of_both_schemes_pass_the_check);
    RUN_TEST(test_every_field_out_of_range_is_refused);
    RUN_TEST(test_each_scheme_needs_its_own_measurement_noise);
    RUN_TEST(test_status_names_are_distinct_texts);
    return UNITY_END();
}
