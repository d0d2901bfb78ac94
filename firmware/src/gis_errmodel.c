#include "gis_errmodel.h"

#include "gis_kalman.h"

void gis_errmodel_active_common(const gis_config *cfg, unsigned char active[GIS_NX])
{
    const gis_anomaly_model *anomaly = &cfg->anomaly;
    int i;
    for (i = 0; i < GIS_NX; ++i) {
        active[i] = 1;
    }
    if (!anomaly->estimate_g12) {
        active[GIS_G1] = 0;
        active[GIS_G2] = 0;
    }
#ifdef GIS_G3_SLOPE_STATE
    active[GIS_G3S] = anomaly->kind == GIS_ANOMALY_SECOND_ORDER;
#endif
}

void gis_errmodel_clear(gis_matrix *m)
{
    int i;
    int j;
    for (i = 0; i < GIS_NX; ++i) {
        for (j = 0; j < GIS_NX; ++j) {
            m->m[i][j] = GIS_R(0.0);
        }
    }
}

void gis_errmodel_kinematic_2d(const gis_errmodel_point *pt,
                               gis_real a[GIS_K2D_N][GIS_K2D_N])
{
    const gis_real *w = pt->w;
    /* docs/design.md §3, horizontal error dynamics with δq3 = ε, δp3 = ε1 − ω2 δq1 + ω1 δq2:
     * rows δq̇1 δq̇2 δṗ1 δṗ2, columns δq1 δq2 δp1 δp2 */
    a[0][0] = GIS_R(0.0);
    a[0][1] = w[2];
    a[0][2] = GIS_R(1.0);
    a[0][3] = GIS_R(0.0);
    a[1][0] = -w[2];
    a[1][1] = GIS_R(0.0);
    a[1][2] = GIS_R(0.0);
    a[1][3] = GIS_R(1.0);
    a[2][0] = w[1] * w[1] + pt->gamma[0][0];
    a[2][1] = pt->gamma[0][1] - w[0] * w[1];
    a[2][2] = GIS_R(0.0);
    a[2][3] = w[2];
    a[3][0] = pt->gamma[1][0] - w[0] * w[1];
    a[3][1] = w[0] * w[0] + pt->gamma[1][1];
    a[3][2] = -w[2];
    a[3][3] = GIS_R(0.0);
}

void gis_errmodel_kinematic_noise_2d(const gis_errmodel_point *pt, const gis_sensor_spec *sn,
                                     gis_real dt_s,
                                     gis_real qk[GIS_K2D_N][GIS_K2D_N])
{
    /* Q = Σ σ² dt² b bᵀ over the white inputs (docs/design.md §3), each b restricted to
     * δq1 δq2 δp1 δp2 (δq3 and δp3 are not states of the 2D scheme):
     *   gyro ν1, ν2, ν3 (δq̇ += −ν×q, δṗ += −ν×p; −ν×v for a unit ν along each axis is
     *   (0, v3, −v2), (−v3, 0, v1), (v2, −v1, 0)):
     *     b = (0, q3, 0, p3), (−q3, 0, −p3, 0), (q2, −q1, p2, −p1);
     *   accelerometers f1, f2: b = e(δp1), e(δp2);
     *   ε on q3 = r̃ (δq̇1 −ω2 ε, δq̇2 +ω1 ε, δṗ_i += Γ_i3 ε): b = (−ω2, ω1, Γ13, Γ23);
     *   ε1 on p3 (δṗ1 −ω2 ε1, δṗ2 +ω1 ε1): b = (0, 0, −ω2, ω1).
     * The sums written out entry by entry. */
    const gis_real w1 = pt->w[0];
    const gis_real w2 = pt->w[1];
    const gis_real q1 = pt->q[0];
    const gis_real q2 = pt->q[1];
    const gis_real q3 = pt->q[2];
    const gis_real p1 = pt->p[0];
    const gis_real p2 = pt->p[1];
    const gis_real p3 = pt->p[2];
    const gis_real c13 = pt->gamma[0][2];
    const gis_real c23 = pt->gamma[1][2];
    const gis_real dt2 = dt_s * dt_s;
    const gis_real gy = sn->gyro_sigma * sn->gyro_sigma * dt2;
    const gis_real ac = sn->accel_h_sigma * sn->accel_h_sigma * dt2;
    const gis_real ra = sn->radius_sigma * sn->radius_sigma * dt2;
    const gis_real rd = sn->rdot_sigma * sn->rdot_sigma * dt2;
    const gis_real q3q3 = q3 * q3;
    const gis_real q3p3 = q3 * p3;
    const gis_real p3p3 = p3 * p3;
    int i;
    int j;
    qk[0][0] = gy * (q3q3 + q2 * q2) + ra * w2 * w2;
    qk[0][1] = -gy * q2 * q1 - ra * w2 * w1;
    qk[0][2] = gy * (q3p3 + q2 * p2) - ra * w2 * c13;
    qk[0][3] = -gy * q2 * p1 - ra * w2 * c23;
    qk[1][1] = gy * (q3q3 + q1 * q1) + ra * w1 * w1;
    qk[1][2] = -gy * q1 * p2 + ra * w1 * c13;
    qk[1][3] = gy * (q3p3 + q1 * p1) + ra * w1 * c23;
    qk[2][2] = gy * (p3p3 + p2 * p2) + ac + ra * c13 * c13 + rd * w2 * w2;
    qk[2][3] = -gy * p2 * p1 + ra * c13 * c23 - rd * w2 * w1;
    qk[3][3] = gy * (p3p3 + p1 * p1) + ac + ra * c23 * c23 + rd * w1 * w1;
    GIS_UNROLL
    for (i = 1; i < GIS_K2D_N; ++i) {
        GIS_UNROLL
        for (j = 0; j < i; ++j) {
            qk[i][j] = qk[j][i];
        }
    }
}

