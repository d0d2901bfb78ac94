/* The paper's scheme (docs/design.md §3): a 2D-INS for the horizontal channels, the GNSS
 * radius and its rate as the vertical one, and the D'Alembert residual (paper eq. 2) as
 * the measurement. δq3 and δp3 are not states here: the radius errors ε, ε1 enter as
 * noise. */
#include "gis_scheme.h"

#include "gis/gis_field.h"
#include "gis_dalembert.h"
#include "gis_predict2d.h"

static void dalembert_active_states(const gis_config *cfg, unsigned char active[GIS_NX])
{
    (void)cfg;
    /* δq3 = ε and δp3 enter the 2D scheme only as noise */
    active[GIS_DQ3] = 0;
    active[GIS_DP3] = 0;
    active[GIS_EG] = 0;
}

/* docs/design.md §3: q1 = q2 = 0, p1 = ω̃2 r̃, p2 = −ω̃1 r̃; the vertical channel from the
 * fix. δq3 and δp3 have no prior: they are not states of the scheme. */
static void dalembert_start(gis_filter_impl *filter, const gis_input *in)
{
    gis_ins2d_state *s = &filter->ins.d2;
    s->x[GIS_INS2_Q1] = GIS_R(0.0);
    s->x[GIS_INS2_Q2] = GIS_R(0.0);
    s->x[GIS_INS2_P1] = in->w[1] * in->r;
    s->x[GIS_INS2_P2] = -in->w[0] * in->r;
    s->r = in->r;
    s->rdot = in->rdot;
    s->rddot = in->rddot;
}

/* r̈ from the D'Alembert balance z = 0 solved for r̈, with the anomaly and f3 estimates
 * (true G3 = normal + g3, true F3 = F̃3 − f3): carries the vertical channel through GNSS
 * gaps and between the GNSS epochs of a lower rate. */
GIS_ALWAYS_INLINE gis_real dalembert_balance_rddot(const gis_filter_impl *filter, const gis_real q[3],
                              const gis_real p[2], const gis_real w[3], const gis_real dw[3],
                              gis_real f3)
{
    gis_dalembert_in dz;
    gis_real g[3];
    gis_field_platform(q, filter->sin_lat, filter->cos_lat, g, 0);
    dz.q = q;
    dz.p = p;
    dz.w = w;
    dz.dw = dw;
    dz.rddot = GIS_R(0.0);
    dz.f3 = f3 - filter->kf.x[GIS_F3];
    dz.g3 = g[2] + filter->kf.x[GIS_G3];
    return -gis_dalembert_residual(&dz);
}

/* The same, not inlined: the gap path of the mechanisation calls it, so that its locals
 * stay out of the mechanisation's frame (the worst stack path), while the per-epoch
 * end_epoch has it inline. */
GIS_NEVER_INLINE gis_real dalembert_balance_rddot_call(const gis_filter_impl *filter, const gis_real q[3],
                                             const gis_real p[2], const gis_real w[3],
                                             const gis_real dw[3], gis_real f3)
{
    return dalembert_balance_rddot(filter, q, p, w, dw, f3);
}

static void dalembert_mechanise(gis_filter_impl *filter, const gis_input *in, const gis_real dw[3],
                      gis_real dt, gis_ins_sample *b)
{
    gis_ins2d_state *s = &filter->ins.d2;
    if (in->has_gnss) {
        b->r = in->r;
        b->rdot = in->rdot;
    } else {
        /* r̈ linear over the step between the previous epoch's balance and the balance
         * at the predicted radius with this epoch's F3 and ω (exact for linear r̈) */
        const gis_real a0 = s->rddot;
        gis_real q[3];
        gis_real a1;
        q[0] = s->x[GIS_INS2_Q1];
        q[1] = s->x[GIS_INS2_Q2];
        q[2] = s->r + s->rdot * dt + GIS_R(0.5) * a0 * dt * dt;
        a1 = dalembert_balance_rddot_call(filter, q, &s->x[GIS_INS2_P1], in->w, dw, in->f[2]);
        b->r = s->r + s->rdot * dt + (GIS_R(2.0) * a0 + a1) * dt * dt / GIS_R(6.0);
        b->rdot = s->rdot + GIS_R(0.5) * (a0 + a1) * dt;
    }
    gis_ins2d_propagate(s->x, &filter->prev, b, dt);
    s->r = b->r;
    s->rdot = b->rdot;
}

/* q3 is the vertical channel's radius, p3 = ṙ − ω2 q1 + ω1 q2 (docs/design.md §3). */
static void dalembert_computed_qp(const gis_filter_impl *filter, const gis_real w[3], gis_real q[3],
                        gis_real p[3])
{
    const gis_ins2d_state *s = &filter->ins.d2;
    q[0] = s->x[GIS_INS2_Q1];
    q[1] = s->x[GIS_INS2_Q2];
    q[2] = s->r;
    p[0] = s->x[GIS_INS2_P1];
    p[1] = s->x[GIS_INS2_P2];
    p[2] = s->rdot - w[1] * q[0] + w[0] * q[1];
}

static void dalembert_align_point(const gis_filter_impl *filter, gis_real *r, gis_real p[2])
{
    const gis_ins2d_state *s = &filter->ins.d2;
    *r = s->r;
    p[0] = s->x[GIS_INS2_P1];
    p[1] = s->x[GIS_INS2_P2];
}

