/* The Kalman core against hand-derived results on small problems. */
#include <math.h>
#include <string.h>

#include "gis_kalman.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

/* Set by the _six_states runs: the same problems inside the 2D scheme's six active states
 * (0 1 3 4 8 9), whose size the core lays out separately (inlined with a constant n). */
static int six_states;

/* Only states 0 and 8 (δq1 and g3 slots) coupled: a 2-state problem inside the layout;
 * with six_states, four more active states of variance 1, uncoupled, which it leaves
 * untouched. */
static void two_state(gis_kf *kf, double p00, double p01, double p11)
{
    static const int extra[4] = {1, 3, 4, 9};
    int i;
    memset(kf, 0, sizeof *kf);
    kf->active[0] = 1;
    kf->active[8] = 1;
    for (i = 0; i < 4 && six_states; ++i) {
        kf->active[extra[i]] = 1;
        kf->p[extra[i]][extra[i]] = 1.0;
    }
    kf->p[0][0] = p00;
    kf->p[0][8] = p01;
    kf->p[8][0] = p01;
    kf->p[8][8] = p11;
    kf->x[0] = 1.0;
    kf->x[8] = -2.0;
    gis_kf_activate(kf);
}

static void test_predict_is_phi_p_phi_transposed_plus_q(void)
{
    gis_kf kf;
    static gis_matrix phi;
    static gis_matrix q;
    static gis_matrix work;
    int i;
    two_state(&kf, 4.0, 1.0, 9.0);
    memset(&phi, 0, sizeof phi);
    memset(&q, 0, sizeof q);
    for (i = 0; i < GIS_NX; ++i) {
        phi.m[i][i] = 1.0;
    }
    phi.m[0][8] = 0.5; /* x0 += 0.5 x8 */
    q.m[0][0] = 0.25;
    q.m[8][8] = 0.5;
    kf.x[3] = 7.0; /* an inhibited state keeps its value */
    gis_kf_predict(&kf, &phi, &q, &work);
    /* by hand: P' = [[4 + 2·0.5·1 + 0.25·9 + 0.25, 1 + 0.5·9], [.., 9 + 0.5]] */
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 4.0 + 1.0 + 2.25 + 0.25, kf.p[0][0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1.0 + 4.5, kf.p[0][8]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1.0 + 4.5, kf.p[8][0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 9.5, kf.p[8][8]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1.0 - 1.0, kf.x[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 7.0, kf.x[3]);
    TEST_ASSERT_DOUBLE_WITHIN(0.0, 0.0, kf.p[3][3]);
}

static void test_scalar_update_matches_the_textbook_formulas(void)
{
    gis_kf kf;
    gis_kf_update_result res;
    gis_real h[GIS_NX] = {0};
    /* h = [1 on state 0, 1 on state 8], R = 1: S = 4 + 9 + 2 + 1 = 16,
     * u = P hᵀ = [5, 10], K = u/S, x' = x + K (z − h x), P' = P − u uᵀ/S */
    const double z = 3.0;
    const double y = z - (1.0 - 2.0);
    h[0] = 1.0;
    h[8] = 1.0;
    two_state(&kf, 4.0, 1.0, 9.0);
    gis_kf_update_scalar(&kf, h, z, 1.0, 0.0, 0, &res, NULL);
    TEST_ASSERT_EQUAL_INT(GIS_KF_ACCEPTED, res.outcome);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 16.0, res.s);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, y, res.innovation);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, y * y / 16.0, res.nis);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1.0 + 5.0 / 16.0 * y, kf.x[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, -2.0 + 10.0 / 16.0 * y, kf.x[8]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 4.0 - 25.0 / 16.0, kf.p[0][0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1.0 - 50.0 / 16.0, kf.p[0][8]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 9.0 - 100.0 / 16.0, kf.p[8][8]);
    TEST_ASSERT_EQUAL_DOUBLE(kf.p[0][8], kf.p[8][0]);
}