void gis_errmodel_slow_terms(const gis_config *cfg, const unsigned char active[GIS_NX],
                             gis_real speed, gis_real dt_s, gis_errmodel_slow *t)
{
    const gis_anomaly_model *an = &cfg->anomaly;
    const gis_sensor_spec *sn = &cfg->sensors;
    /* the anomaly along track: its decay rate and PSD per metre times the metres travelled */
    if (an->kind == GIS_ANOMALY_GAUSS_MARKOV) {
        t->decay = speed / an->g3_corr_length_m;
        t->q_g3 = GIS_R(2.0) * an->g3_sigma * an->g3_sigma * speed / an->g3_corr_length_m * dt_s;
    } else {
        t->decay = GIS_R(0.0);
        t->q_g3 = an->g3_psd_per_m * speed * dt_s;
    }
    t->q_g12 = active[GIS_G1] ? an->g12_psd_per_m * speed * dt_s : GIS_R(0.0);
    t->q_f3 = an->f3_psd * dt_s;
    /* first-order Gauss–Markov: white-noise PSD 2σ²/τ keeps the variance at σ² */
    t->q_eg = active[GIS_EG] ? GIS_R(2.0) * sn->radius_gm_sigma * sn->radius_gm_sigma /
                                   sn->radius_gm_tau * dt_s
                             : GIS_R(0.0);
    t->slope_rate = GIS_R(0.0);
    t->q_g3_g3s = GIS_R(0.0);
    t->q_g3s = GIS_R(0.0);
#ifdef GIS_G3_SLOPE_STATE
    if (an->kind == GIS_ANOMALY_SECOND_ORDER) {
        /* ġ3 = v s, s an integrated random walk: the slope's white noise (PSD q per metre³
         * of track) seen through it over dt is q v [v² dt³/3, v dt²/2; v dt²/2, dt] */
        const gis_real qv = an->g3s_psd_per_m3 * speed;
        t->slope_rate = speed;
        t->q_g3 += qv * speed * speed * dt_s * dt_s * dt_s / GIS_R(3.0);
        t->q_g3_g3s = qv * speed * dt_s * dt_s / GIS_R(2.0);
        t->q_g3s = qv * dt_s;
    }
#endif
}


void gis_errmodel_system_slow(const gis_config *cfg, const gis_errmodel_point *pt,
                              gis_matrix *am)
{
    gis_real (*const a)[GIS_NX] = am->m;
    unsigned char all[GIS_NX];
    gis_errmodel_slow slow;
    int i;
    for (i = 0; i < GIS_NX; ++i) {
        all[i] = 1;
    }
    gis_errmodel_slow_terms(cfg, all, pt->speed, GIS_R(0.0), &slow);
    a[GIS_G1][GIS_G1] = -slow.decay;
    a[GIS_G2][GIS_G2] = -slow.decay;
    a[GIS_G3][GIS_G3] = -slow.decay;
#ifdef GIS_G3_SLOPE_STATE
    a[GIS_G3][GIS_G3S] = slow.slope_rate;
#endif
}

