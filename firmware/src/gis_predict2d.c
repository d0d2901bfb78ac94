#include "gis_predict2d.h"

#define NK GIS_K2D_N
#define ND GIS_P2D_D

/* The blocks' states in the layout, in the order of their rows: K, then D. */
#ifdef GIS_G3_SLOPE_STATE
static const int block_state[NK + ND] = {GIS_KF_LAYOUT_2D_STATES, GIS_G3S};
#else
static const int block_state[NK + ND] = {GIS_KF_LAYOUT_2D_STATES};
#endif

int gis_predict2d_applies(const unsigned char active[GIS_NX])
{
    return !active[GIS_G1] && !active[GIS_G2];
}

void gis_predict2d_model(const gis_errmodel_point *pt, const gis_config *cfg,
                         const unsigned char active[GIS_NX], gis_real dt_s, gis_predict2d *m)
{
    gis_real a[GIS_K2D_N][GIS_K2D_N];
    gis_errmodel_slow slow;
    int i;
    int j;
    gis_errmodel_slow_terms(cfg, active, pt->speed, dt_s, &slow);
    gis_errmodel_kinematic_2d(pt, a);
    gis_errmodel_kinematic_noise_2d(pt, &cfg->sensors, dt_s, m->q_k);
    /* Φ_K = I + A dt + (A dt)²/2 (docs/design.md §3, the transition of
     * gis_errmodel_transition), written out in the block structure of A:
     * A = [[W, I], [G, W]] with W = [[0, ω3], [−ω3, 0]] (so W² = −ω3² I) and G the δṗ-from-δq
     * block, hence A² = [[G + W², 2W], [G W + W G, G + W²]] and
     * Φ = [[C, D], [E, C]]: C = I + dt W + dt²/2 (G − ω3² I), D = dt I + dt² W,
     * E = dt G + dt²/2 (G W + W G). */
    {
        const gis_real w3 = a[0][1];
        const gis_real g00 = a[2][0];
        const gis_real g01 = a[2][1];
        const gis_real g10 = a[3][0];
        const gis_real g11 = a[3][1];
        const gis_real h = dt_s;
        const gis_real h2 = GIS_R(0.5) * dt_s * dt_s;
        const gis_real ww = w3 * w3;
        const gis_real hw = h * w3;
        const gis_real skew = h2 * w3 * (g10 - g01); /* (G W + W G) diagonal, times dt²/2 */
        const gis_real trace = h2 * w3 * (g00 + g11); /* its off-diagonal, times dt²/2 */
        const gis_real c00 = GIS_R(1.0) + h2 * (g00 - ww);
        const gis_real c01 = hw + h2 * g01;
        const gis_real c10 = -hw + h2 * g10;
        const gis_real c11 = GIS_R(1.0) + h2 * (g11 - ww);
        const gis_real d01 = h * hw;
        m->phi_k[0][0] = c00;
        m->phi_k[0][1] = c01;
        m->phi_k[1][0] = c10;
        m->phi_k[1][1] = c11;
        m->phi_k[2][2] = c00;
        m->phi_k[2][3] = c01;
        m->phi_k[3][2] = c10;
        m->phi_k[3][3] = c11;
        m->phi_k[0][2] = h;
        m->phi_k[0][3] = d01;
        m->phi_k[1][2] = -d01;
        m->phi_k[1][3] = h;
        m->phi_k[2][0] = h * g00 + skew;
        m->phi_k[2][1] = h * g01 + trace;
        m->phi_k[3][0] = h * g10 - trace;
        m->phi_k[3][1] = h * g11 + skew;
    }
    /* D: (g3, f3[, s]) with A = [[−β, 0, v], [0, 0, 0], [0, 0, 0]]; its square is
     * [[β², 0, −β v], 0, 0], so Φ is written out */
    {
        const gis_real bd = slow.decay * dt_s;
        for (i = 0; i < ND; ++i) {
            for (j = 0; j < ND; ++j) {
                m->phi_d[i][j] = i == j ? GIS_R(1.0) : GIS_R(0.0);
                m->q_d[i][j] = GIS_R(0.0);
            }
        }
        m->phi_d[0][0] = GIS_R(1.0) - bd + GIS_R(0.5) * bd * bd;
        m->q_d[0][0] = slow.q_g3;
        m->q_d[1][1] = slow.q_f3;
#ifdef GIS_G3_SLOPE_STATE
        {
            const gis_real vd = slow.slope_rate * dt_s;
            m->phi_d[0][2] = vd - GIS_R(0.5) * bd * vd;
            m->q_d[0][2] = slow.q_g3_g3s;
            m->q_d[2][0] = slow.q_g3_g3s;
            m->q_d[2][2] = slow.q_g3s;
        }
#endif
    }
}

/* P at positions i, j of the block order (K then D). */
#define PC(i, j) (kf->p[block_state[(i)]][block_state[(j)]])

/* The four-term dot product of the kinematic block, written out. */
#define DOT4(a, b0, b1, b2, b3) ((a)[0] * (b0) + (a)[1] * (b1) + (a)[2] * (b2) + (a)[3] * (b3))

