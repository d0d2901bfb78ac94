/* The strapdown front end (docs/design.md §11) against closed forms: a static IMU at an
 * arbitrary attitude for an hour, alignment by gyrocompassing and by a given heading, the
 * classic coning motion, a body spinning under a constant specific force (the rotation and
 * sculling terms), the levelling torque's time constant, and its refusals. Truth is formed
 * here in double from the motion's analytic increments, never from the front end; and the
 * numpy reference (tools/gisref/strapdown.py) on the fixtures tests/fixtures/strapdown_*. */
#include <math.h>
#include <string.h>

#include "gis/gis_field.h"
#include "gis/gis_strapdown.h"
#include "tcommon.h"
#include "tfixture.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#define PI 3.14159265358979323846
#define LAT 0.7      /* rad, geocentric */
#define RADIUS 6.38e6 /* m */

static void qmul(const double a[4], const double b[4], double c[4])
{
    c[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    c[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    c[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    c[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* C(q) v by the matrix of q (an independent form of the rotation from the library's). */
static void qrot(const double q[4], const double v[3], double out[3])
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    const double m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    int i;
    for (i = 0; i < 3; ++i) {
        out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
    }
}

static void qrot_inv(const double q[4], const double v[3], double out[3])
{
    const double c[4] = {q[0], -q[1], -q[2], -q[3]};
    qrot(c, v, out);
}

/* Angle (rad) of the rotation between two attitudes. */
static double qangle(const double a[4], const gis_real b[4])
{
    const double ac[4] = {a[0], -a[1], -a[2], -a[3]};
    const double bd[4] = {b[0], b[1], b[2], b[3]};
    double d[4];
    qmul(ac, bd, d);
    return 2.0 * sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3]);
}

/* body (frd) → platform (ENU) from heading ψ, pitch θ, roll φ: C = T · Rz(ψ) Ry(θ) Rx(φ),
 * T the NED → ENU swap */
static void attitude_quat(double psi, double theta, double phi, double q[4])
{
    const double qz[4] = {cos(psi / 2), 0, 0, sin(psi / 2)};
    const double qy[4] = {cos(theta / 2), 0, sin(theta / 2), 0};
    const double qx[4] = {cos(phi / 2), sin(phi / 2), 0, 0};
    /* NED → ENU: a rotation of π about the axis (1, 1, 0)/√2 */
    const double qt[4] = {0, sqrt(0.5), sqrt(0.5), 0};
    double a[4], b[4];
    qmul(qz, qy, a);
    qmul(a, qx, b);
    qmul(qt, b, q);
}

/* The static level frame: Earth rate, momentum and specific force in ENU. */
static void static_frame(double w[3], double p[3], double f[3])
{
    const gis_real qv[3] = {0, 0, (gis_real)RADIUS};
    gis_real g[3];
    w[0] = 0.0;
    w[1] = GIS_EARTH_RATE * cos(LAT);
    w[2] = GIS_EARTH_RATE * sin(LAT);
    p[0] = GIS_EARTH_RATE * RADIUS * cos(LAT);
    p[1] = 0.0;
    p[2] = 0.0;
    gis_field_platform(qv, (gis_real)sin(LAT), (gis_real)cos(LAT), g, 0);
    /* F = ω × p − G (the steady D'Alembert balance) */
    f[0] = w[1] * p[2] - w[2] * p[1] - g[0];
    f[1] = w[2] * p[0] - w[0] * p[2] - g[1];
    f[2] = w[0] * p[1] - w[1] * p[0] - g[2];
}

static gis_strapdown_nav static_nav(void)
{
    double w[3], p[3], f[3];
    gis_strapdown_nav nav;
    int i;
    static_frame(w, p, f);
    memset(&nav, 0, sizeof nav);
    for (i = 0; i < 3; ++i) {
        nav.p[i] = (gis_real)p[i];
    }
    nav.r = (gis_real)RADIUS;
    nav.lat = (gis_real)LAT;
    return nav;
}

static gis_time at(long k, double h)
{
    gis_time t;
    const double s = (double)k * h;
    t.sec = (int64_t)floor(s);
    t.frac = (gis_real)(s - floor(s));
    return t;
}

/* Static for an hour at 100 Hz with perfect sensors, started at the true attitude:
 * constant increments Δθ = C_pb ω h, Δv = C_pb F h (body and level frame both turn with the
 * Earth). The frame must stay level and F equal the static balance. Double: 1e-9 rad, as
 * the design requires (measured 1e-16); float, whose quaternion keeps 6e-8, measured
 * 3.4e-8 rad, 2e-7 allowed. F: 2e-10 m/s² measured in double (1e-9 allowed), 2e-5 in float
 * (Δv of 0.1 m/s kept to 6e-9, over 0.01 s; 1e-4 allowed). */
static void test_static_hour_stays_level(void)
{
    const double h = 0.01;
    const long n = 360000;
    double w[3], p[3], f[3], wb[3], fb[3], qt[4];
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav = static_nav();
    gis_imu_increment inc;
    gis_input in;
    gis_real qe[4];
    gis_real qtr[4];
    double max_df = 0.0;
    long k;
    int i;
    int ready;
    static_frame(w, p, f);
    attitude_quat(1.1, 0.3, -0.4, qt);
    qrot_inv(qt, w, wb);
    qrot_inv(qt, f, fb);
    for (i = 0; i < 4; ++i) {
        qtr[i] = (gis_real)qt[i];
    }
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, qtr));
    for (i = 0; i < 3; ++i) {
        inc.dtheta[i] = (gis_real)(wb[i] * h);
        inc.dv[i] = (gis_real)(fb[i] * h);
    }
    for (k = 0; k <= n; ++k) {
        inc.t = at(k, h);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
        if (ready) {
            for (i = 0; i < 3; ++i) {
                max_df = fmax(max_df, fabs((double)in.f[i] - f[i]));
                /* the platform rate is the Earth rate (rounding apart) */
                TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-18, 1e-11), w[i], in.w[i]);
            }
        }
    }
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_attitude(&fe, qe));
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-9, 2e-7), 0.0, qangle(qt, qe));
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-9, 1e-4), 0.0, max_df);
}

/* Alignment of a static IMU at an arbitrary attitude, perfect sensors: gyrocompassing
 * and a given heading both give the true attitude. The window's mean vectors rotate about a
 * fixed axis: their direction is that of the window's middle once the shrinking of the
 * turning part is undone (without that, 4e-7 rad); what is left is rounding (5e-14 rad in
 * double, 1e-11 allowed; in float 4e-5 rad by gyrocompassing, whose heading comes from the
 * horizontal Earth rate summed over 6 000 samples, 2e-4 allowed, and 1e-6 rad with the
 * heading given, 1e-5 allowed). */
