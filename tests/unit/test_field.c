/* Normal field (docs/design.md §4) against finite differences of its own potential and of
 * the platform field, and against the value docs/design.md §4 quotes. */
#include <math.h>

#include "gis/gis_field.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static const double radii[] = {6.36e6, 6379137.0, 6.39e6, 6.5e6};
static const double lats_deg[] = {-80.0, -30.0, 0.0, 20.0, 45.0, 60.0, 89.0};

static void test_field_equals_gradient_of_potential(void)
{
    size_t i;
    size_t j;
    for (i = 0; i < sizeof radii / sizeof radii[0]; ++i) {
        for (j = 0; j < sizeof lats_deg / sizeof lats_deg[0]; ++j) {
            const double r = radii[i];
            const double lat = lats_deg[j] * 3.14159265358979323846 / 180.0;
            /* central differences: h_r = 2 m, h_φ = 2e-7 rad (1.3 m); truncation ~1e-12
             * m/s², rounding ~eps·U/h ≈ 1e-8 m/s²: tolerance 5e-8 m/s² */
            const double hr = 2.0;
            const double hp = 2e-7;
            const double dudr = (gis_field_potential(r + hr, sin(lat)) -
                                 gis_field_potential(r - hr, sin(lat))) / (2.0 * hr);
            const double dudp = (gis_field_potential(r, sin(lat + hp)) -
                                 gis_field_potential(r, sin(lat - hp))) / (2.0 * hp * r);
            double up;
            double north;
            gis_field_spherical(r, sin(lat), cos(lat), &up, &north);
            TEST_ASSERT_DOUBLE_WITHIN(5e-8, dudr, up);
            TEST_ASSERT_DOUBLE_WITHIN(5e-8, dudp, north);
        }
    }
}

static void test_north_component_at_45_degrees_is_as_design_states(void)
{
    double up;
    double north;
    const double lat = 45.0 * 3.14159265358979323846 / 180.0;
    gis_field_spherical(6379137.0, sin(lat), cos(lat), &up, &north);
    /* docs/design.md §4: about −0.0159 m/s² */
    TEST_ASSERT_DOUBLE_WITHIN(1e-4, -0.0159, north);
    TEST_ASSERT_DOUBLE_WITHIN(0.05, -9.80, up);
}

static void test_platform_field_on_the_radius_matches_spherical(void)
{
    const double lat = 0.7;
    const double q[3] = {0.0, 0.0, 6.38e6};
    double g[3];
    double up;
    double north;
    gis_field_platform(q, sin(lat), cos(lat), g, 0);
    gis_field_spherical(q[2], sin(lat), cos(lat), &up, &north);
    TEST_ASSERT_DOUBLE_WITHIN(1e-14, 0.0, g[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12 * fabs(north), north, g[1]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12 * fabs(up), up, g[2]);
}

static void test_gradient_matches_finite_differences_of_the_field(void)
{
    const double lat = 0.9;
    const double q0[3] = {120.0, -340.0, 6.381e6};
    double gam[3][3];
    double g[3];
    int i;
    int j;
    gis_field_platform(q0, sin(lat), cos(lat), g, gam);
    for (j = 0; j < 3; ++j) {
        double qp[3] = {q0[0], q0[1], q0[2]};
        double qm[3] = {q0[0], q0[1], q0[2]};
        double gp[3];
        double gmn[3];
        /* h = 1 m: truncation ~ μ/r⁵ h² ≈ 4e-20, rounding ~ eps·10/h ≈ 2e-15 1/s²;
         * Γ entries are ~3e-6: tolerance 1e-13 1/s² (3e-8 relative) */
        qp[j] += 1.0;
        qm[j] -= 1.0;
        gis_field_platform(qp, sin(lat), cos(lat), gp, 0);
        gis_field_platform(qm, sin(lat), cos(lat), gmn, 0);
        for (i = 0; i < 3; ++i) {
            TEST_ASSERT_DOUBLE_WITHIN(1e-13, (gp[i] - gmn[i]) / 2.0, gam[i][j]);
        }
    }
    /* central term: Γ33 ≈ 2μ/r³ (docs/design.md §3) to the J2 share (~1e-3 relative) */
    TEST_ASSERT_DOUBLE_WITHIN(5e-3 * gam[2][2], 2.0 * GIS_WGS84_GM / pow(q0[2], 3.0), gam[2][2]);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_field_equals_gradient_of_potential);
    RUN_TEST(test_north_component_at_45_degrees_is_as_design_states);
    RUN_TEST(test_platform_field_on_the_radius_matches_spherical);
    RUN_TEST(test_gradient_matches_finite_differences_of_the_field);
    return UNITY_END();
}
