/* The flight library against the numpy reference (tools/gisref) on the committed
 * fixtures (tests/fixtures, `make fixtures`), epoch by epoch: flags equal; state, covariance
 * diagonal, innovation and NIS within 1e-9 relative (the acceptance of the C library against the reference), each measured
 * against its own scale (a state against |x| + its σ, so that zero crossings do not count). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gis/gis_filter.h"
#include "gis/gis_lag.h"
#include "tcommon.h"
#include "tfixture.h"
#include "unity.h"

#ifdef GIS_SINGLE_PRECISION
/* The float build against the double reference: float's 6e-8 relative rounding of the
 * ~10 m/s² terms of eq. 2 and of ω r, carried through the gains, reaches 5.2e-3 of the
 * states' scale (measured, worst over the 2D fixtures): 4 times that (g1 g2: below). The horizontal mechanisation is resolved to about a millimetre,
 * against σ of δq1 from 1 cm: 0.18 of its σ measured, tolerance 0.5 (MECH_TOL). */
#define REL_TOL 2e-2
#define MECH_TOL 0.5
#else
#define REL_TOL 1e-9
#define MECH_TOL REL_TOL
#endif
/* radius-3d: every innovation y = |q| − r̃ is the difference of two ~6.4e6 m numbers and
 * carries ~1e-9 m of rounding in either code; through the gains this random walk of
 * rounding reaches a few 1e-9 of the states' scale over thousands of updates */
#define REL_TOL_RADIUS 1e-8

void setUp(void) {}
void tearDown(void) {}

static gis_filter filter;
static gis_filter_state fs; /* the filter's state after each epoch (static: 1.2 kB) */

static double worst;
static double tol = REL_TOL;

static double sq(double v)
{
    return v * v;
}

static void close_to(double got, double want, double scale, const char *what, long row)
{
    const double bound = tol * (fabs(want) + scale);
    const double dev = fabs(got - want) / (fabs(want) + scale + 1e-300);
    char msg[96];
    if (dev > worst) {
        worst = dev;
    }
    snprintf(msg, sizeof msg, "%s at row %ld", what, row);
    TEST_ASSERT_DOUBLE_WITHIN_MESSAGE(bound, want, got, msg);
}

/* The configuration of fixture name (FIXTURE_CONFIG of tools/gistools/fixtures.py) on
 * the scheme its reference names; 0 when this build cannot run it (the slope state of the
 * second-order model is built into build/gis's library only). */
static int fixture_config(const char *name, const char *scheme, gis_config *cfg)
{
    gis_config_default(cfg, strcmp(scheme, "radius-3d") == 0 ? GIS_SCHEME_RADIUS_3D
                                                             : GIS_SCHEME_DALEMBERT_2D);
    if (strcmp(name, "radius_gm") == 0) {
        /* the GNSS radius error state on */
        cfg->sensors.radius_gm_sigma = 0.03;
        cfg->sensors.radius_gm_tau = 300.0;
        cfg->sensors.rdot_sigma = 0.5;
    }
    if (strcmp(name, "gauss_markov") == 0) {
        cfg->anomaly.kind = GIS_ANOMALY_GAUSS_MARKOV;
    }
    if (strcmp(name, "g12") == 0) {
        cfg->anomaly.estimate_g12 = 1;
    }
    if (strcmp(name, "forced") == 0) {
        cfg->gate_max_rejects = 5;
    }
    if (strcmp(name, "capped") == 0) {
        /* the horizontal position's variance capped at (1 cm)²: it binds at every epoch */
        cfg->var_cap[GIS_DQ1] = 1e-4;
        cfg->var_cap[GIS_DQ2] = 1e-4;
    }
    if (strcmp(name, "second_order") == 0) {
#ifdef GIS_G3_SLOPE_STATE
        cfg->anomaly.kind = GIS_ANOMALY_SECOND_ORDER;
        cfg->anomaly.g3_psd_per_m = 0.0;
        cfg->anomaly.g3s_psd_per_m3 = 1e-20;
        cfg->anomaly.g3s_sigma0 = 1e-8;
#else
        return 0;
#endif
    }
    return 1;
}