/* acc plus the g3 row of Φ_D times a column of the D block, v0 its g3 entry (and v2 its
 * slope entry). Φ_D is the identity but for its g3 row (gis_predict2d_model: g3 decays, and
 * follows the slope), so only that entry of a column changes. Summed in the order of the
 * full row, whose other terms are exact zeros: the same number. */
#ifdef GIS_G3_SLOPE_STATE
#define PHI_D_ROW0(m, acc, v0, v2) ((acc) + (m)->phi_d[0][0] * (v0) + (m)->phi_d[0][2] * (v2))
#else
#define PHI_D_ROW0(m, acc, v0, v2) ((acc) + (m)->phi_d[0][0] * (v0))
#endif

/* v ← Φ v on the blocks' states of the layout (the others untouched): the state's
 * prediction. */
static void transition_blocks(const gis_predict2d *m, gis_real v[GIS_NX])
{
    gis_real vc[NK + ND];
    int i;
    GIS_UNROLL
    for (i = 0; i < NK + ND; ++i) {
        vc[i] = v[block_state[i]];
    }
    GIS_UNROLL
    for (i = 0; i < NK; ++i) {
        v[block_state[i]] = DOT4(m->phi_k[i], vc[0], vc[1], vc[2], vc[3]);
    }
    v[block_state[NK]] = PHI_D_ROW0(m, GIS_R(0.0), vc[NK], vc[NK + ND - 1]);
}

void gis_predict2d_apply(const gis_predict2d *m, gis_kf *kf, gis_matrix *work)
{
    /* t = Φ P in block order (K then D), in the caller's scratch; P is read in place
     * (PC), all of it before the first write */
    gis_real (*const t)[GIS_NX] = work->m;
    int i;
    int j;
    transition_blocks(m, kf->x);
    /* t = Φ P, block by block */
    GIS_UNROLL
    for (i = 0; i < NK; ++i) {
        const gis_real *phi = m->phi_k[i];
        GIS_UNROLL
        for (j = 0; j < NK + ND; ++j) {
            t[i][j] = DOT4(phi, PC(0, j), PC(1, j), PC(2, j), PC(3, j));
        }
    }
    /* the D rows, only at the D columns: P'_KD below is formed from the K rows of t. Φ_D
     * changes the g3 row alone (PHI_D_ROW0) */
    GIS_UNROLL
    for (j = NK; j < NK + ND; ++j) {
        t[NK][j] = PHI_D_ROW0(m, GIS_R(0.0), PC(NK, j), PC(NK + ND - 1, j));
        GIS_UNROLL
        for (i = 1; i < ND; ++i) {
            t[NK + i][j] = PC(NK + i, j);
        }
    }
    /* P' = t Φᵀ + Q on the upper triangle, mirrored: K×K, K×D, D×D */
    GIS_UNROLL
    for (i = 0; i < NK; ++i) {
        const gis_real *ti = t[i];
        GIS_UNROLL
        for (j = i; j < NK; ++j) {
            /* Q is written symmetric (gis_errmodel_kinematic_noise_2d mirrors it): its
             * upper triangle is all of it */
            const gis_real s = m->q_k[i][j] + DOT4(m->phi_k[j], ti[0], ti[1], ti[2], ti[3]);
            kf->p[block_state[i]][block_state[j]] = s;
            kf->p[block_state[j]][block_state[i]] = s;
        }
        GIS_UNROLL
        for (j = 0; j < ND; ++j) {
            const gis_real s = j == 0 ? PHI_D_ROW0(m, GIS_R(0.0), ti[NK], ti[NK + ND - 1]) : ti[NK + j];
            kf->p[block_state[i]][block_state[NK + j]] = s;
            kf->p[block_state[NK + j]][block_state[i]] = s;
        }
    }
    GIS_UNROLL
    for (i = 0; i < ND; ++i) {
        const gis_real *ti = t[NK + i];
        GIS_UNROLL
        for (j = i; j < ND; ++j) {
            const gis_real s = j == 0 ? PHI_D_ROW0(m, m->q_d[i][j], ti[NK], ti[NK + ND - 1])
                                      : m->q_d[i][j] + ti[NK + j];
            kf->p[block_state[NK + i]][block_state[NK + j]] = s;
            kf->p[block_state[NK + j]][block_state[NK + i]] = s;
        }
    }
}

void gis_predict2d_expand(const gis_predict2d *m, gis_matrix *phi, gis_matrix *q)
{
    int i;
    int j;
    for (i = 0; i < GIS_NX; ++i) {
        for (j = 0; j < GIS_NX; ++j) {
            phi->m[i][j] = i == j ? GIS_R(1.0) : GIS_R(0.0);
            q->m[i][j] = GIS_R(0.0);
        }
    }
    for (i = 0; i < NK; ++i) {
        for (j = 0; j < NK; ++j) {
            phi->m[block_state[i]][block_state[j]] = m->phi_k[i][j];
            q->m[block_state[i]][block_state[j]] = m->q_k[i][j];
        }
    }
    for (i = 0; i < ND; ++i) {
        for (j = 0; j < ND; ++j) {
            phi->m[block_state[NK + i]][block_state[NK + j]] = m->phi_d[i][j];
            q->m[block_state[NK + i]][block_state[NK + j]] = m->q_d[i][j];
        }
    }
}
