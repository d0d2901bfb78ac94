/* The 2D and 3D mechanisations against exact kinematics, and the linearised error model
 * (gis_errmodel) against the non-linear mechanisation (docs/design.md §3). */
#include <math.h>
#include <string.h>

#include "gis_errmodel.h"
#include "gis_scheme.h"
#include "gis/gis_field.h"
#include "gis_ins.h"
#include "tcommon.h"
#include "tflight.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

/* Run the 2D mechanisation with exact inputs at rate_hz for duration_s; worst errors. */
static void run_2d(const tflight *fl, double rate_hz, double duration_s, double *q_err,
                   double *p_err)
{
    const long n = (long)(duration_s * rate_hz + 0.5);
    const double dt = 1.0 / rate_hz;
    tflight_state s;
    gis_ins_sample a;
    gis_ins_sample b;
    gis_real x[GIS_INS2_N];
    long k;
    tflight_eval(fl, 0.0, &s);
    tc_sample(&s, &a);
    x[GIS_INS2_Q1] = 0.0;
    x[GIS_INS2_Q2] = 0.0;
    x[GIS_INS2_P1] = s.w[1] * s.r; /* docs/design.md §3 initial values */
    x[GIS_INS2_P2] = -s.w[0] * s.r;
    *q_err = 0.0;
    *p_err = 0.0;
    for (k = 1; k <= n; ++k) {
        tflight_eval(fl, (double)k * dt, &s);
        tc_sample(&s, &b);
        gis_ins2d_propagate(x, &a, &b, dt);
        a = b;
        *q_err = fmax(*q_err, fmax(fabs(x[GIS_INS2_Q1]), fabs(x[GIS_INS2_Q2])));
        *p_err = fmax(*p_err, fmax(fabs(x[GIS_INS2_P1] - s.p[0]), fabs(x[GIS_INS2_P2] - s.p[1])));
    }
}

static void test_2d_ins_with_error_free_inputs_at_10_hz_stays_within_1_cm_for_an_hour(void)
{
    tflight fl;
    double qe;
    double pe;
    tflight_paper(&fl);
    run_2d(&fl, 10.0, 3600.0, &qe, &pe);
    /* acceptance: |q1|, |q2| < 1 cm and |δp1|, |δp2| < 1e-5 m/s after 1 h. In float the
     * terms ω r (380 m/s) and G (9.8 m/s²) are resolved to 3e-5 m/s and 6e-7 m/s² at each
     * step, which the hour integrates (measured 0.075 m, 6e-4 m/s): twice that */
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(0.01, 0.15), 0.0, qe);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-5, 1.2e-3), 0.0, pe);
}

static void test_2d_ins_holds_at_1_hz_and_on_a_north_east_line(void)
{
    tflight fl;
    double qe;
    double pe;
    tflight_paper(&fl);
    fl.heading = 0.6;
    fl.lat0 = 1.0;
    fl.speed = 100.0;
    run_2d(&fl, 1.0, 3600.0, &qe, &pe);
    /* float: as at 10 Hz, with ten times the time step per rounding (measured 1.15 m,
     * 2.4e-3 m/s): twice that */
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(0.01, 2.5), 0.0, qe);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-5, 5e-3), 0.0, pe);
}

static void test_2d_ins_holds_at_200_hz(void)
{
    tflight fl;
    double qe;
    double pe;
    tflight_paper(&fl);
    run_2d(&fl, 200.0, 600.0, &qe, &pe);
    /* float: measured 0.023 m and 6e-4 m/s over the 10 minutes: twice that */
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(0.01, 0.05), 0.0, qe);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-5, 1.2e-3), 0.0, pe);
}

static void test_3d_ins_follows_exact_kinematics_for_ten_minutes(void)
{
    tflight fl;
    tflight_state s;
    gis_ins_sample a;
    gis_ins_sample b;
    gis_real x[6];
    int k;
    int i;
    tflight_paper(&fl);
    tflight_eval(&fl, 0.0, &s);
    tc_sample(&s, &a);
    for (i = 0; i < 3; ++i) {
        x[i] = s.q[i];
        x[3 + i] = s.p[i];
    }
    for (k = 1; k <= 6000; ++k) {
        tflight_eval(&fl, 0.1 * k, &s);
        tc_sample(&s, &b);
        gis_ins3d_propagate(x, &a, &b, 0.1);
        a = b;
    }
    /* the vertical channel is unstable (e-folding ~570 s) and the input interpolation
     * leaves ~1e-9 m/s² of force error: 1 cm and 1e-4 m/s over 600 s. In float the radius
     * itself is resolved to 0.5 m (measured: 0.018 m horizontally, 3.0 m vertically,
     * 1.7e-4 m/s): twice that */
    for (i = 0; i < 3; ++i) {
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(0.01, i < 2 ? 0.04 : 6.0), s.q[i], x[i]);
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-4, 4e-4), s.p[i], x[3 + i]);
    }
}