static gis_status align_at(gis_sd_heading mode, double psi, double theta, double phi,
                           double *err_rad)
{
    const double h = 0.01;
    double w[3], p[3], f[3], wb[3], fb[3], qt[4];
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav = static_nav();
    gis_imu_increment inc;
    gis_input in;
    gis_real qe[4];
    gis_status st = GIS_OK;
    long k;
    int i;
    int ready = 0;
    static_frame(w, p, f);
    attitude_quat(psi, theta, phi, qt);
    qrot_inv(qt, w, wb);
    qrot_inv(qt, f, fb);
    cfg.align_s = 60.0;
    cfg.heading = mode;
    nav.heading = (gis_real)psi;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    for (i = 0; i < 3; ++i) {
        inc.dtheta[i] = (gis_real)(wb[i] * h);
        inc.dv[i] = (gis_real)(fb[i] * h);
    }
    for (k = 0; k <= 6100 && st == GIS_OK; ++k) {
        inc.t = at(k, h);
        st = gis_strapdown_step(&fe, &inc, &nav, &in, &ready);
        if (k <= 6000) {
            TEST_ASSERT_EQUAL_INT(0, ready); /* no output while aligning, nor just after */
        }
    }
    if (st != GIS_OK) {
        TEST_ASSERT_EQUAL_INT(GIS_ERR_NOT_INITIALISED, gis_strapdown_attitude(&fe, qe));
        return st;
    }
    TEST_ASSERT_EQUAL_INT(1, ready);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_attitude(&fe, qe));
    *err_rad = qangle(qt, qe);
    return GIS_OK;
}

static void align_static(gis_sd_heading mode, double *err_rad)
{
    TEST_ASSERT_EQUAL_INT(GIS_OK, align_at(mode, 0.65, -0.09, 0.17, err_rad));
}

static void test_gyrocompass_alignment_finds_the_attitude(void)
{
    double err;
    align_static(GIS_SD_HEADING_GYROCOMPASS, &err);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-11, 2e-4), 0.0, err);
}

static void test_given_heading_alignment_finds_the_attitude(void)
{
    double err;
    align_static(GIS_SD_HEADING_GIVEN, &err);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-11, 1e-5), 0.0, err);
}

/* The classic coning motion: q(t) = (cos β/2, 0, sin β/2 cos Ωt, sin β/2 sin Ωt), whose body
 * rate is (−2Ω sin² β/2, −Ω sin β sin Ωt, Ω sin β cos Ωt) and whose increments are therefore
 * closed forms. The platform is held inertial (zero momentum at the equator). */
static double coning_drift(double beta, double omega, double h, double seconds)
{
    const long n = (long)(seconds / h + 0.5);
    const double s2 = sin(beta / 2) * sin(beta / 2);
    double q0[4], qn[4];
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav;
    gis_imu_increment inc;
    gis_input in;
    gis_real qe[4];
    gis_real qs[4];
    long k;
    int i;
    int ready;
    memset(&nav, 0, sizeof nav);
    nav.r = (gis_real)RADIUS;
    q0[0] = cos(beta / 2);
    q0[1] = 0.0;
    q0[2] = sin(beta / 2);
    q0[3] = 0.0;
    for (i = 0; i < 4; ++i) {
        qs[i] = (gis_real)q0[i];
    }
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, qs));
    for (k = 0; k <= n + 1; ++k) {
        const double t1 = (double)k * h;
        const double t0 = t1 - h;
        inc.t = at(k, h);
        inc.dtheta[0] = (gis_real)(-2.0 * omega * s2 * h);
        inc.dtheta[1] = (gis_real)(sin(beta) * (cos(omega * t1) - cos(omega * t0)));
        inc.dtheta[2] = (gis_real)(sin(beta) * (sin(omega * t1) - sin(omega * t0)));
        for (i = 0; i < 3; ++i) {
            inc.dv[i] = 0.0;
        }
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    }
    /* the attitude given out is that of epoch n (one epoch behind the last sample) */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_attitude(&fe, qe));
    qn[0] = cos(beta / 2);
    qn[1] = 0.0;
    qn[2] = sin(beta / 2) * cos(omega * (double)n * h);
    qn[3] = sin(beta / 2) * sin(omega * (double)n * h);
    return qangle(qn, qe);
}

/* β = 0.01 rad at 2 Hz sampled at 100 Hz for 10 s. The one-previous-sample coning term
 * leaves a drift of order (Ωh)⁴ (docs/design.md §11): 5.2e-9 rad/s here, 5.2e-8 rad at 10 s
 * and 1.04e-7 at 20 s (linear), against 1.65e-6 rad/s without the coning term, the
 * order (Ωh)²; an independent numpy integration of the same algorithm gives the same
 * figures. Allowed: 8e-8 rad (double), 1e-4 rad (float: 1 000 steps rounding at 6e-8).
 * Halving h must divide the drift by about 16 (fourth order); more than 10 is required, which
 * a wrong coefficient or sign of the coning term fails (second order: 4). */
static void test_coning_drift_within_the_algorithm_error(void)
{
    const double omega = 2.0 * PI * 2.0;
    const double err = coning_drift(0.01, omega, 0.01, 10.0);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(8e-8, 1e-4), 0.0, err);
#ifndef GIS_SINGLE_PRECISION
    TEST_ASSERT_TRUE(coning_drift(0.01, omega, 0.005, 10.0) < err / 10.0);
#endif
}

/* A body spinning at ρ about its z axis under a constant specific force in a non-rotating
 * platform: Δv in body axes is the closed-form integral of the rotating force, and the
 * front end must give the constant force back. The rotation term ½ Δθ × Δv is the whole of
 * what makes this work: without it the error is ρh/2 · |F| (0.5 % here). With it and the
 * sculling term, expanding Δv(k) and Δv(k−1) in ρh leaves + (ρh)²/6 of the rotating
 * (horizontal) part of F: 1.7e-5 and 3.3e-5 m/s² here; 4e-5 allowed. */
static void test_spinning_body_gives_the_constant_force(void)
{
    const double h = 0.01;
    const double rho = 1.0; /* rad/s */
    const double fp[3] = {1.0, -2.0, 9.8};
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav;
    gis_imu_increment inc;
    gis_input in;
    const gis_real q0[4] = {1, 0, 0, 0};
    long k;
    int i;
    int ready;
    int outputs = 0;
    memset(&nav, 0, sizeof nav);
    nav.r = (gis_real)RADIUS;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q0));
    for (k = 0; k <= 2000; ++k) {
        /* C_bp(t) = Rz(ρt): f_b = Rz(−ρt) f_p; ∫ over [t0, t1] in closed form */
        const double t1 = (double)k * h;
        const double t0 = t1 - h;
        const double ic = (sin(rho * t1) - sin(rho * t0)) / rho;  /* ∫ cos */
        const double is = (cos(rho * t0) - cos(rho * t1)) / rho;  /* ∫ sin */
        inc.t = at(k, h);
        inc.dtheta[0] = 0.0;
        inc.dtheta[1] = 0.0;
        inc.dtheta[2] = (gis_real)(rho * h);
        inc.dv[0] = (gis_real)(ic * fp[0] + is * fp[1]);
        inc.dv[1] = (gis_real)(-is * fp[0] + ic * fp[1]);
        inc.dv[2] = (gis_real)(fp[2] * h);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
        if (ready && k > 2) { /* the first sample's interval is not the front end's */
            ++outputs;
            for (i = 0; i < 3; ++i) {
                TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(4e-5, 1e-4), fp[i], in.f[i]);
            }
        }
    }
    TEST_ASSERT_TRUE(outputs > 1990);
}

/* The closed loop: with the filter's horizontal position fed back (here the true tilt
 * times r, as a perfect filter would give it), the platform's tilt decays as exp(−t/τ)
 * (docs/design.md §11). 1e-4 rad tilt, τ = 100 s, 300 s: 4.98e-6 rad expected, ±10 %
 * (the loop acts on a one-epoch-old position, a 1e-4 relative delay). */