/* The relative tolerance against the reference for a configuration; 0 when this build
 * cannot be compared: |q| − r̃ at float's 0.5 m resolution of r, the radius scheme needs
 * double. */
static double tolerance_of(const gis_config *cfg)
{
#ifdef GIS_SINGLE_PRECISION
    if (cfg->scheme == GIS_SCHEME_RADIUS_3D) {
        return 0.0;
    }
    if (cfg->anomaly.estimate_g12) {
        /* g1 g2 are seen only through the weakly observed horizontal channel: in float
         * they follow the reference to 4 % of their scale (measured): 6e-2 */
        return 6e-2;
    }
#endif
    return cfg->scheme == GIS_SCHEME_RADIUS_3D ? REL_TOL_RADIUS : REL_TOL;
}

/* Columns of a gis-stream/1 fixture (-1: absent). */
typedef struct {
    int t, f[3], w[3], dw[3], r, rd, rdd, lat, rs;
} stream_cols;

static void stream_columns(const tfx_csv *st, stream_cols *c)
{
    int i;
    c->t = tfx_col(st, "t");
    c->r = tfx_col(st, "r");
    c->rd = tfx_col(st, "rdot");
    c->rdd = tfx_col(st, "rddot");
    c->lat = tfx_col(st, "lat");
    c->rs = tfx_col(st, "r_sigma"); /* optional: per-epoch σ of r̃ (m) */
    for (i = 0; i < 3; ++i) {
        char n[16];
        snprintf(n, sizeof n, "f%d", i + 1);
        c->f[i] = tfx_col(st, n);
        snprintf(n, sizeof n, "w%d", i + 1);
        c->w[i] = tfx_col(st, n);
        snprintf(n, sizeof n, "dw%d", i + 1);
        c->dw[i] = tfx_col(st, n);
    }
    TEST_ASSERT_TRUE(c->t >= 0 && c->lat >= 0);
}

/* The filter's input of the stream's current row (README "Row policy": an empty GNSS
 * field is no GNSS; ω̇ used when all its columns are given). */
static void stream_input(const tfx_csv *st, const stream_cols *c, gis_input *in)
{
    int i;
    in->t = tc_time(st->v[c->t]);
    for (i = 0; i < 3; ++i) {
        in->f[i] = st->v[c->f[i]];
        in->w[i] = st->v[c->w[i]];
        in->dw[i] = c->dw[i] >= 0 ? st->v[c->dw[i]] : 0.0;
    }
    in->has_dw = c->dw[0] >= 0 && !isnan(in->dw[0]) && !isnan(in->dw[1]) && !isnan(in->dw[2]);
    in->r = st->v[c->r];
    in->rdot = st->v[c->rd];
    in->rddot = st->v[c->rdd];
    in->lat = st->v[c->lat] * (3.14159265358979323846 / 180.0);
    in->has_gnss = !isnan(in->r) && !isnan(in->rdot) && !isnan(in->rddot) && !isnan(in->lat);
    in->r_sigma = c->rs >= 0 && !isnan(st->v[c->rs]) ? st->v[c->rs] : 0.0;
    in->has_vh = 0;
}

/* NAME.stream.csv and NAME.REF_EXT.csv opened into st and ref, the configuration they
 * were made with in cfg; the tolerance of tolerance_of. The test is ignored (files
 * closed) when this build cannot run or compare the fixture. */