static void test_gate_rejects_beyond_five_sigma_and_accepts_within(void)
{
    gis_kf kf;
    gis_kf before;
    gis_kf_update_result res;
    gis_real h[GIS_NX] = {0};
    h[8] = 1.0;
    two_state(&kf, 4.0, 0.0, 3.0); /* S = 3 + 1 = 4, σ = 2 */
    before = kf;
    gis_kf_update_scalar(&kf, h, -2.0 + 10.2, 1.0, 5.0, 0, &res, NULL); /* 5.1 σ */
    TEST_ASSERT_EQUAL_INT(GIS_KF_GATED, res.outcome);
    TEST_ASSERT_EQUAL_MEMORY(&before, &kf, sizeof kf);
    gis_kf_update_scalar(&kf, h, -2.0 + 9.8, 1.0, 5.0, 0, &res, NULL); /* 4.9 σ */
    TEST_ASSERT_EQUAL_INT(GIS_KF_ACCEPTED, res.outcome);
    kf = before;
    gis_kf_update_scalar(&kf, h, -2.0 + 10.2, 1.0, 5.0, 1, &res, NULL); /* forced */
    TEST_ASSERT_EQUAL_INT(GIS_KF_ACCEPTED, res.outcome);
}

static void test_update_that_would_make_a_variance_negative_is_refused(void)
{
    gis_kf kf;
    gis_kf before;
    gis_kf_update_result res;
    gis_real h[GIS_NX] = {0};
    /* not positive definite: |p01| > sqrt(p00 p11), so P00 − u0²/S < 0 */
    two_state(&kf, 1.0, 3.0, 1.0);
    h[8] = 1.0;
    before = kf;
    gis_kf_update_scalar(&kf, h, 0.0, 0.1, 0.0, 0, &res, NULL);
    TEST_ASSERT_EQUAL_INT(GIS_KF_REFUSED, res.outcome);
    TEST_ASSERT_EQUAL_MEMORY(&before, &kf, sizeof kf);
}

