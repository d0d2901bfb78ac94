/* The 2D scheme's block-form prediction (gis_predict2d) against the general one on the
 * whole layout (the scheme table's system + gis_errmodel_transition + process_noise
 * + gis_kf_predict), which forms Φ = I + A dt + (A dt)²/2 by a generic matrix square and
 * Q by outer products: the same model by a different computation. */
#include <math.h>
#include <string.h>

#include "gis/gis_config.h"
#include "gis_errmodel.h"
#include "gis/gis_field.h"
#include "gis_predict2d.h"
#include "gis_scheme.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

/* A linearisation point of a level flight at 45°N, 60 m/s, with platform offsets and a
 * climb so that no term of the model is zero. */
static void point(gis_errmodel_point *pt)
{
    const double lat = 0.785398;
    pt->q[0] = 3.2;
    pt->q[1] = -2.1;
    pt->q[2] = 6379136.0;
    pt->p[0] = 42.0;
    pt->p[1] = -41.5;
    pt->p[2] = 1.7;
    pt->w[0] = 6.6e-6;
    pt->w[1] = 5.9e-5;
    pt->w[2] = 4.1e-5;
    pt->speed = 60.0;
    pt->fh2 = 0.0;
    gis_field_platform(pt->q, sin(lat), cos(lat), pt->g, pt->gamma);
}