static double open_fixture(const char *name, const char *ref_ext, tfx_csv *st, tfx_csv *ref,
                           gis_config *cfg)
{
    char path[256];
    double t;
    snprintf(path, sizeof path, "tests/fixtures/%s.stream.csv", name);
    TEST_ASSERT_EQUAL_INT_MESSAGE(0, tfx_open(st, path), path);
    snprintf(path, sizeof path, "tests/fixtures/%s.%s.csv", name, ref_ext);
    TEST_ASSERT_EQUAL_INT_MESSAGE(0, tfx_open(ref, path), path);
    if (!fixture_config(name, ref->scheme, cfg)) {
        tfx_close(st);
        tfx_close(ref);
        TEST_IGNORE_MESSAGE("the slope state is built into build/gis's library only");
    }
    t = tolerance_of(cfg);
    if (t == 0.0) {
        tfx_close(st);
        tfx_close(ref);
        TEST_IGNORE_MESSAGE("radius-3d needs double precision (|q| - r at 0.5 m in float)");
    }
    return t;
}

static void run_fixture(const char *name)
{
    tfx_csv st;
    tfx_csv ref;
    gis_config cfg;
    gis_output out;
    long row = 0;
    stream_cols sc;
    int c_flags, c_x0, c_p0, c_in, c_is, c_nis;
    int c_mech[12]; /* ins_q1 ins_q2 ins_p1 ins_p2 tilt1 tilt2 c0..c5 */
    static const char *const mech_names[12] = {"ins_q1", "ins_q2", "ins_p1", "ins_p2", "tilt1", "tilt2",
                                               "c0", "c1", "c2", "c3", "c4", "c5"};
    /* the state whose σ sets each one's scale (a tilt is q/r: σ over the radius) */
    static const int mech_state[12] = {GIS_DQ1, GIS_DQ2, GIS_DP1, GIS_DP2, GIS_DQ1, GIS_DQ2,
                                       0, 1, 2, 3, 4, 5};
    static gis_filter_model fm;
    int i;
    int n_ref_states; /* states the reference file carries */
    double worst_g3 = 0.0;
    tol = open_fixture(name, "ref", &st, &ref, &cfg);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    stream_columns(&st, &sc);
    c_flags = tfx_col(&ref, "flags");
    c_x0 = tfx_col(&ref, "x0");
    c_p0 = tfx_col(&ref, "p0");
    c_in = tfx_col(&ref, "innovation");
    c_is = tfx_col(&ref, "innovation_sigma");
    c_nis = tfx_col(&ref, "nis");
    TEST_ASSERT_TRUE(c_flags >= 0 && c_x0 >= 0 && c_p0 >= 0 && c_nis >= 0);
    for (i = 0; i < 12; ++i) {
        c_mech[i] = tfx_col(&ref, mech_names[i]);
        TEST_ASSERT_TRUE_MESSAGE(c_mech[i] >= 0, mech_names[i]);
    }
    for (n_ref_states = 0; n_ref_states < 16; ++n_ref_states) {
        char nm[16];
        snprintf(nm, sizeof nm, "x%d", n_ref_states);
        if (tfx_col(&ref, nm) < 0) {
            break;
        }
    }
    worst = 0.0;
    for (;;) {
        gis_input in;
        gis_status s;
        const int a = tfx_next(&st);
        const int b = tfx_next(&ref);
        unsigned want_flags;
        TEST_ASSERT_EQUAL_INT(a, b);
        TEST_ASSERT_TRUE(a >= 0);
        if (a == 0) {
            break;
        }
        ++row;
        stream_input(&st, &sc, &in);
        s = gis_filter_step(&filter, &in, &out);
        if (s == GIS_ERR_TIME) {
            /* a gap beyond dt_max: the row policy of gis run restarts the filter */
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
            s = gis_filter_step(&filter, &in, &out);
        }
        want_flags = (unsigned)ref.v[c_flags];
        if (want_flags == GIS_FLAG_SKIPPED) {
            TEST_ASSERT_NOT_EQUAL_INT_MESSAGE(GIS_OK, s, "reference skipped this epoch");
            continue;
        }
        TEST_ASSERT_EQUAL_INT(GIS_OK, s);
        TEST_ASSERT_EQUAL_UINT_MESSAGE(want_flags, out.flags, "flags");
        gis_filter_get_state(&filter, &fs);
        for (i = GIS_NX; i < n_ref_states; ++i) {
            /* a reference state this build lacks (the flight build has no slope state):
             * the configuration inhibits it there, so it stays exactly 0 */
            TEST_ASSERT_EQUAL_DOUBLE(0.0, ref.v[c_x0 + i]);
            TEST_ASSERT_EQUAL_DOUBLE(0.0, ref.v[c_p0 + i]);
        }
        for (i = 0; i < GIS_NX; ++i) {
            if (i >= n_ref_states) {
                /* a build with more states than the reference (the host's slope state):
                 * the defaults inhibit them, so they stay exactly 0 */
                TEST_ASSERT_EQUAL_DOUBLE(0.0, fs.x[i]);
                TEST_ASSERT_EQUAL_DOUBLE(0.0, fs.p.m[i][i]);
                continue;
            }
            {
                const double p_ref = ref.v[c_p0 + i];
                const double sig = sqrt(p_ref > 0.0 ? p_ref : 0.0);
                close_to(fs.x[i], ref.v[c_x0 + i], sig, "state", row);
                close_to(fs.p.m[i][i], p_ref, 0.0, "variance", row);
            }
        }
        {
            /* the corrected mechanisation, the tilts and this epoch's closed-loop
             * correction, each at the scale of its state's σ */
            double got[12];
            gis_filter_last_model(&filter, &fm);
            got[0] = out.q[0];
            got[1] = out.q[1];
            got[2] = out.p[0];
            got[3] = out.p[1];
            got[4] = out.tilt[0];
            got[5] = out.tilt[1];
            for (i = 0; i < 6; ++i) {
                got[6 + i] = fm.correction[i];
            }
            const double state_tol = tol;
            tol = tol > MECH_TOL ? tol : MECH_TOL;
            for (i = 0; i < 12; ++i) {
                const double pv = ref.v[c_p0 + mech_state[i]];
                double sig = sqrt(pv > 0.0 ? pv : 0.0);
                if (i == 4 || i == 5) {
                    sig /= 6.371e6;
                }
                close_to(got[i], ref.v[c_mech[i]], sig, mech_names[i], row);
            }
            tol = state_tol;
        }
        {
            /* radius-3d: y = |q| − r̃ is the difference of two ~6.4e6 m numbers, so it
             * carries ~16 ulp(r) ≈ 2e-8 m of rounding whichever code computes it; that
             * allowance (and its effect 2√NIS·δ/σ on the NIS) is added to the scale */
            const double delta = cfg.scheme == GIS_SCHEME_RADIUS_3D ? 16.0 * 2.220446e-16 * in.r : 0.0;
            const double sig = ref.v[c_is];
            close_to(out.innovation, ref.v[c_in], sig + delta / tol, "innovation", row);
            close_to(out.innovation_sigma, ref.v[c_is], 0.0, "innovation sigma", row);
            close_to(out.nis, ref.v[c_nis], 1.0 + 2.0 * sqrt(fabs(ref.v[c_nis])) * delta / sig / tol,
                     "nis", row);
        }
        {
            const double d = fabs(out.g[2] - ref.v[c_x0 + GIS_G3]) /
                             (fabs(ref.v[c_x0 + GIS_G3]) + sqrt(ref.v[c_p0 + GIS_G3]));
            worst_g3 = d > worst_g3 ? d : worst_g3;
        }
    }
    printf("fixture %s: %ld epochs, worst relative deviation %.2e overall, %.2e on g3 "
           "(tolerance %.0e)\n", name, row, worst, worst_g3, tol);
    tfx_close(&st);
    tfx_close(&ref);
}