static void test_levelling_torque_removes_a_tilt_with_its_time_constant(void)
{
    const double h = 0.01;
    const double tilt0 = 1e-4;
    double w[3], p[3], f[3], wb[3], fb[3], qt[4], qoff[4], qstart[4];
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav = static_nav();
    gis_imu_increment inc;
    gis_input in;
    gis_real qs[4];
    gis_real qe[4];
    double tilt = 0.0;
    long k;
    int i;
    int ready;
    static_frame(w, p, f);
    attitude_quat(2.0, 0.05, 0.1, qt);
    qrot_inv(qt, w, wb);
    qrot_inv(qt, f, fb);
    /* start tilted about the axis (1, 1, 0)/√2 */
    qoff[0] = cos(tilt0 / 2);
    qoff[1] = sin(tilt0 / 2) * sqrt(0.5);
    qoff[2] = sin(tilt0 / 2) * sqrt(0.5);
    qoff[3] = 0.0;
    qmul(qoff, qt, qstart);
    for (i = 0; i < 4; ++i) {
        qs[i] = (gis_real)qstart[i];
    }
    cfg.level_tau_s = 100.0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, qs));
    for (i = 0; i < 3; ++i) {
        inc.dtheta[i] = (gis_real)(wb[i] * h);
        inc.dv[i] = (gis_real)(fb[i] * h);
    }
    nav.has_tilt = 1;
    for (k = 0; k <= 30000; ++k) {
        const double e3[3] = {0, 0, 1};
        double ub[3], up[3], qd[4];
        inc.t = at(k, h);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
        /* the true up in the platform's axes: C_bp(estimate) C_pb(true) e3 */
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_attitude(&fe, qe));
        for (i = 0; i < 4; ++i) {
            qd[i] = qe[i];
        }
        qrot_inv(qt, e3, ub);
        qrot(qd, ub, up);
        nav.q[0] = (gis_real)(RADIUS * up[0]);
        nav.q[1] = (gis_real)(RADIUS * up[1]);
        tilt = sqrt(up[0] * up[0] + up[1] * up[1]);
    }
    TEST_ASSERT_DOUBLE_WITHIN(0.1 * tilt0 * exp(-3.0), tilt0 * exp(-3.0), tilt);
}

/* Refused calls: the status names the cause and the front end is unchanged. */
/* A level frd body heading 30° east of North (the quaternion of NED → ENU after the yaw,
 * composed by hand: (0, a(c + s), a(c − s), 0), a = √½, c, s of ψ/2): its x axis points
 * along (sin ψ, cos ψ, 0) in E N U, y along (cos ψ, −sin ψ, 0) and z down, so the lever
 * (1, 0.5, −2) m is (sin ψ + 0.5 cos ψ, cos ψ − 0.5 sin ψ, 2) m in platform axes. */
static void test_the_lever_arm_in_platform_axes(void)
{
    gis_strapdown fe;
    const gis_strapdown_config cfg = gis_strapdown_default_config();
    const double psi = 30.0 * 3.14159265358979323846 / 180.0;
    const double a = sqrt(0.5), c = cos(psi / 2.0), s = sin(psi / 2.0);
    const gis_real q[4] = {0, (gis_real)(a * (c + s)), (gis_real)(a * (c - s)), 0};
    const gis_real lever[3] = {1, 0.5, -2};
    gis_real lp[3];
    gis_real up;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NOT_INITIALISED, gis_strapdown_lever(&fe, lever, lp));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_lever(&fe, lever, lp));
    /* 1e-6 m: float's rounding of a unit quaternion acting on 2 m */
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, sin(psi) + 0.5 * cos(psi), lp[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, cos(psi) - 0.5 * sin(psi), lp[1]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, 2.0, lp[2]);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_lever_up(&fe, lever, &up));
    TEST_ASSERT_EQUAL_DOUBLE(lp[2], up);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_lever(NULL, lever, lp));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_lever(&fe, NULL, lp));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_lever(&fe, lever, NULL));
}

static void test_refusals_leave_the_front_end_unchanged(void)
{
    gis_strapdown fe;
    gis_strapdown before;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav = static_nav();
    gis_imu_increment inc;
    gis_input in;
    const gis_real q0[4] = {1, 0, 0, 0};
    const gis_real qbad[4] = {3, 0, 0, 0};
    const gis_real lever[3] = {1, 0, -2};
    gis_real up;
    int ready;
    memset(&inc, 0, sizeof inc);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_init(NULL, &cfg));
    cfg.align_s = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.heading = (gis_sd_heading)7;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.level_tau_s = -1.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NOT_INITIALISED, gis_strapdown_lever_up(&fe, lever, &up));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_set_attitude(&fe, qbad));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q0));
    /* level body: frd z down is platform −Up, so the lever's z = −2 m is 2 m up */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_lever_up(&fe, lever, &up));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, -2.0, up);
    inc.t = at(0, 0.01);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    memcpy(&before, &fe, sizeof fe);
    inc.t = at(1, 0.01);
    inc.dv[2] = (gis_real)NAN;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.dv[2] = 100.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.dv[2] = 0.1;
    nav.r = 1.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    inc.t = at(0, 0.01);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_TIME, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_step(&fe, NULL, &nav, &in, &ready));
    TEST_ASSERT_EQUAL_INT(0, memcmp(&before, &fe, sizeof fe));
}

/* Headings round the compass, the IMU mounted upside down or on its side: every attitude is
 * found (these take the quaternion-from-matrix extraction through each of its four
 * branches: the largest of w, x, y, z). Tolerances as above. */
static void test_alignment_at_any_attitude(void)
{
    const double att[][3] = {{0.0, 0.0, 0.0},    {PI / 2, 0.1, 0.0}, {PI, 0.0, 0.05},
                             {-PI / 2, 0.0, PI}, {2.5, 0.3, PI / 2}, {-2.0, -0.4, -2.5},
                             {0.3, 0.0, PI},     {PI, 0.2, PI}};
    unsigned j;
    for (j = 0; j < sizeof att / sizeof att[0]; ++j) {
        double err = 1.0;
        TEST_ASSERT_EQUAL_INT(GIS_OK, align_at(GIS_SD_HEADING_GIVEN, att[j][0], att[j][1],
                                               att[j][2], &err));
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-10, 2e-5), 0.0, err);
        err = 1.0;
        TEST_ASSERT_EQUAL_INT(GIS_OK, align_at(GIS_SD_HEADING_GYROCOMPASS, att[j][0],
                                               att[j][1], att[j][2], &err));
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-10, 2e-4), 0.0, err);
    }
}

/* The body's x axis vertical (pitch 90°): its azimuth, the given heading, defines no
 * attitude, and the alignment says so (GIS_ERR_RANGE) rather than make one up. */
static void test_alignment_with_the_x_axis_vertical_is_refused(void)
{
    double err;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, align_at(GIS_SD_HEADING_GIVEN, 0.3, PI / 2, 0.0, &err));
}

/* A platform that does not turn (zero momentum at the equator) and a body at rest in it:
 * the alignment's mean over the turn has nothing to undo, and the level attitude with the
 * given heading is found exactly (1e-12 rad; float 1e-6). */