/* Propagate a perturbed and an unperturbed mechanisation over duration_s and compare
 * their difference with Φ_k···Φ_1 δx0 from the error model. */
static void check_linearisation(gis_scheme scheme, const double dx0[GIS_NX], double duration_s)
{
#ifdef GIS_SINGLE_PRECISION
    /* the check differences two mechanisations a metre apart on a 6.4e6 m radius: in
     * float that difference is at the resolution of the states themselves */
    (void)scheme;
    (void)dx0;
    (void)duration_s;
    TEST_IGNORE_MESSAGE("below the resolution of float: run in double precision");
#else
    const double dt = 0.1;
    const long n = (long)(duration_s / dt + 0.5);
    const int nstate = scheme == GIS_SCHEME_DALEMBERT_2D ? 4 : 6;
    static const int map2[4] = {GIS_DQ1, GIS_DQ2, GIS_DP1, GIS_DP2};
    static const int map3[6] = {GIS_DQ1, GIS_DQ2, GIS_DQ3, GIS_DP1, GIS_DP2, GIS_DP3};
    const int *map = scheme == GIS_SCHEME_DALEMBERT_2D ? map2 : map3;
    tflight fl;
    tflight_state s;
    gis_ins_sample a;
    gis_ins_sample b;
    gis_config cfg;
    unsigned char active[GIS_NX];
    static gis_matrix am;
    static gis_matrix phi;
    static gis_matrix work;
    gis_real nom[6];
    gis_real per[6];
    double dx[GIS_NX];
    double scale[GIS_NX];
    long k;
    int i;
    int j;
    gis_config_default(&cfg, scheme);
    gis_scheme_active(&cfg, active);
    tflight_paper(&fl);
    fl.heading = 0.6; /* ω1 ≠ 0 and ω̇ ≠ 0 exercise every term */
    tflight_eval(&fl, 0.0, &s);
    tc_sample(&s, &a);
    if (nstate == 4) {
        nom[0] = 0.0;
        nom[1] = 0.0;
        nom[2] = s.p[0];
        nom[3] = s.p[1];
    } else {
        for (i = 0; i < 3; ++i) {
            nom[i] = s.q[i];
            nom[3 + i] = s.p[i];
        }
    }
    for (i = 0; i < GIS_NX; ++i) {
        dx[i] = dx0[i];
    }
    for (i = 0; i < nstate; ++i) {
        per[i] = nom[i] + dx0[map[i]];
    }
    for (k = 1; k <= n; ++k) {
        gis_errmodel_point pt;
        double xn[GIS_NX];
        gis_real g[3];
        tflight_eval(&fl, (double)k * dt, &s);
        tc_sample(&s, &b);
        if (nstate == 4) {
            gis_ins2d_propagate(nom, &a, &b, dt);
            gis_ins2d_propagate(per, &a, &b, dt);
        } else {
            gis_ins3d_propagate(nom, &a, &b, dt);
            gis_ins3d_propagate(per, &a, &b, dt);
        }
        a = b;
        tc_real_vec(s.w, 3, pt.w);
        tc_real_vec(s.q, 3, pt.q);
        tc_real_vec(s.p, 3, pt.p);
        pt.speed = (gis_real)fl.speed;
        gis_field_platform(pt.q, (gis_real)sin(s.lat), (gis_real)cos(s.lat), g, pt.gamma);
        gis_scheme_ops_of(scheme)->system(&pt, &cfg, &am);
        gis_errmodel_transition(&am, active, dt, &phi, &work);
        for (i = 0; i < GIS_NX; ++i) {
            xn[i] = 0.0;
            for (j = 0; j < GIS_NX; ++j) {
                xn[i] += phi.m[i][j] * dx[j];
            }
        }
        for (i = 0; i < GIS_NX; ++i) {
            dx[i] = xn[i];
        }
    }
    /* the non-linear difference has second-order terms ~ (δq/r)·δx ≈ 1e-6 relative and
     * the model drops gyro-free terms of that order: 1e-3 of each state's size */
    for (i = 0; i < nstate; ++i) {
        scale[i] = fabs(dx[map[i]]);
    }
    for (i = 0; i < nstate; ++i) {
        const double actual = per[i] - nom[i];
        TEST_ASSERT_DOUBLE_WITHIN(1e-3 * scale[i] + 1e-6, dx[map[i]], actual);
    }
#endif
}