void gis_errmodel_transition(const gis_matrix *am,
                             const unsigned char active[GIS_NX], gis_real dt_s,
                             gis_matrix *phim, gis_matrix *workm)
{
    const gis_real (*const a)[GIS_NX] = am->m;
    gis_real (*const phi)[GIS_NX] = phim->m;
    gis_real (*const work)[GIS_NX] = workm->m;
    int idx[GIS_NX];
    const int n = gis_active_indices(active, idx);
    int i;
    int j;
    int k;
    for (i = 0; i < GIS_NX; ++i) {
        for (j = 0; j < GIS_NX; ++j) {
            phi[i][j] = i == j ? GIS_R(1.0) : GIS_R(0.0);
            work[i][j] = GIS_R(0.0);
        }
    }
    /* work = A dt on the active block, then Φ = I + work + work²/2; A is sparse, so the
     * square skips its zero entries (the sums are unchanged: they only drop +0 terms) */
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            work[idx[i]][idx[j]] = a[idx[i]][idx[j]] * dt_s;
        }
    }
    for (i = 0; i < n; ++i) {
        const int ri = idx[i];
        for (k = 0; k < n; ++k) {
            const gis_real wik = work[ri][idx[k]];
            if (wik == GIS_R(0.0)) {
                continue;
            }
            for (j = 0; j < n; ++j) {
                phi[ri][idx[j]] += GIS_R(0.5) * wik * work[idx[k]][idx[j]];
            }
        }
        for (j = 0; j < n; ++j) {
            phi[ri][idx[j]] += work[ri][idx[j]];
        }
    }
}

/* qd += s² b bᵀ on the active states. */

void gis_errmodel_add_column(gis_matrix *qdm, const gis_real b[GIS_NX], gis_real s2,
                             const unsigned char active[GIS_NX])
{
    gis_real (*const qd)[GIS_NX] = qdm->m;
    int i;
    int j;
    for (i = 0; i < GIS_NX; ++i) {
        if (!active[i] || b[i] == GIS_R(0.0)) {
            continue;
        }
        for (j = 0; j < GIS_NX; ++j) {
            if (active[j]) {
                qd[i][j] += s2 * b[i] * b[j];
            }
        }
    }
}

void gis_errmodel_clear_column(gis_real b[GIS_NX])
{
    int i;
    for (i = 0; i < GIS_NX; ++i) {
        b[i] = GIS_R(0.0);
    }
}

void gis_errmodel_noise_inertial(const gis_errmodel_point *pt, const gis_sensor_spec *sn,
                                 const unsigned char active[GIS_NX], gis_real dt_s,
                                 gis_matrix *qdm)
{
    /* The general form, by the input columns b of docs/design.md §3 (the 2D scheme's
     * block form writes the same sums out: gis_errmodel_kinematic_noise_2d). */
    gis_real (*const qd)[GIS_NX] = qdm->m;
    const gis_real dt2 = dt_s * dt_s;
    const gis_real *q = pt->q;
    const gis_real *p = pt->p;
    gis_real b[GIS_NX];
    int axis;
    gis_errmodel_clear(qdm);
    /* Gyro ν_axis: δq̇ += −ν×q, δṗ += −ν×p. Column of −ν×v for unit ν along each
     * axis: ν1 → (0, v3, −v2), ν2 → (−v3, 0, v1), ν3 → (v2, −v1, 0). */
    for (axis = 0; axis < 3; ++axis) {
        const int a1 = (axis + 1) % 3;
        const int a2 = (axis + 2) % 3;
        gis_errmodel_clear_column(b);
        b[GIS_DQ1 + a1] = q[a2];
        b[GIS_DQ1 + a2] = -q[a1];
        b[GIS_DP1 + a1] = p[a2];
        b[GIS_DP1 + a2] = -p[a1];
        gis_errmodel_add_column(qdm, b, sn->gyro_sigma * sn->gyro_sigma * dt2, active);
    }
    /* Accelerometers: δṗ_i += f_i (f3 is the scheme's: radius-3d's white f3, the 2D
     * scheme measures it) */
    for (axis = 0; axis < 2; ++axis) {
        qd[GIS_DP1 + axis][GIS_DP1 + axis] += sn->accel_h_sigma * sn->accel_h_sigma * dt2;
    }
}

void gis_errmodel_noise_slow(const gis_config *cfg, const unsigned char active[GIS_NX],
                             gis_real speed, gis_real dt_s, gis_matrix *qdm)
{
    gis_real (*const qd)[GIS_NX] = qdm->m;
    gis_errmodel_slow slow;
    gis_errmodel_slow_terms(cfg, active, speed, dt_s, &slow);
    qd[GIS_G3][GIS_G3] += slow.q_g3;
    qd[GIS_G1][GIS_G1] += slow.q_g12;
    qd[GIS_G2][GIS_G2] += slow.q_g12;
    qd[GIS_F3][GIS_F3] += slow.q_f3;
    qd[GIS_EG][GIS_EG] += slow.q_eg;
#ifdef GIS_G3_SLOPE_STATE
    qd[GIS_G3][GIS_G3S] += slow.q_g3_g3s;
    qd[GIS_G3S][GIS_G3] += slow.q_g3_g3s;
    qd[GIS_G3S][GIS_G3S] += slow.q_g3s;
#endif
}