static void test_alignment_without_any_rotation(void)
{
    const double h = 0.01;
    double qt[4];
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav;
    gis_imu_increment inc;
    gis_input in;
    gis_real qe[4];
    long k;
    int ready = 0;
    memset(&nav, 0, sizeof nav);
    nav.r = (gis_real)RADIUS;
    nav.heading = (gis_real)1.1;
    attitude_quat(1.1, 0.0, 0.0, qt);
    memset(&inc, 0, sizeof inc);
    inc.dv[2] = (gis_real)(-9.8 * h); /* frd: the specific force points up, along −z */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    for (k = 0; k <= 6010; ++k) {
        inc.t = at(k, h);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    }
    TEST_ASSERT_EQUAL_INT(1, ready);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-9, 1e-5), 9.8, in.f[2]);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_attitude(&fe, qe));
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-12, 1e-6), 0.0, qangle(qt, qe));
}

/* One increment of 0.5 rad about x (beyond the series form of the rotation vector's
 * quaternion, 0.1 rad) in a non-turning platform: the attitude is turned by exactly that
 * (1e-12 rad; float 1e-6). */
static void test_a_large_increment_turns_the_attitude_by_its_angle(void)
{
    const double h = 0.01;
    const double qx[4] = {cos(0.25), sin(0.25), 0.0, 0.0};
    const gis_real q0[4] = {1, 0, 0, 0};
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav;
    gis_imu_increment inc;
    gis_input in;
    gis_real qe[4];
    int ready = 0;
    memset(&nav, 0, sizeof nav);
    nav.r = (gis_real)RADIUS;
    memset(&inc, 0, sizeof inc);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q0));
    inc.t = at(0, h);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.t = at(1, h);
    inc.dtheta[0] = 0.5;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.t = at(2, h);
    inc.dtheta[0] = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    TEST_ASSERT_EQUAL_INT(1, ready);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_attitude(&fe, qe));
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-12, 1e-6), 0.0, qangle(qx, qe));
}

/* The navigation solution from a filter output: p, the horizontal offsets, r = q3, the
 * latitude given, and the levelling switched on. */
static void test_nav_from_a_filter_output(void)
{
    gis_output out;
    gis_strapdown_nav nav;
    memset(&out, 0, sizeof out);
    memset(&nav, 0, sizeof nav);
    out.p[0] = 100.0;
    out.p[1] = -20.0;
    out.p[2] = 3.0;
    out.q[0] = 1.5;
    out.q[1] = -2.5;
    out.q[2] = 6.4e6;
    gis_strapdown_nav_from(&out, (gis_real)0.5, &nav);
    TEST_ASSERT_EQUAL_DOUBLE(100.0, nav.p[0]);
    TEST_ASSERT_EQUAL_DOUBLE(-20.0, nav.p[1]);
    TEST_ASSERT_EQUAL_DOUBLE(3.0, nav.p[2]);
    TEST_ASSERT_EQUAL_DOUBLE(1.5, nav.q[0]);
    TEST_ASSERT_EQUAL_DOUBLE(-2.5, nav.q[1]);
    TEST_ASSERT_EQUAL_DOUBLE(6.4e6, nav.r);
    TEST_ASSERT_EQUAL_DOUBLE((gis_real)0.5, nav.lat);
    TEST_ASSERT_EQUAL_INT(1, nav.has_tilt);
    gis_strapdown_nav_from(NULL, (gis_real)0.5, &nav); /* no effect, no crash */
    gis_strapdown_nav_from(&out, (gis_real)0.5, NULL);
    TEST_ASSERT_EQUAL_DOUBLE(100.0, nav.p[0]);
}

/* Every entry point refuses NULL and non-finite arguments with its status. */
static void test_null_and_non_finite_arguments(void)
{
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav = static_nav();
    gis_imu_increment inc;
    gis_input in;
    gis_real q[4] = {1, 0, 0, 0};
    const gis_real lever[3] = {0, 0, 0};
    gis_real up;
    int ready;
    memset(&inc, 0, sizeof inc);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_init(&fe, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_set_attitude(NULL, q));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_set_attitude(&fe, NULL));
    q[2] = (gis_real)NAN;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_set_attitude(&fe, q));
    q[2] = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_attitude(NULL, q));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_attitude(&fe, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NOT_INITIALISED, gis_strapdown_attitude(&fe, q));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_lever_up(NULL, lever, &up));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_lever_up(&fe, NULL, &up));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_lever_up(&fe, lever, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_step(NULL, &inc, &nav, &in, &ready));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_step(&fe, &inc, NULL, &in, &ready));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_step(&fe, &inc, &nav, NULL, &ready));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_step(&fe, &inc, &nav, &in, NULL));
    inc.t = at(0, 0.01);
    nav.heading = (gis_real)NAN;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    nav.q[1] = (gis_real)INFINITY;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    nav.p[2] = (gis_real)NAN;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    inc.dtheta[1] = (gis_real)NAN;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.dtheta[1] = 10.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.dtheta[1] = 0.0;
    inc.t.frac = (gis_real)2.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.t = at(0, 0.01);
    {
        /* each field of the navigation solution alone */
        gis_real *const fields[] = {&nav.r, &nav.lat, &nav.q[0], &nav.p[0], &nav.p[1]};
        unsigned j;
        for (j = 0; j < sizeof fields / sizeof fields[0]; ++j) {
            const gis_real keep = *fields[j];
            *fields[j] = (gis_real)NAN;
            TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE,
                                  gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
            *fields[j] = keep;
        }
    }
    nav.r = (gis_real)1e9;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    nav.lat = (gis_real)1.565; /* beyond 89.5°, where tan φ of the transport rate blows up */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    nav.p[2] = 4000.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    nav.q[0] = 2e5;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    nav.q[1] = -2e5;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    nav = static_nav();
    inc.dv[0] = -60.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.dv[0] = 0.0;
    /* the time base: opened, then a gap longer than the library takes */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    inc.t = at(100000, 0.01);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_TIME, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    /* an interval under GIS_SD_MIN_DT_S: F = Δv/dt would overflow (found by the fuzz target) */
    inc.t = at(0, 0.01);
    inc.t.frac = (gis_real)1e-9;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_TIME, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    /* configurations */
    cfg.align_s = 4000.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.level_tau_s = (gis_real)INFINITY;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg.level_tau_s = (gis_real)0.5; /* below GIS_SD_MIN_LEVEL_TAU_S */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.heading = GIS_SD_HEADING_GYROCOMPASS;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    /* a quaternion far from unit length is not a rotation */
    q[0] = 0.1;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_set_attitude(&fe, q));
}

/* Alignments that cannot define an attitude end in GIS_ERR_RANGE, not in a made-up one:
 * gyrocompassing with gyros that see no rotation (no second vector), and any alignment in
 * free fall (no specific force to level on). */
static void test_alignment_without_a_second_vector_or_a_force(void)
{
    const double h = 0.01;
    const int cases[][2] = {{GIS_SD_HEADING_GYROCOMPASS, 1}, {GIS_SD_HEADING_GIVEN, 0},
                            {GIS_SD_HEADING_GYROCOMPASS, 0}};
    unsigned j;
    for (j = 0; j < sizeof cases / sizeof cases[0]; ++j) {
        gis_strapdown fe;
        gis_strapdown_config cfg = gis_strapdown_default_config();
        gis_strapdown_nav nav;
        gis_imu_increment inc;
        gis_input in;
        gis_status st = GIS_OK;
        long k;
        int ready = 0;
        memset(&nav, 0, sizeof nav);
        nav.r = (gis_real)RADIUS;
        memset(&inc, 0, sizeof inc);
        inc.dv[2] = (gis_real)(cases[j][1] ? -9.8 * h : 0.0);
        cfg.heading = (gis_sd_heading)cases[j][0];
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
        for (k = 0; k <= 6010 && st == GIS_OK; ++k) {
            inc.t = at(k, h);
            st = gis_strapdown_step(&fe, &inc, &nav, &in, &ready);
        }
        TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, st);
        TEST_ASSERT_EQUAL_INT(0, ready);
    }
}