static gis_real dalembert_measurement_variance(const gis_errmodel_point *pt,
                                     const gis_sensor_spec *sensors)
{
    /* v = ε2 + (ω1²+ω2²−Γ33) ε − f3_white (docs/design.md §3) */
    const gis_real c = pt->w[0] * pt->w[0] + pt->w[1] * pt->w[1] - pt->gamma[2][2];
    const gis_real v_r = c * sensors->radius_sigma;
    /* the white part of f3, with its share that grows with the horizontal
     * acceleration (σ² = σ_v² + c² |f_h + g_h|², docs/design.md §11b) */
    return sensors->rddot_sigma * sensors->rddot_sigma + v_r * v_r +
           sensors->accel_v_sigma * sensors->accel_v_sigma +
           sensors->accel_v_coupling * sensors->accel_v_coupling * pt->fh2;
}

/* The D'Alembert residual ẑ of eq. 2 at the linearisation point, and its row H. */
static gis_real dalembert_measurement(const gis_filter_impl *filter, const gis_input *in,
                            const gis_real dw[3], gis_real h[GIS_NX], gis_real *z)
{
    const gis_errmodel_point *pt = &filter->point;
    gis_dalembert_in dz;
    dz.q = pt->q;
    dz.p = pt->p;
    dz.w = in->w;
    dz.dw = dw;
    dz.rddot = in->rddot;
    dz.f3 = in->f[2];
    dz.g3 = pt->g[2];
    *z = gis_dalembert_residual(&dz);
    gis_dalembert_h_row(in->w, dw, pt->gamma[2], h);
    return dalembert_measurement_variance(pt, &filter->cfg.sensors);
}

static void dalembert_correct(gis_filter_impl *filter)
{
    const gis_real *x = filter->kf.x;
    gis_ins2d_state *s = &filter->ins.d2;
    s->x[GIS_INS2_Q1] -= x[GIS_DQ1];
    s->x[GIS_INS2_Q2] -= x[GIS_DQ2];
    s->x[GIS_INS2_P1] -= x[GIS_DP1];
    s->x[GIS_INS2_P2] -= x[GIS_DP2];
}

/* r̈ for the vertical channel until the next GNSS epoch, at the corrected state. */
static void dalembert_end_epoch(gis_filter_impl *filter, const gis_input *in, const gis_real dw[3],
                      const gis_real q[3], const gis_real p[3])
{
    filter->ins.d2.rddot = dalembert_balance_rddot(filter, q, p, in->w, dw, in->f[2]);
}

static void dalembert_system_matrix(const gis_errmodel_point *pt, const gis_config *cfg, gis_matrix *am)
{
    /* the kinematic block's states, in the order of its rows (gis_errmodel.h) */
    static const int k2d_state[GIS_K2D_N] = {GIS_DQ1, GIS_DQ2, GIS_DP1, GIS_DP2};
    gis_real (*const a)[GIS_NX] = am->m;
    gis_real ak[GIS_K2D_N][GIS_K2D_N];
    int i;
    int j;
    gis_errmodel_clear(am);
    gis_errmodel_kinematic_2d(pt, ak);
    for (i = 0; i < GIS_K2D_N; ++i) {
        for (j = 0; j < GIS_K2D_N; ++j) {
            a[k2d_state[i]][k2d_state[j]] = ak[i][j];
        }
    }
    a[GIS_DP1][GIS_G1] = GIS_R(-1.0);
    a[GIS_DP2][GIS_G2] = GIS_R(-1.0);
    gis_errmodel_system_slow(cfg, pt, am);
}

static void dalembert_process_noise(const gis_errmodel_point *pt, const gis_config *cfg,
                          const unsigned char active[GIS_NX], gis_real dt_s, gis_matrix *qd)
{
    const gis_sensor_spec *sn = &cfg->sensors;
    const gis_real *w = pt->w;
    const gis_real dt2 = dt_s * dt_s;
    gis_real b[GIS_NX];
    gis_errmodel_noise_inertial(pt, sn, active, dt_s, qd);
    /* ε on q3 = r̃: δq̇1 −ω2 ε, δq̇2 +ω1 ε, and through G(q): δṗ_i += Γ_i3 ε */
    gis_errmodel_clear_column(b);
    b[GIS_DQ1] = -w[1];
    b[GIS_DQ2] = w[0];
    b[GIS_DP1] = pt->gamma[0][2];
    b[GIS_DP2] = pt->gamma[1][2];
    gis_errmodel_add_column(qd, b, sn->radius_sigma * sn->radius_sigma * dt2, active);
    /* ε1 on p3: δṗ1 −ω2 ε1, δṗ2 +ω1 ε1 */
    gis_errmodel_clear_column(b);
    b[GIS_DP1] = -w[1];
    b[GIS_DP2] = w[0];
    gis_errmodel_add_column(qd, b, sn->rdot_sigma * sn->rdot_sigma * dt2, active);
    gis_errmodel_noise_slow(cfg, active, pt->speed, dt_s, qd);
}

const gis_scheme_ops gis_scheme_dalembert_2d = {
    .active_states = dalembert_active_states,
    .start = dalembert_start,
    .mechanise = dalembert_mechanise,
    .computed_qp = dalembert_computed_qp,
    .align_point = dalembert_align_point,
    .measurement = dalembert_measurement,
    .correct = dalembert_correct,
    .end_epoch = dalembert_end_epoch,
    .block_predict = gis_predict2d_applies,
    .system = dalembert_system_matrix,
    .process_noise = dalembert_process_noise,
    .measurement_variance = dalembert_measurement_variance,
};