static void configs(int which, gis_config *cfg)
{
    gis_config_default(cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg->anomaly.f3_psd = 1e-16; /* so that Q has an f3 term */
    if (which == 1) {
        cfg->anomaly.kind = GIS_ANOMALY_GAUSS_MARKOV;
        cfg->anomaly.g3_sigma = 2e-4;
        cfg->anomaly.g3_corr_length_m = 5000.0;
    }
#ifdef GIS_G3_SLOPE_STATE
    if (which == 2) {
        cfg->anomaly.kind = GIS_ANOMALY_SECOND_ORDER;
        cfg->anomaly.g3s_psd_per_m3 = 1e-20;
        cfg->anomaly.g3s_sigma0 = 1e-8;
    }
#endif
}

#ifdef GIS_G3_SLOPE_STATE
#define N_CONFIGS 3
#else
#define N_CONFIGS 2
#endif

/* Tolerance of an entry (i, j) of a covariance-like matrix: 1e-12 of the geometric mean of
 * its two variances (rounding of a few dozen operations is ~1e-15 of it). */
static double cov_tol(const gis_matrix *m, int i, int j)
{
    return 1e-12 * sqrt(fabs(m->m[i][i] * m->m[j][j])) + 1e-300;
}

/* The general form's Φ and Q over dt (the reference these tests hold the block form to). */
static void general_model(const gis_errmodel_point *pt, const gis_config *cfg,
                          const unsigned char active[GIS_NX], double dt, gis_matrix *phi,
                          gis_matrix *q)
{
    static gis_matrix a;
    static gis_matrix work;
    const gis_scheme_ops *scheme = gis_scheme_ops_of(cfg->scheme);
    scheme->system(pt, cfg, &a);
    gis_errmodel_transition(&a, active, dt, phi, &work);
    scheme->process_noise(pt, cfg, active, dt, q);
}

static void test_block_model_equals_the_general_transition_and_noise(void)
{
    gis_errmodel_point pt;
    gis_config cfg;
    static gis_matrix phi;
    static gis_matrix q;
    static gis_matrix phi_b;
    static gis_matrix q_b;
    gis_predict2d m;
    unsigned char active[GIS_NX];
    const double dt = 0.1;
    int c;
    int i;
    int j;
    point(&pt);
    for (c = 0; c < N_CONFIGS; ++c) {
        configs(c, &cfg);
        gis_scheme_active(&cfg, active);
        TEST_ASSERT_TRUE(gis_predict2d_applies(active));
        general_model(&pt, &cfg, active, dt, &phi, &q);
        gis_predict2d_model(&pt, &cfg, active, dt, &m);
        gis_predict2d_expand(&m, &phi_b, &q_b);
        for (i = 0; i < GIS_NX; ++i) {
            for (j = 0; j < GIS_NX; ++j) {
                if (!active[i] || !active[j]) {
                    continue; /* the general form leaves inhibited entries alone */
                }
                /* Φ: entries are O(1), O(dt), O(dt²·1e-6); 1e-15 absolute is rounding */
                TEST_ASSERT_DOUBLE_WITHIN(1e-15 * (1.0 + fabs(phi.m[i][j])), phi.m[i][j],
                                          phi_b.m[i][j]);
                TEST_ASSERT_DOUBLE_WITHIN(cov_tol(&q, i, j), q.m[i][j], q_b.m[i][j]);
            }
        }
        /* and Q is not trivially zero where the model puts noise */
        TEST_ASSERT_TRUE(q_b.m[GIS_DQ1][GIS_DP1] != 0.0);
        TEST_ASSERT_TRUE(q_b.m[GIS_DP2][GIS_DP2] > 0.0);
        TEST_ASSERT_TRUE(q_b.m[GIS_G3][GIS_G3] > 0.0);
        TEST_ASSERT_TRUE(q_b.m[GIS_F3][GIS_F3] > 0.0);
    }
}

static void test_block_prediction_equals_phi_p_phi_transposed_plus_q(void)
{
    gis_errmodel_point pt;
    gis_config cfg;
    static gis_matrix phi;
    static gis_matrix q;
    static gis_matrix work;
    gis_kf general;
    gis_kf block;
    gis_predict2d m;
    const double dt = 0.1;
    int c;
    int i;
    int j;
    point(&pt);
    for (c = 0; c < N_CONFIGS; ++c) {
        configs(c, &cfg);
        memset(&general, 0, sizeof general);
        gis_scheme_active(&cfg, general.active);
        gis_kf_activate(&general);
        /* a dense positive definite P on the active states: diag σ² plus a rank-one
         * coupling of every pair, and a non-zero x */
        for (i = 0; i < general.n_active; ++i) {
            const int si = general.idx[i];
            const double s_i = 1e-3 * (double)(i + 1);
            general.x[si] = 0.5 * s_i;
            for (j = 0; j < general.n_active; ++j) {
                const int sj = general.idx[j];
                const double s_j = 1e-3 * (double)(j + 1);
                general.p[si][sj] = 0.3 * s_i * s_j + (i == j ? s_i * s_i : 0.0);
            }
        }
        block = general;
        general_model(&pt, &cfg, general.active, dt, &phi, &q);
        gis_kf_predict(&general, &phi, &q, &work);
        gis_predict2d_model(&pt, &cfg, block.active, dt, &m);
        gis_predict2d_apply(&m, &block, &work);
        for (i = 0; i < GIS_NX; ++i) {
            TEST_ASSERT_DOUBLE_WITHIN(1e-12 * sqrt(general.p[i][i]) + 1e-300, general.x[i],
                                      block.x[i]);
            for (j = 0; j < GIS_NX; ++j) {
                TEST_ASSERT_DOUBLE_WITHIN(1e-12 * sqrt(general.p[i][i] * general.p[j][j]) +
                                              1e-300,
                                          general.p[i][j], block.p[i][j]);
                TEST_ASSERT_EQUAL_MEMORY(&block.p[i][j], &block.p[j][i], sizeof block.p[i][j]);
            }
        }
    }
}

static void test_block_form_is_not_used_with_g1_g2(void)
{
    gis_config cfg;
    unsigned char active[GIS_NX];
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    cfg.anomaly.estimate_g12 = 1;
    gis_scheme_active(&cfg, active);
    TEST_ASSERT_FALSE(gis_predict2d_applies(active));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_block_model_equals_the_general_transition_and_noise);
    RUN_TEST(test_block_prediction_equals_phi_p_phi_transposed_plus_q);
    RUN_TEST(test_block_form_is_not_used_with_g1_g2);
    return UNITY_END();
}