/* One step of dt in sub-steps against the same interval in ten steps of dt/10: RK4 with
 * interior samples (dt > 0.25 s) and, beyond 64 sub-steps, with the sub-step clamp; both
 * mechanisations. The difference is the integration error of the longer sub-steps. */
static void test_long_steps_use_interior_samples_and_the_substep_clamp(void)
{
    static const double dts[2] = {1.0, 20.0}; /* 4 sub-steps; 80 asked, 64 taken */
    tflight fl;
    tflight_state s;
    gis_ins_sample a;
    gis_ins_sample b;
    int d;
    int i;
    int k;
    tflight_paper(&fl);
    for (d = 0; d < 2; ++d) {
        const double dt = dts[d];
        gis_real x2[GIS_INS2_N];
        gis_real y2[GIS_INS2_N];
        gis_real x3[6];
        gis_real y3[6];
        tflight_eval(&fl, 0.0, &s);
        tc_sample(&s, &a);
        x2[GIS_INS2_Q1] = 0.0;
        x2[GIS_INS2_Q2] = 0.0;
        x2[GIS_INS2_P1] = s.w[1] * s.r;
        x2[GIS_INS2_P2] = -s.w[0] * s.r;
        for (i = 0; i < 3; ++i) {
            x3[i] = s.q[i];
            x3[3 + i] = s.p[i];
        }
        memcpy(y2, x2, sizeof y2);
        memcpy(y3, x3, sizeof y3);
        tflight_eval(&fl, dt, &s);
        tc_sample(&s, &b);
        gis_ins2d_propagate(x2, &a, &b, dt);
        gis_ins3d_propagate(x3, &a, &b, dt);
        for (k = 0; k < 10; ++k) {
            gis_ins_sample a1;
            gis_ins_sample b1;
            tflight_eval(&fl, dt * k / 10.0, &s);
            tc_sample(&s, &a1);
            tflight_eval(&fl, dt * (k + 1) / 10.0, &s);
            tc_sample(&s, &b1);
            gis_ins2d_propagate(y2, &a1, &b1, dt / 10.0);
            gis_ins3d_propagate(y3, &a1, &b1, dt / 10.0);
        }
        /* the inputs are interpolated over the whole interval in one case and over tenths
         * in the other, which is where the two differ (measured: 2e-8 m horizontally and
         * 2e-6 m vertically for 1 s; 8 mm and, in the 3D vertical channel, where a linear
         * force over 20 s of a climbing flight is a poor input, 4.8 m for 20 s) */
        {
            /* float: 5e-6 m and 15 m measured */
            const double tol_h = d == 0 ? TC_TOL(1e-6, 1e-5) : 0.03;
            const double tol_v = d == 0 ? 1e-4 : TC_TOL(10.0, 30.0);
            for (i = 0; i < 2; ++i) {
                TEST_ASSERT_DOUBLE_WITHIN(tol_h, y2[i], x2[i]);
                TEST_ASSERT_DOUBLE_WITHIN(tol_h, y3[i], x3[i]);
            }
            TEST_ASSERT_DOUBLE_WITHIN(tol_v, y3[2], x3[2]);
        }
        TEST_ASSERT_TRUE(fabs(x3[0] - s.q[0]) < 1.0 && x3[3] != s.p[0]);
    }
}

/* The 2D-INS equations (docs/design.md §3) with the full field of gis_field_platform, for
 * the reference below. */
static void exact_rate_2d(const gis_ins_sample *s, const gis_real *x, gis_real *xdot)
{
    const gis_real *w = s->w;
    const gis_real p3 = s->rdot - w[1] * x[0] + w[0] * x[1];
    gis_real q[3];
    gis_real g[3];
    q[0] = x[0];
    q[1] = x[1];
    q[2] = s->r;
    gis_field_platform(q, s->sin_lat, s->cos_lat, g, 0);
    xdot[0] = -w[1] * s->r + w[2] * x[1] + x[2];
    xdot[1] = -w[2] * x[0] + w[0] * s->r + x[3];
    xdot[2] = -w[1] * p3 + w[2] * x[3] + g[0] + s->f[0];
    xdot[3] = -w[2] * x[2] + w[0] * p3 + g[1] + s->f[1];
}