/* The levelling torque needs a time constant: with level_tau_s = 0 the filter's tilt is not
 * fed back, and the platform rate is the navigation solution's alone (ω1 = −p2/r). */
static void test_no_levelling_without_a_time_constant(void)
{
    const double h = 0.01;
    const gis_real q0[4] = {1, 0, 0, 0};
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav;
    gis_imu_increment inc;
    gis_input in;
    long k;
    int ready = 0;
    memset(&nav, 0, sizeof nav);
    nav.r = (gis_real)RADIUS;
    nav.p[1] = 100.0;
    nav.q[1] = 500.0; /* a tilt of 7.8e-5 rad the levelling would act on */
    nav.has_tilt = 1;
    memset(&inc, 0, sizeof inc);
    cfg.level_tau_s = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q0));
    for (k = 0; k <= 3; ++k) {
        inc.t = at(k, h);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
    }
    TEST_ASSERT_EQUAL_INT(1, ready);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-15, 1e-9), -100.0 / RADIUS, in.w[0]);
}

/* A level coordinated turn: the turn rate (rad/s about down) ramps linearly from 0 at
 * t_turn to rate over ramp_s (ramp_s 0: at rate from t = 0); the bank follows as
 * tan φ = V Ω / g, the heading ψ = ψ0 + ∫Ω. */
typedef struct {
    double rate;   /* rad/s */
    double t_turn; /* s */
    double ramp_s; /* s */
    double fit_k;  /* s², the GNSS velocity's bias per unit of jerk */
} aid_turn;

#define AID_V 55.0   /* m/s */
#define AID_G 9.81   /* m/s² */
#define AID_PSI0 0.3 /* rad */

static double aid_omega(const aid_turn *m, double t, double *omega_dot)
{
    const double u = m->ramp_s > 0.0 ? (t - m->t_turn) / m->ramp_s : 1.0;
    *omega_dot = u > 0.0 && u < 1.0 ? m->rate / m->ramp_s : 0.0;
    return m->rate * (u <= 0.0 ? 0.0 : (u >= 1.0 ? 1.0 : u));
}

static double aid_psi(const aid_turn *m, double t)
{
    const double tau = t - m->t_turn;
    if (m->ramp_s <= 0.0) {
        return AID_PSI0 + m->rate * t;
    }
    if (tau <= 0.0) {
        return AID_PSI0;
    }
    if (tau < m->ramp_s) {
        return AID_PSI0 + 0.5 * m->rate * tau * tau / m->ramp_s;
    }
    return AID_PSI0 + m->rate * (tau - 0.5 * m->ramp_s);
}

/* The body increments of the interval (t − h, t] at its middle. */
static void aid_increments(const aid_turn *m, double t, double h, gis_imu_increment *inc)
{
    double od;
    const double om = aid_omega(m, t - 0.5 * h, &od);
    const double x = AID_V * om / AID_G;
    const double phi = atan(x);
    const double phi_dot = AID_V * od / AID_G / (1.0 + x * x);
    inc->dtheta[0] = (gis_real)(phi_dot * h);
    inc->dtheta[1] = (gis_real)(om * sin(phi) * h);
    inc->dtheta[2] = (gis_real)(om * cos(phi) * h);
    inc->dv[0] = 0.0;
    inc->dv[1] = 0.0;
    inc->dv[2] = (gis_real)(-sqrt(AID_G * AID_G + AID_V * AID_V * om * om) * h);
}

/* The GNSS velocity at t (inertial E N on a platform that does not turn): the true one,
 * V (sin ψ, cos ψ), plus fit_k times its second derivative, the jerk
 * V [Ω̇ (cos ψ, −sin ψ) − Ω² (sin ψ, cos ψ)]. */
static void aid_gnss_velocity(const aid_turn *m, double t, double vh[2])
{
    double od;
    const double om = aid_omega(m, t, &od);
    const double psi = aid_psi(m, t);
    vh[0] = AID_V * sin(psi) + m->fit_k * AID_V * (od * cos(psi) - om * om * sin(psi));
    vh[1] = AID_V * cos(psi) + m->fit_k * AID_V * (-od * sin(psi) - om * om * cos(psi));
}

/* The heading aid (docs/design.md §11c) in that turn, on a platform that does not turn
 * (nav.p = 0 at the equator: ω = 0 and no horizontal field), started at the true attitude
 * with its heading off by eps0, 5 Hz GNSS velocities from 2 s (the jerk's lags settled).
 * The front end gives the body's horizontal force turned by −eps0, so each window's
 * measured heading error is sin of the error left, and the aid's corrections follow the
 * scalar Kalman recursion formed here from the window ends' true velocities:
 * g = P/(P + 2σ²/|Δv|²), applied g sin(ε), ε ← ε − that, P ← (1 − g) P. Fills applied[]
 * with each window's correction and expected[] with the recursion's; returns how many. */
static int aid_in_a_turn(const gis_strapdown_config *cfg, double eps0, const aid_turn *m,
                         double seconds, double applied[16], double expected[16])
{
    const double h = 0.01;
    const long gnss_every = 20;
    double q_true[4], od;
    gis_real q0[4];
    gis_strapdown fe;
    gis_strapdown_nav nav;
    gis_imu_increment inc;
    gis_input in;
    double var = cfg->aid_heading_sigma * cfg->aid_heading_sigma;
    double eps_left = eps0;
    long e_open = 0;
    int n = 0;
    int open = 0;
    long k;
    int i;
    attitude_quat(AID_PSI0 + eps0, 0.0, atan(AID_V * aid_omega(m, 0.0, &od) / AID_G), q_true);
    for (i = 0; i < 4; ++i) {
        q0[i] = (gis_real)q_true[i];
    }
    memset(&nav, 0, sizeof nav);
    nav.r = (gis_real)RADIUS;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q0));
    for (k = 0; k <= (long)(seconds / h); ++k) {
        int ready = 0;
        gis_real got = 0.0;
        inc.t = at(k, h);
        aid_increments(m, (double)k * h, h, &inc);
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &in, &ready));
        if (!ready) {
            continue;
        }
        {
            const long e = (long)floor(((double)in.t.sec + (double)in.t.frac) / h + 0.5);
            double vh[2];
            aid_gnss_velocity(m, (double)e * h, vh);
            in.has_gnss = e % gnss_every == 0 && e >= 200;
            in.has_vh = in.has_gnss;
            in.r = (gis_real)RADIUS;
            in.vh[0] = (gis_real)vh[0];
            in.vh[1] = (gis_real)vh[1];
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_heading_aid(&fe, &in, &got));
            /* a window closes at the first velocity at least its length (to 1e-6 of it, the
             * stated rule; 0.6 s in float is 0.6000000238) after its start */
            if (in.has_vh && open &&
                (double)(e - e_open) * h >= (double)cfg->aid_window_s * (1.0 - 1e-6)) {
                /* the window that closed: its |Δv| from the true velocities at its ends */
                const aid_turn true_m = {m->rate, m->t_turn, m->ramp_s, 0.0};
                double va[2], vb[2];
                aid_gnss_velocity(&true_m, (double)e_open * h, va);
                aid_gnss_velocity(&true_m, (double)e * h, vb);
                {
                    const double dx = vb[0] - va[0], dy = vb[1] - va[1];
                    const double a2 = dx * dx + dy * dy;
                    if (a2 >= GIS_SD_AID_MIN_DV * GIS_SD_AID_MIN_DV && n < 16) {
                        const double r = 2.0 * cfg->aid_vel_sigma * cfg->aid_vel_sigma / a2;
                        const double gain = var / (var + r);
                        expected[n] = gain * sin(eps_left);
                        applied[n] = (double)got;
                        eps_left -= expected[n];
                        var *= 1.0 - gain;
                        ++n;
                    } else {
                        TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)got);
                    }
                }
                open = 0;
            } else {
                TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)got);
            }
            if (in.has_vh && !open) {
                e_open = e;
                open = 1;
            }
        }
    }
    return n;
}