static void test_condition_floors_and_caps_keeping_correlation_and_symmetry(void)
{
    gis_kf kf;
    gis_real floor_v[GIS_NX];
    gis_real cap_v[GIS_NX];
    int i;
    gis_real scale[GIS_NX];
    for (i = 0; i < GIS_NX; ++i) {
        floor_v[i] = 0.5;
        cap_v[i] = 100.0;
        scale[i] = 7.0; /* not a factor: left alone but where a variance is capped */
    }
    two_state(&kf, 400.0, 10.0, 0.1);
    /* one variance capped (state 0, first in the compact order), one floored (state 8) */
    TEST_ASSERT_EQUAL_INT(1, gis_kf_condition(&kf, floor_v, cap_v, scale));
    TEST_ASSERT_EQUAL_DOUBLE(kf.p[0][8], kf.p[8][0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 100.0, kf.p[0][0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 0.5, kf.p[8][8]);
    /* row 0 scaled by sqrt(100/400) = 0.5: 10 → 5; the factor reported for it alone */
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 5.0, kf.p[0][8]);
    TEST_ASSERT_EQUAL_DOUBLE(0.5, scale[0]);
    for (i = 1; i < GIS_NX; ++i) {
        TEST_ASSERT_EQUAL_DOUBLE(7.0, scale[i]);
    }
    /* within the bounds now: nothing capped, nothing reported */
    TEST_ASSERT_EQUAL_INT(0, gis_kf_condition(&kf, floor_v, cap_v, scale));
    TEST_ASSERT_EQUAL_DOUBLE(0.5, scale[0]);
}

/* Every writer of P mirrors: after predict, update and condition on a full random-ish
 * problem P is bitwise symmetric (condition no longer repairs asymmetry). */
static void test_predict_update_and_condition_keep_p_exactly_symmetric(void)
{
    gis_kf kf;
    static gis_matrix phi;
    static gis_matrix q;
    static gis_matrix work;
    gis_real h[GIS_NX];
    gis_real floor_v[GIS_NX];
    gis_real cap_v[GIS_NX];
    gis_kf_update_result res;
    int i;
    int j;
    memset(&kf, 0, sizeof kf);
    for (i = 0; i < GIS_NX; ++i) {
        kf.active[i] = 1;
        floor_v[i] = 1e-30;
        cap_v[i] = 1e30;
        h[i] = 0.1 * (double)(i + 1);
        for (j = 0; j < GIS_NX; ++j) {
            phi.m[i][j] = (i == j ? 1.0 : 0.0) + 0.01 * sin((double)(3 * i + 7 * j));
            q.m[i][j] = i == j ? 1e-3 : 0.0;
            kf.p[i][j] = (i == j ? 2.0 : 0.0) + 0.1 / (double)(1 + i + j);
        }
    }
    gis_kf_activate(&kf);
    gis_kf_predict(&kf, &phi, &q, &work);
    gis_kf_update_scalar(&kf, h, 0.3, 0.01, 0.0, 0, &res, NULL);
    TEST_ASSERT_EQUAL_INT(GIS_KF_ACCEPTED, res.outcome);
    (void)gis_kf_condition(&kf, floor_v, cap_v, NULL);
    for (i = 0; i < GIS_NX; ++i) {
        for (j = 0; j < GIS_NX; ++j) {
            TEST_ASSERT_EQUAL_MEMORY(&kf.p[i][j], &kf.p[j][i], sizeof kf.p[i][j]);
        }
    }
}

#define SIX_STATES(name)                                                                    \
    static void name##_six_states(void)                                                     \
    {                                                                                       \
        six_states = 1;                                                                     \
        name();                                                                             \
        six_states = 0;                                                                     \
    }
SIX_STATES(test_scalar_update_matches_the_textbook_formulas)
SIX_STATES(test_gate_rejects_beyond_five_sigma_and_accepts_within)
SIX_STATES(test_update_that_would_make_a_variance_negative_is_refused)
SIX_STATES(test_condition_floors_and_caps_keeping_correlation_and_symmetry)

/* The six-state runs are those of the layout the core specialises. */
static void test_the_six_state_runs_use_six_active_states(void)
{
    gis_kf kf;
    six_states = 1;
    two_state(&kf, 1.0, 0.0, 1.0);
    six_states = 0;
    TEST_ASSERT_EQUAL_INT(6, kf.n_active);
    TEST_ASSERT_EQUAL_INT(1, kf.layout_2d);
    TEST_ASSERT_EQUAL_INT(1, gis_kf_is_finite(&kf));
    kf.p[9][3] = NAN;
    TEST_ASSERT_EQUAL_INT(0, gis_kf_is_finite(&kf));
    kf.p[9][3] = 0.0;
    kf.x[4] = INFINITY;
    TEST_ASSERT_EQUAL_INT(0, gis_kf_is_finite(&kf));
    {
        /* S = H P Hᵀ + R = 0 (no variance on g3, no noise): refused, nothing to divide by */
        gis_kf_update_result res;
        gis_real h[GIS_NX] = {0};
        h[8] = 1.0;
        six_states = 1;
        two_state(&kf, 1.0, 0.0, 0.0);
        six_states = 0;
        gis_kf_update_scalar(&kf, h, 1.0, 0.0, 5.0, 0, &res, NULL);
        TEST_ASSERT_EQUAL_INT(GIS_KF_REFUSED, res.outcome);
        TEST_ASSERT_EQUAL_DOUBLE(-1.0, res.nis);
    }
}

/* The same six-state problem, in compact order, on the 2D layout's states (the core's
 * constant-index form) and on six others (its general form, kf->idx): the update, the
 * conditioning and the finiteness test must agree bit for bit, since both forms do the
 * same operations in the same order. */
static void six_state_problem(gis_kf *kf, const int states[6])
{
    int a;
    int b;
    memset(kf, 0, sizeof *kf);
    for (a = 0; a < 6; ++a) {
        kf->active[states[a]] = 1;
        kf->x[states[a]] = 0.1 * (a + 1) - 0.25;
        for (b = 0; b < 6; ++b) {
            /* diagonally dominant, hence positive definite; exactly symmetric */
            kf->p[states[a]][states[b]] = a == b ? 2.0 + a : 0.3 / (1.0 + a + b);
        }
    }
    gis_kf_activate(kf);
}

static void test_the_constant_index_form_equals_the_general_one(void)
{
    static const int two_d[6] = {GIS_DQ1, GIS_DQ2, GIS_DP1, GIS_DP2, GIS_G3, GIS_F3};
    static const int other[6] = {GIS_DQ1, GIS_DQ3, GIS_DP1, GIS_DP2, GIS_G3, GIS_F3};
    static const double h_compact[6] = {-3e-6, 1e-6, -1.4e-4, 2.2e-4, 1.0, -1.0};
    gis_real floor_var[GIS_NX];
    gis_real cap_var[GIS_NX];
    gis_kf k2;
    gis_kf ko;
    gis_real h2[GIS_NX] = {0};
    gis_real ho[GIS_NX] = {0};
    gis_kf_update_result r2;
    gis_kf_update_result ro;
    int a;
    int b;
    six_state_problem(&k2, two_d);
    six_state_problem(&ko, other);
    TEST_ASSERT_EQUAL_INT(1, k2.layout_2d);
    TEST_ASSERT_EQUAL_INT(0, ko.layout_2d);
    for (a = 0; a < 6; ++a) {
        h2[two_d[a]] = (gis_real)h_compact[a];
        ho[other[a]] = (gis_real)h_compact[a];
    }
    gis_kf_update_scalar(&k2, h2, 0.7, 0.5, 5.0, 0, &r2, NULL);
    gis_kf_update_scalar(&ko, ho, 0.7, 0.5, 5.0, 0, &ro, NULL);
    TEST_ASSERT_EQUAL_INT(GIS_KF_ACCEPTED, r2.outcome);
    TEST_ASSERT_EQUAL_INT(GIS_KF_ACCEPTED, ro.outcome);
    TEST_ASSERT_TRUE(r2.innovation == ro.innovation && r2.s == ro.s && r2.nis == ro.nis);
    /* a floor on one state and a cap on another, both reached */
    for (a = 0; a < GIS_NX; ++a) {
        floor_var[a] = 0.0;
        cap_var[a] = 1e9;
    }
    floor_var[two_d[1]] = 10.0;
    floor_var[other[1]] = 10.0;
    cap_var[two_d[4]] = 0.5;
    cap_var[other[4]] = 0.5;
    (void)gis_kf_condition(&k2, floor_var, cap_var, NULL);
    (void)gis_kf_condition(&ko, floor_var, cap_var, NULL);
    for (a = 0; a < 6; ++a) {
        TEST_ASSERT_TRUE(k2.x[two_d[a]] == ko.x[other[a]]);
        for (b = 0; b < 6; ++b) {
            TEST_ASSERT_TRUE(k2.p[two_d[a]][two_d[b]] == ko.p[other[a]][other[b]]);
        }
    }
    /* the floor is set exactly; the cap scales row and column by √(cap/P_ii), so the
     * variance lands on it to a few roundings (6e-8 each in single precision) */
    TEST_ASSERT_EQUAL_DOUBLE(10.0, k2.p[two_d[1]][two_d[1]]);
    TEST_ASSERT_DOUBLE_WITHIN(5e-7, 0.5, k2.p[two_d[4]][two_d[4]]);
    TEST_ASSERT_EQUAL_INT(1, gis_kf_is_finite(&k2));
    TEST_ASSERT_EQUAL_INT(1, gis_kf_is_finite(&ko));
    k2.p[two_d[5]][two_d[2]] = NAN;
    ko.p[other[5]][other[2]] = NAN;
    TEST_ASSERT_EQUAL_INT(0, gis_kf_is_finite(&k2));
    TEST_ASSERT_EQUAL_INT(0, gis_kf_is_finite(&ko));
    /* five of the six: not the layout */
    k2.active[GIS_F3] = 0;
    gis_kf_activate(&k2);
    TEST_ASSERT_EQUAL_INT(0, k2.layout_2d);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_predict_is_phi_p_phi_transposed_plus_q);
    RUN_TEST(test_scalar_update_matches_the_textbook_formulas);
    RUN_TEST(test_gate_rejects_beyond_five_sigma_and_accepts_within);
    RUN_TEST(test_update_that_would_make_a_variance_negative_is_refused);
    RUN_TEST(test_condition_floors_and_caps_keeping_correlation_and_symmetry);
    RUN_TEST(test_predict_update_and_condition_keep_p_exactly_symmetric);
    RUN_TEST(test_the_six_state_runs_use_six_active_states);
    RUN_TEST(test_scalar_update_matches_the_textbook_formulas_six_states);
    RUN_TEST(test_gate_rejects_beyond_five_sigma_and_accepts_within_six_states);
    RUN_TEST(test_update_that_would_make_a_variance_negative_is_refused_six_states);
    RUN_TEST(test_condition_floors_and_caps_keeping_correlation_and_symmetry_six_states);
    RUN_TEST(test_the_constant_index_form_equals_the_general_one);
    return UNITY_END();
}