/* The fixed-lag smoother (gis/gis_lag.h) against gisref.lag on NAME.lag.csv: every
 * estimate given out, in order, at the same epoch, for the same epoch and with the same
 * closed flag; g3 and its σ within tol of the reference's σ (the filter's own tolerance:
 * the snapshots are sums of the same gains and innovations); then the window at the end. */
static void run_lag_fixture(const char *name)
{
    static gis_lag lag;
    tfx_csv st;
    tfx_csv ref;
    stream_cols sc;
    gis_config cfg;
    gis_lag_config lc;
    gis_output out;
    gis_lag_output lo;
    int c_t, c_tr, c_g, c_s, c_st, c_cl, c_fin;
    long given = 0;
    double worst_lag = 0.0;
    int i;
    tol = open_fixture(name, "lag", &st, &ref, &cfg);
    /* the lag and spacing of LAG_FIXTURES, from the reference's header */
    lc.lag_s = strcmp(name, "restart") == 0 ? 30.0 : 60.0;
    lc.spacing_s = 5.0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_init(&lag, &lc));
    stream_columns(&st, &sc);
    c_t = tfx_col(&ref, "t");
    c_tr = tfx_col(&ref, "t_ref");
    c_g = tfx_col(&ref, "g3");
    c_s = tfx_col(&ref, "g3_sigma");
    c_st = tfx_col(&ref, "g3_sigma_tied");
    c_cl = tfx_col(&ref, "closed");
    c_fin = tfx_col(&ref, "final");
    TEST_ASSERT_TRUE(c_t >= 0 && c_tr >= 0 && c_g >= 0 && c_s >= 0 && c_st >= 0 && c_cl >= 0 &&
                     c_fin >= 0);
    worst = 0.0;
    for (;;) {
        gis_input in;
        gis_status s;
        const int a = tfx_next(&st);
        TEST_ASSERT_TRUE(a >= 0);
        if (a == 0) {
            break;
        }
        stream_input(&st, &sc, &in);
        s = gis_lag_step(&lag, &filter, &in, &out, &lo);
        if (s == GIS_ERR_TIME) {
            /* the row policy's restart: the filter only; the lag closes its window */
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_filter_init(&filter, &cfg));
            s = gis_lag_step(&lag, &filter, &in, &out, &lo);
        }
        if (s != GIS_OK || !lo.valid) {
            continue;
        }
        TEST_ASSERT_EQUAL_INT_MESSAGE(1, tfx_next(&ref), "an estimate the reference lacks");
        ++given;
        TEST_ASSERT_EQUAL_INT(0, (int)ref.v[c_fin]);
        TEST_ASSERT_EQUAL_INT_MESSAGE((int)ref.v[c_cl], lo.closed, "closed");
        TEST_ASSERT_DOUBLE_WITHIN(1e-9, ref.v[c_t], st.v[sc.t]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-9, ref.v[c_tr], (double)lo.est.t.sec + lo.est.t.frac);
        close_to(lo.est.g3, ref.v[c_g], ref.v[c_s], "lagged g3", given);
        close_to(lo.est.g3_sigma, ref.v[c_s], 0.0, "lagged sigma", given);
        /* σ given f3 from v − c_f3²/P_f3f3, a difference of near variances: its variance
         * held at the scale of v */
        close_to(sq(lo.est.g3_sigma_tied), sq(ref.v[c_st]), sq(ref.v[c_s]), "lagged tied sigma",
                 given);
    }
    worst_lag = worst;
    for (i = 0; i < gis_lag_count(&lag); ++i) {
        gis_lag_estimate e;
        TEST_ASSERT_EQUAL_INT_MESSAGE(1, tfx_next(&ref), "a window snapshot the reference lacks");
        TEST_ASSERT_EQUAL_INT(1, (int)ref.v[c_fin]);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_lag_window(&lag, i, &e));
        TEST_ASSERT_DOUBLE_WITHIN(1e-9, ref.v[c_tr], (double)e.t.sec + e.t.frac);
        close_to(e.g3, ref.v[c_g], ref.v[c_s], "window g3", i);
        close_to(e.g3_sigma, ref.v[c_s], 0.0, "window sigma", i);
        close_to(sq(e.g3_sigma_tied), sq(ref.v[c_st]), sq(ref.v[c_s]), "window tied sigma", i);
    }
    TEST_ASSERT_EQUAL_INT_MESSAGE(0, tfx_next(&ref), "the reference has more estimates");
    printf("lag fixture %s: %ld estimates given out and %d at the end, worst relative "
           "deviation %.2e (given out) %.2e (all) (tolerance %.0e)\n",
           name, given, gis_lag_count(&lag), worst_lag, worst, tol);
    tfx_close(&st);
    tfx_close(&ref);
}

