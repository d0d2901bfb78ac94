/* The D'Alembert residual (docs/design.md §3, eq. 2) vanishes on exact kinematics, and its
 * linearisation H matches central differences of the residual itself. */
#include <math.h>

#include "gis_dalembert.h"
#include "gis/gis_field.h"
#include "tcommon.h"
#include "tflight.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

/* Residual with the normal field evaluated at q (the firmware's G3) and true F3. */
static double residual_at(const tflight_state *s, const double q[3], const double p[2],
                          double g3_shift, double f3_shift)
{
    gis_dalembert_in in;
    gis_real g[3];
    gis_real qr[3];
    gis_real pr[2];
    gis_real wr[3];
    gis_real dwr[3];
    tc_real_vec(q, 3, qr);
    tc_real_vec(p, 2, pr);
    tc_real_vec(s->w, 3, wr);
    tc_real_vec(s->dw, 3, dwr);
    gis_field_platform(qr, (gis_real)sin(s->lat), (gis_real)cos(s->lat), g, 0);
    in.q = qr;
    in.p = pr;
    in.w = wr;
    in.dw = dwr;
    in.rddot = (gis_real)s->rddot;
    in.f3 = (gis_real)(s->f[2] + f3_shift);
    in.g3 = g[2] + (gis_real)g3_shift;
    return gis_dalembert_residual(&in);
}

static void check_vanishes(const tflight *fl)
{
    double t;
    for (t = 0.0; t <= 3600.0; t += 7.3) {
        tflight_state s;
        tflight_eval(fl, t, &s);
        /* |z| < 1e-9 m/s² (acceptance of eq. 2 on exact values): the terms are ~10 m/s², so
         * this is ~1e-10 relative; in float the inputs alone are rounded by 6e-8 relative:
         * r (6.4e6 m) by 0.4 m, times ω² ~ 1e-8/s², and G3 (9.8 m/s²) by 6e-7 m/s², so
         * 3e-6 m/s² */
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-9, 3e-6), 0.0, residual_at(&s, s.q, s.p, 0.0, 0.0));
    }
}

static void test_residual_vanishes_on_the_paper_flight(void)
{
    tflight fl;
    tflight_paper(&fl);
    check_vanishes(&fl);
}

static void test_residual_vanishes_on_a_north_east_flight_at_60_degrees(void)
{
    tflight fl;
    tflight_paper(&fl);
    fl.lat0 = 60.0 * 3.14159265358979323846 / 180.0;
    fl.heading = 0.6;
    fl.speed = 90.0;
    check_vanishes(&fl);
}

static void test_h_row_matches_central_differences_of_the_residual(void)
{
    tflight fl;
    tflight_state s;
    gis_real gam[3][3];
    gis_real g[3];
    gis_real h[GIS_NX];
    gis_real qr[3];
    gis_real w[3];
    gis_real dw[3];
    /* a linearisation point off the radius, as a real INS is */
    double q[3];
    double p[2];
    /* perturbation of each state, its index, and an absolute rounding allowance: the
     * residual sums ~10 m/s² terms, so differences carry ~1e-15 m/s² of rounding */
    const double step[6] = {10.0, 10.0, 0.01, 0.01, 1e-5, 1e-5};
    const int index[6] = {GIS_DQ1, GIS_DQ2, GIS_DP1, GIS_DP2, GIS_G3, GIS_F3};
    int k;
    tflight_paper(&fl);
    fl.heading = 0.6;
    fl.lat0 = 0.9;
    tflight_eval(&fl, 1234.5, &s);
    q[0] = 40.0;
    q[1] = -25.0;
    q[2] = s.r;
    p[0] = s.p[0] + 0.02;
    p[1] = s.p[1] - 0.01;
    tc_real_vec(q, 3, qr);
    tc_real_vec(s.w, 3, w);
    tc_real_vec(s.dw, 3, dw);
    gis_field_platform(qr, (gis_real)sin(s.lat), (gis_real)cos(s.lat), g, gam);
    gis_dalembert_h_row(w, dw, gam[2], h);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, h[GIS_DQ3]);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, h[GIS_DP3]);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, h[GIS_G1]);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, h[GIS_G2]);
    for (k = 0; k < 6; ++k) {
        double qp[3] = {q[0], q[1], q[2]};
        double qm[3] = {q[0], q[1], q[2]};
        double pp[2] = {p[0], p[1]};
        double pm[2] = {p[0], p[1]};
        double gp = 0.0;
        double gm = 0.0;
        double fp = 0.0;
        double fm = 0.0;
        double dz;
        const double hd = h[index[k]] * step[k];
        switch (index[k]) {
        case GIS_DQ1: qp[0] += step[k]; qm[0] -= step[k]; break;
        case GIS_DQ2: qp[1] += step[k]; qm[1] -= step[k]; break;
        case GIS_DP1: pp[0] += step[k]; pm[0] -= step[k]; break;
        case GIS_DP2: pp[1] += step[k]; pm[1] -= step[k]; break;
        /* computed = true + error: a true anomaly g3 the normal field lacks is a computed
         * G3 short by g3; an accelerometer error f3 adds to F3 */
        case GIS_G3: gp = -step[k]; gm = step[k]; break;
        default: fp = step[k]; fm = -step[k]; break;
        }
        dz = 0.5 * (residual_at(&s, qp, pp, gp, fp) - residual_at(&s, qm, pm, gm, fm));
        /* float: the residual's ~10 m/s² terms round to 1e-6 m/s², which a difference over
         * these steps resolves to 10 % at best; its smallest entries (ω terms ~1e-8/s² times
         * 10 m) are then below that rounding, so the allowance is absolute */
        TEST_ASSERT_DOUBLE_WITHIN(TC_TOL(1e-4 * fabs(hd) + 2e-15, 0.1 * fabs(hd) + 4e-6), hd,
                                  dz);
    }
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_residual_vanishes_on_the_paper_flight);
    RUN_TEST(test_residual_vanishes_on_a_north_east_flight_at_60_degrees);
    RUN_TEST(test_h_row_matches_central_differences_of_the_residual);
    return UNITY_END();
}