/* Each window's correction is the recursion's to 1e-8 rad in double (measured 2.5e-10:
 * the trapezoid integral of the force turning at 2.4 °/s over a 10 s window is good to
 * 3e-7 m/s of the 23 m/s chord, 1e-8 rad, and better where the errors of successive
 * samples cancel). In float the window's sum of 1 000 increments of 0.023 m/s into 23 m/s
 * rounds by up to 6e-8 of the sum each time: some 1e-5 rad per window (measured 3.4e-6 on
 * the emulated Cortex-M4F), 2e-5 allowed. The heading left after 60 s of turn is what the
 * recursion leaves (1.2e-5 rad of the 1°). A wrong sign of the correction doubles the
 * error at the first window. */
static void test_heading_aid_removes_a_heading_error_in_a_turn(void)
{
    const gis_strapdown_config cfg = gis_strapdown_default_config();
    const double eps0 = 1.0 * PI / 180.0;
    const double tol = TC_TOL(1e-8, 2e-5);
    double applied[16], expected[16], total = 0.0, left;
    int n, i;
    {
        const aid_turn m = {2.4 * PI / 180.0, 0.0, 0.0, 0.0};
        n = aid_in_a_turn(&cfg, eps0, &m, 60.0, applied, expected);
    }
    TEST_ASSERT_TRUE(n >= 5);
    for (i = 0; i < n; ++i) {
        TEST_ASSERT_DOUBLE_WITHIN(tol, expected[i], applied[i]);
        total += applied[i];
    }
    left = eps0 - total;
    {
        double worst = 0.0;
        for (i = 0; i < n; ++i) {
            worst = fabs(applied[i] - expected[i]) > worst ? fabs(applied[i] - expected[i]) : worst;
        }
        printf("heading aid in a turn: %d windows, worst %.3g rad from the recursion, %.3g rad "
               "of the %.4g left\n", n, worst, left, eps0);
    }
    TEST_ASSERT_TRUE_MESSAGE(fabs(left) < 1e-4 * TC_TOL(1.0, 3.0), "the heading error left");
    TEST_ASSERT_TRUE(fabs(applied[0]) > 0.99 * sin(eps0));
}

/* Straight and level: the force has no horizontal part, every window integrates less than
 * GIS_SD_AID_MIN_DV and nothing is applied (exactly 0); with the aid off (window 0)
 * nothing is applied in the turn either. */
static void test_heading_aid_does_nothing_straight_or_off(void)
{
    gis_strapdown_config cfg = gis_strapdown_default_config();
    double applied[16], expected[16];
    const aid_turn straight = {0.0, 0.0, 0.0, 0.0};
    const aid_turn turn = {2.4 * PI / 180.0, 0.0, 0.0, 0.0};
    TEST_ASSERT_EQUAL_INT(0, aid_in_a_turn(&cfg, 0.0175, &straight, 60.0, applied, expected));
    cfg.aid_window_s = 0.0;
    TEST_ASSERT_EQUAL_INT(0, aid_in_a_turn(&cfg, 0.0175, &turn, 60.0, applied, expected));
}

/* A GNSS velocity fitted to positions over ±1 s at 5 Hz carries 0.119 s² times the jerk
 * (gnss_feed_fit_jerk_s2). A window from straight flight into a turn of 3.6 °/s entered
 * over 2 s ends with the jerk −V Ω² v̂ = 0.22 m/s³ across its Δv of 17 m/s: 0.026 m/s of
 * velocity, some 1.5e-3 rad of heading error in that window (measured without the
 * correction: −1.2e-3 and +0.9e-3 in the first two; the shipped pattern's first window
 * lost 1.4e-3 to it). Told aid_fit_s2, the aid takes it out through its jerk estimate,
 * whose two 0.25 s lags turn it by 2Ωτ = 0.03 rad: 4e-5 rad allowed (measured 2e-6 and
 * 6e-6), which the uncorrected bias fails by 30×. */
static void test_heading_aid_takes_out_the_fit_s_jerk_bias(void)
{
    gis_strapdown_config cfg = gis_strapdown_default_config();
    const aid_turn m = {3.6 * PI / 180.0, 5.0, 2.0, 0.119};
    double applied[16], expected[16];
    int n;
    cfg.aid_fit_s2 = m.fit_k;
    n = aid_in_a_turn(&cfg, 0.0175, &m, 30.0, applied, expected);
    TEST_ASSERT_TRUE(n >= 2);
    printf("heading aid with the fit's jerk bias: windows %.3g, %.3g rad from the recursion\n",
           applied[0] - expected[0], applied[1] - expected[1]);
    TEST_ASSERT_DOUBLE_WITHIN(4e-5, expected[0], applied[0]);
    TEST_ASSERT_DOUBLE_WITHIN(4e-5, expected[1], applied[1]);
}

/* Short windows (0.6 s: three 5 Hz velocities) follow one another at every correction, so
 * the jerk estimate's lags must turn with the frame: a correction ε turns the force by ε,
 * and lags turned the wrong way would see a step of 2ε |F| as a jerk at the next window's
 * end (measured: windows 1.1e-3 rad from the recursion). Turned with the frame, each window
 * is the recursion's to 2e-4 rad (measured 1.4e-5; the lags' phase error, 2Ωτ of the
 * turning jerk, is some 1e-4 at most). */
static void test_heading_aid_lags_turn_with_the_frame(void)
{
    gis_strapdown_config cfg = gis_strapdown_default_config();
    const aid_turn m = {2.4 * PI / 180.0, 0.0, 0.0, 0.119};
    double applied[16], expected[16], worst = 0.0;
    int n, i;
    cfg.aid_fit_s2 = m.fit_k;
    cfg.aid_window_s = 0.6;
    n = aid_in_a_turn(&cfg, 0.0175, &m, 6.0, applied, expected);
    TEST_ASSERT_TRUE(n >= 5);
    for (i = 0; i < n; ++i) {
        worst = fabs(applied[i] - expected[i]) > worst ? fabs(applied[i] - expected[i]) : worst;
    }
    printf("heading aid in 0.6 s windows: %d windows, worst %.3g rad from the recursion\n", n,
           worst);
    TEST_ASSERT_TRUE(worst < 2e-4);
}

/* A heading error far beyond the stated σ after alignment (20° against 3°: 6.7 σ) is taken
 * for a velocity fault and refused by the gate; stated as 10° (2 σ) it is corrected. */