static void test_2d_field_linearised_over_an_epoch_equals_the_full_field(void)
{
    /* The longest accepted epoch (16 s, 64 RK4 sub-steps) in a 100 m/s climb, 50 km off the
     * platform's vertical so that both terms of the field count: the mechanisation, whose
     * field is linearised in the radius about the epoch's start, against RK4 on the same
     * sub-steps with the field evaluated in full at every stage. Constant F, ω and ṙ make
     * the interpolated inputs exact (r linear in t), so only the field differs: by its
     * second-order remainder, 7.5 δ² of the central term (0.077 m/s² at 50 km) and 12 δ²
     * of the J2 term (0.016 m/s²), with δ growing to 2.5e-4 (mean δ² a third of that
     * squared): 2.6e-7 m/s over the 16 s, 1.9e-7 measured; tolerance 5e-7 m/s and 4e-6 m.
     * A wrong sign of either first-order term, or δ without its horizontal part, moves p
     * by 1e-5 m/s or more. */
    const double dt = 16.0;
    const int n = 64;
    const double h = dt / n;
    const double lat = 0.7;
    gis_ins_sample a;
    gis_ins_sample b;
    gis_ins_sample s;
    gis_real x[GIS_INS2_N] = {5e4, -3e4, 0.1, 0.2};
    gis_real y[GIS_INS2_N];
    int k;
    int i;
    memset(&a, 0, sizeof a);
    a.f[0] = 0.05;
    a.f[1] = -0.02;
    a.f[2] = 9.8;
    a.w[0] = -1e-5;
    a.w[1] = 2e-5;
    a.w[2] = 5e-5;
    a.r = 6.37e6;
    a.rdot = 100.0;
    a.sin_lat = sin(lat);
    a.cos_lat = cos(lat);
    b = a;
    b.r = a.r + a.rdot * dt;
    memcpy(y, x, sizeof y);
    gis_ins2d_propagate(x, &a, &b, dt);
    s = a;
    for (k = 0; k < n; ++k) {
        gis_real k1[4], k2[4], k3[4], k4[4], t[4];
        s.r = a.r + a.rdot * h * k;
        exact_rate_2d(&s, y, k1);
        for (i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k1[i];
        s.r += 0.5 * h * a.rdot;
        exact_rate_2d(&s, t, k2);
        for (i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k2[i];
        exact_rate_2d(&s, t, k3);
        for (i = 0; i < 4; ++i) t[i] = y[i] + h * k3[i];
        s.r += 0.5 * h * a.rdot;
        exact_rate_2d(&s, t, k4);
        for (i = 0; i < 4; ++i) y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    /* float: its own rounding of 5e4 m (4e-3 m) and of the 0.26 m/s the field adds */
    for (i = 0; i < 2; ++i) {
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(4e-6, 2e-2), y[i], x[i]);
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(5e-7, 1e-3), y[2 + i], x[2 + i]);
    }
}

static void test_2d_error_model_matches_the_mechanisation_over_3000_s(void)
{
    double dx0[GIS_NX] = {0};
    dx0[GIS_DQ1] = 20.0;
    dx0[GIS_DQ2] = -15.0;
    dx0[GIS_DP1] = 0.02;
    dx0[GIS_DP2] = 0.03;
    check_linearisation(GIS_SCHEME_DALEMBERT_2D, dx0, 3000.0);
}

static void test_3d_error_model_matches_the_mechanisation_over_3000_s(void)
{
    double dx0[GIS_NX] = {0};
    dx0[GIS_DQ1] = 20.0;
    dx0[GIS_DQ2] = -15.0;
    dx0[GIS_DQ3] = 0.5;
    dx0[GIS_DP1] = 0.02;
    dx0[GIS_DP2] = 0.03;
    dx0[GIS_DP3] = -0.001;
    check_linearisation(GIS_SCHEME_RADIUS_3D, dx0, 3000.0);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_2d_ins_with_error_free_inputs_at_10_hz_stays_within_1_cm_for_an_hour);
    RUN_TEST(test_2d_ins_holds_at_1_hz_and_on_a_north_east_line);
    RUN_TEST(test_2d_ins_holds_at_200_hz);
    RUN_TEST(test_3d_ins_follows_exact_kinematics_for_ten_minutes);
    RUN_TEST(test_long_steps_use_interior_samples_and_the_substep_clamp);
    RUN_TEST(test_2d_field_linearised_over_an_epoch_equals_the_full_field);
    RUN_TEST(test_2d_error_model_matches_the_mechanisation_over_3000_s);
    RUN_TEST(test_3d_error_model_matches_the_mechanisation_over_3000_s);
    return UNITY_END();
}