static void test_paper_flight_matches_the_reference(void) { run_fixture("paper_short"); }
static void test_low_gnss_rate_with_a_gap_matches_the_reference(void) { run_fixture("lowrate_gap"); }
static void test_outliers_and_a_refused_imu_row_match_the_reference(void) { run_fixture("outliers_bad_row"); }
static void test_radius_3d_scheme_matches_the_reference(void) { run_fixture("radius3d"); }
static void test_rate_derivative_from_differences_matches_the_reference(void) { run_fixture("no_dw_north"); }
static void test_gnss_solution_with_correlated_error_matches_the_reference(void) { run_fixture("radius_gm"); }
static void test_gauss_markov_anomaly_matches_the_reference(void) { run_fixture("gauss_markov"); }
static void test_horizontal_anomaly_estimation_matches_the_reference(void) { run_fixture("g12"); }
static void test_forced_updates_after_gated_ones_match_the_reference(void) { run_fixture("forced"); }
static void test_restart_after_a_gap_beyond_dt_max_matches_the_reference(void) { run_fixture("restart"); }
static void test_second_order_anomaly_matches_the_reference(void) { run_fixture("second_order"); }

static void test_lag_on_the_block_prediction_matches_the_reference(void) { run_lag_fixture("paper_short"); }
static void test_lag_on_the_general_prediction_matches_the_reference(void) { run_lag_fixture("g12"); }
static void test_lag_with_the_gnss_error_state_matches_the_reference(void) { run_lag_fixture("radius_gm"); }
static void test_lag_across_a_restart_matches_the_reference(void) { run_lag_fixture("restart"); }
static void test_binding_variance_caps_match_the_reference(void) { run_fixture("capped"); }
static void test_lag_under_binding_variance_caps_matches_the_reference(void) { run_lag_fixture("capped"); }

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_paper_flight_matches_the_reference);
    RUN_TEST(test_low_gnss_rate_with_a_gap_matches_the_reference);
    RUN_TEST(test_outliers_and_a_refused_imu_row_match_the_reference);
    RUN_TEST(test_radius_3d_scheme_matches_the_reference);
    RUN_TEST(test_rate_derivative_from_differences_matches_the_reference);
    RUN_TEST(test_gnss_solution_with_correlated_error_matches_the_reference);
    RUN_TEST(test_gauss_markov_anomaly_matches_the_reference);
    RUN_TEST(test_horizontal_anomaly_estimation_matches_the_reference);
    RUN_TEST(test_forced_updates_after_gated_ones_match_the_reference);
    RUN_TEST(test_restart_after_a_gap_beyond_dt_max_matches_the_reference);
    RUN_TEST(test_second_order_anomaly_matches_the_reference);
    RUN_TEST(test_lag_on_the_block_prediction_matches_the_reference);
    RUN_TEST(test_lag_on_the_general_prediction_matches_the_reference);
    RUN_TEST(test_lag_with_the_gnss_error_state_matches_the_reference);
    RUN_TEST(test_lag_across_a_restart_matches_the_reference);
    RUN_TEST(test_binding_variance_caps_match_the_reference);
    RUN_TEST(test_lag_under_binding_variance_caps_matches_the_reference);
    return UNITY_END();
}