static void test_heading_aid_gate(void)
{
    gis_strapdown_config cfg = gis_strapdown_default_config();
    double applied[16], expected[16];
    const double eps0 = 20.0 * PI / 180.0;
    const aid_turn m = {2.4 * PI / 180.0, 0.0, 0.0, 0.0};
    int n = aid_in_a_turn(&cfg, eps0, &m, 30.0, applied, expected);
    TEST_ASSERT_TRUE(n >= 2);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, applied[0]);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, applied[1]);
    cfg.aid_heading_sigma = 10.0 * PI / 180.0;
    n = aid_in_a_turn(&cfg, eps0, &m, 30.0, applied, expected);
    TEST_ASSERT_TRUE(n >= 2);
    TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-6, 1e-5), expected[0], applied[0]);
}

/* The aid's refusals: null arguments, a non-finite force or velocity, an epoch not after
 * the last, a configuration out of range. */
static void test_heading_aid_refusals(void)
{
    const gis_real q0[4] = {1, 0, 0, 0};
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown fe;
    gis_input in;
    gis_real got = 1.0;
    memset(&in, 0, sizeof in);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_heading_aid(NULL, &in, &got));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NULL, gis_strapdown_heading_aid(&fe, NULL, &got));
    /* aligning: nothing to do */
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_heading_aid(&fe, &in, &got));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)got);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q0));
    in.t = at(10, 0.01);
    in.f[0] = (gis_real)NAN;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_heading_aid(&fe, &in, NULL));
    in.f[0] = 0.0;
    in.has_gnss = 1;
    in.has_vh = 1;
    in.r = (gis_real)RADIUS;
    in.vh[1] = (gis_real)INFINITY;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_NONFINITE, gis_strapdown_heading_aid(&fe, &in, NULL));
    in.vh[1] = 0.0;
    in.r = 1.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_heading_aid(&fe, &in, NULL));
    in.r = (gis_real)RADIUS;
    in.lat = 1.6; /* beyond 89.5° */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_heading_aid(&fe, &in, NULL));
    in.lat = 0.0;
    in.vh[0] = (gis_real)(1.5 * GIS_MAX_VH);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_heading_aid(&fe, &in, NULL));
    in.vh[0] = 0.0;
    in.rdot = (gis_real)(1.5 * GIS_MAX_RDOT);
    TEST_ASSERT_EQUAL_INT(GIS_ERR_RANGE, gis_strapdown_heading_aid(&fe, &in, NULL));
    in.rdot = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_heading_aid(&fe, &in, NULL));
    TEST_ASSERT_EQUAL_INT(GIS_ERR_TIME, gis_strapdown_heading_aid(&fe, &in, NULL));
    in.t = at(10 + (long)(100.0 * (GIS_DT_MAX_S + 1.0)), 0.01); /* a step beyond dt_max */
    TEST_ASSERT_EQUAL_INT(GIS_ERR_TIME, gis_strapdown_heading_aid(&fe, &in, NULL));
    cfg.aid_window_s = 601.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg.aid_window_s = -1.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.aid_vel_sigma = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.aid_heading_sigma = 0.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg.aid_heading_sigma = 1.5;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.aid_vel_sigma = (gis_real)INFINITY;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg = gis_strapdown_default_config();
    cfg.aid_fit_s2 = -1.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
    cfg.aid_fit_s2 = 200.0;
    TEST_ASSERT_EQUAL_INT(GIS_ERR_CONFIG, gis_strapdown_init(&fe, &cfg));
}

/* A window left open through a GNSS outage longer than GIS_SD_MAX_AID_WINDOW_S is dropped
 * (its integral has drifted): the next velocity opens a new one and nothing is applied. */
static void test_heading_aid_drops_a_window_through_an_outage(void)
{
    const gis_real q0[4] = {1, 0, 0, 0};
    const gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown fe;
    gis_input in;
    gis_real got = 1.0;
    long k;
    memset(&in, 0, sizeof in);
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_set_attitude(&fe, q0));
    in.r = (gis_real)RADIUS;
    in.f[0] = 3.0; /* a horizontal force the GNSS velocity will not follow */
    for (k = 0; k <= 700; ++k) {
        in.t = at(k, 1.0);
        in.has_gnss = k == 0 || k == 700;
        in.has_vh = in.has_gnss;
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_heading_aid(&fe, &in, &got));
        TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)got);
        if (k == 1) {
            TEST_ASSERT_EQUAL_INT(1, fe.aid_open);
        }
        if (k == 650) {
            TEST_ASSERT_EQUAL_INT(0, fe.aid_open); /* dropped at 600 s */
        }
    }
    TEST_ASSERT_EQUAL_INT(1, fe.aid_open); /* the velocity at 700 s opened a new one */
    TEST_ASSERT_EQUAL_INT(0, (int)fe.aid_used);
}

/* The numpy reference on its fixtures, epoch by epoch: the same epochs given out; f, ω and
 * the attitude within 1e-9 of each quantity's scale in double (|F| for the three force
 * components, |ω| for the rates, 1 for the quaternion; measured 9e-18 of |F|). In float (24
 * bits) the epoch's time keeps its fraction to 6e-8 s, so the interval of 0.01 s that
 * divides Δv is off by up to 6e-6 of itself, and so is F: 1e-5 of |F| allowed (2e-6
 * measured at rest, 2e-6 to 6e-6 in flight); the rate, formed once from p/r, 1e-6 of |ω|;
 * the quaternion integrates 2 000 samples of rounding: 2e-5. */
static void run_fixture(const char *name)
{
    char path[160];
    tfx_csv in;
    tfx_csv ref;
    gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    const double tol_f = TC_TOL(1e-9, 1e-5);
    const double tol_w = TC_TOL(1e-9, 1e-6);
    const double tol_q = TC_TOL(1e-9, 2e-5);
    const double tol_aid = TC_TOL(1e-11, 2e-5); /* rad, of corrections up to 1.8e-2 */
    int c_in[16];
    int c_ref[11];
    static const char *const in_names[16] = {"t", "dthx", "dthy", "dthz", "dvx", "dvy", "dvz",
                                             "p1", "p2", "p3", "q1", "q2", "r", "lat",
                                             "heading", "has_tilt"};
    static const char *const ref_names[11] = {"t", "f1", "f2", "f3", "w1", "w2", "w3",
                                              "qw", "qx", "qy", "qz"};
    long outputs = 0;
    double worst = 0.0;
    double prev_gnss[6] = {0, 0, 0, 0, 0, 0}; /* the last row's vh1 vh2 has_vh r lat p3 */
    double aid_sum = 0.0;
    int c_aid[4];
    int i;
    snprintf(path, sizeof path, "tests/fixtures/%s.imu.csv", name);
    TEST_ASSERT_EQUAL_INT_MESSAGE(0, tfx_open(&in, path), path);
    snprintf(path, sizeof path, "tests/fixtures/%s.ref.csv", name);
    TEST_ASSERT_EQUAL_INT_MESSAGE(0, tfx_open(&ref, path), path);
    for (i = 0; i < 16; ++i) {
        c_in[i] = tfx_col(&in, in_names[i]);
        TEST_ASSERT_TRUE_MESSAGE(c_in[i] >= 0, in_names[i]);
    }
    for (i = 0; i < 11; ++i) {
        c_ref[i] = tfx_col(&ref, ref_names[i]);
        TEST_ASSERT_TRUE_MESSAGE(c_ref[i] >= 0, ref_names[i]);
    }
    /* the turn fixture's GNSS velocity and the heading aid's corrections */
    c_aid[0] = tfx_col(&in, "vh1");
    c_aid[1] = tfx_col(&in, "vh2");
    c_aid[2] = tfx_col(&in, "has_vh");
    c_aid[3] = tfx_col(&ref, "aid");
    /* the configuration of the fixture's header (tools/gistools/strapdown_fixtures.py) */
    if (strcmp(name, "strapdown_flight") == 0 || strcmp(name, "strapdown_turn") == 0) {
        cfg.align_s = 5.0;
        cfg.heading = GIS_SD_HEADING_GIVEN;
    } else {
        cfg.align_s = 6.0;
        cfg.heading = GIS_SD_HEADING_GYROCOMPASS;
    }
    cfg.level_tau_s = 300.0;
    if (strcmp(name, "strapdown_turn") == 0) {
        cfg.aid_fit_s2 = 0.119; /* its header's: a ±1 s fit of 5 Hz positions */
    }
    TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_init(&fe, &cfg));
    while (tfx_next(&in) == 1) {
        gis_imu_increment inc;
        gis_strapdown_nav nav;
        gis_input out;
        gis_real q[4];
        int ready = 0;
        inc.t = tc_time(in.v[c_in[0]]);
        for (i = 0; i < 3; ++i) {
            inc.dtheta[i] = (gis_real)in.v[c_in[1 + i]];
            inc.dv[i] = (gis_real)in.v[c_in[4 + i]];
            nav.p[i] = (gis_real)in.v[c_in[7 + i]];
        }
        nav.q[0] = (gis_real)in.v[c_in[10]];
        nav.q[1] = (gis_real)in.v[c_in[11]];
        nav.r = (gis_real)in.v[c_in[12]];
        nav.lat = (gis_real)in.v[c_in[13]];
        nav.heading = (gis_real)in.v[c_in[14]];
        nav.has_tilt = in.v[c_in[15]] != 0.0;
        TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_step(&fe, &inc, &nav, &out, &ready));
        if (!ready) {
            continue;
        }
        TEST_ASSERT_EQUAL_INT_MESSAGE(1, tfx_next(&ref), "the reference has fewer epochs");
        ++outputs;
        TEST_ASSERT_DOUBLE_WITHIN(1e-6, ref.v[c_ref[0]],
                                  (double)out.t.sec + (double)out.t.frac);
        {
            const double fn = sqrt(ref.v[c_ref[1]] * ref.v[c_ref[1]] +
                                   ref.v[c_ref[2]] * ref.v[c_ref[2]] +
                                   ref.v[c_ref[3]] * ref.v[c_ref[3]]);
            const double wn = sqrt(ref.v[c_ref[4]] * ref.v[c_ref[4]] +
                                   ref.v[c_ref[5]] * ref.v[c_ref[5]] +
                                   ref.v[c_ref[6]] * ref.v[c_ref[6]]);
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_attitude(&fe, q));
            for (i = 0; i < 3; ++i) {
                const double ef = fabs((double)out.f[i] - ref.v[c_ref[1 + i]]) / fn;
                const double ew = fabs((double)out.w[i] - ref.v[c_ref[4 + i]]) / wn;
                worst = ef > worst ? ef : worst;
                TEST_ASSERT_DOUBLE_WITHIN(tol_f * fn, ref.v[c_ref[1 + i]], out.f[i]);
                TEST_ASSERT_DOUBLE_WITHIN(tol_w * wn, ref.v[c_ref[4 + i]], out.w[i]);
                (void)ew;
            }
            for (i = 0; i < 4; ++i) {
                TEST_ASSERT_DOUBLE_WITHIN(tol_q, ref.v[c_ref[7 + i]], q[i]);
            }
        }
        if (c_aid[3] >= 0) {
            /* the epoch given out is the previous row's: its GNSS into the filter's input */
            gis_real got = 0.0;
            out.has_gnss = prev_gnss[2] != 0.0;
            out.has_vh = out.has_gnss;
            out.vh[0] = (gis_real)prev_gnss[0];
            out.vh[1] = (gis_real)prev_gnss[1];
            out.r = (gis_real)prev_gnss[3];
            out.lat = (gis_real)prev_gnss[4];
            out.rdot = (gis_real)prev_gnss[5];
            TEST_ASSERT_EQUAL_INT(GIS_OK, gis_strapdown_heading_aid(&fe, &out, &got));
            TEST_ASSERT_DOUBLE_WITHIN(tol_aid, ref.v[c_aid[3]], got);
            aid_sum += (double)got;
        }
        if (c_aid[2] >= 0) {
            prev_gnss[0] = in.v[c_aid[0]];
            prev_gnss[1] = in.v[c_aid[1]];
            prev_gnss[2] = in.v[c_aid[2]];
            prev_gnss[3] = in.v[c_in[12]];
            prev_gnss[4] = in.v[c_in[13]];
            prev_gnss[5] = in.v[c_in[9]];
        }
    }
    TEST_ASSERT_EQUAL_INT_MESSAGE(0, tfx_next(&ref), "the reference has more epochs");
    TEST_ASSERT_TRUE(outputs > 500);
    TEST_ASSERT_TRUE(c_aid[3] < 0 || aid_sum > 0.01); /* the aid did act (1° given) */
    tfx_close(&in);
    tfx_close(&ref);
    printf("%s: %ld epochs, worst force difference %.3g of |F|\n", name, outputs, worst);
}

static void test_the_numpy_reference_in_flight(void)
{
    run_fixture("strapdown_flight");
}

static void test_the_numpy_reference_gyrocompassing(void)
{
    run_fixture("strapdown_static");
}

static void test_the_numpy_reference_heading_aid_in_a_turn(void)
{
    run_fixture("strapdown_turn");
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_static_hour_stays_level);
    RUN_TEST(test_gyrocompass_alignment_finds_the_attitude);
    RUN_TEST(test_given_heading_alignment_finds_the_attitude);
    RUN_TEST(test_coning_drift_within_the_algorithm_error);
    RUN_TEST(test_spinning_body_gives_the_constant_force);
    RUN_TEST(test_levelling_torque_removes_a_tilt_with_its_time_constant);
    RUN_TEST(test_the_lever_arm_in_platform_axes);
    RUN_TEST(test_refusals_leave_the_front_end_unchanged);
    RUN_TEST(test_alignment_at_any_attitude);
    RUN_TEST(test_alignment_with_the_x_axis_vertical_is_refused);
    RUN_TEST(test_alignment_without_any_rotation);
    RUN_TEST(test_a_large_increment_turns_the_attitude_by_its_angle);
    RUN_TEST(test_nav_from_a_filter_output);
    RUN_TEST(test_null_and_non_finite_arguments);
    RUN_TEST(test_alignment_without_a_second_vector_or_a_force);
    RUN_TEST(test_no_levelling_without_a_time_constant);
    RUN_TEST(test_heading_aid_removes_a_heading_error_in_a_turn);
    RUN_TEST(test_heading_aid_does_nothing_straight_or_off);
    RUN_TEST(test_heading_aid_takes_out_the_fit_s_jerk_bias);
    RUN_TEST(test_heading_aid_lags_turn_with_the_frame);
    RUN_TEST(test_heading_aid_gate);
    RUN_TEST(test_heading_aid_refusals);
    RUN_TEST(test_heading_aid_drops_a_window_through_an_outage);
    RUN_TEST(test_the_numpy_reference_in_flight);
    RUN_TEST(test_the_numpy_reference_gyrocompassing);
    RUN_TEST(test_the_numpy_reference_heading_aid_in_a_turn);
    return UNITY_END();
}
