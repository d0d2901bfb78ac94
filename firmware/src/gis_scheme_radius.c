/* The comparison scheme of the paper (docs/design.md §3, §3a): a 3D-INS, with the GNSS
 * radius as the measurement and, when the sensor specification gives it a σ, the
 * correlated (Gauss–Markov) part of the radius error as a state. */
#include "gis_scheme.h"

static void radius_active_states(const gis_config *cfg, unsigned char active[GIS_NX])
{
    active[GIS_DQ3] = 1;
    active[GIS_DP3] = 1;
    active[GIS_EG] = cfg->sensors.radius_gm_sigma > GIS_R(0.0);
}

/* q1 = q2 = 0, q3 = r̃, p1 = ω̃2 r̃, p2 = −ω̃1 r̃, p3 = ṙ̃; δq3 starts from the fix's σ (or
 * the radius spec), δp3 from the radius-rate spec. */
static void radius_start(gis_filter_impl *filter, const gis_input *in)
{
    const gis_sensor_spec *sn = &filter->cfg.sensors;
    gis_ins3d_state *s = &filter->ins.d3;
    gis_kf *kf = &filter->kf;
    const gis_real r_sigma = in->r_sigma > GIS_R(0.0) ? in->r_sigma : sn->radius_sigma;
    s->x[GIS_INS3_Q1] = GIS_R(0.0);
    s->x[GIS_INS3_Q2] = GIS_R(0.0);
    s->x[GIS_INS3_Q3] = in->r;
    s->x[GIS_INS3_P1] = in->w[1] * in->r;
    s->x[GIS_INS3_P2] = -in->w[0] * in->r;
    s->x[GIS_INS3_P3] = in->rdot;
    kf->p[GIS_DQ3][GIS_DQ3] = r_sigma * r_sigma;
    kf->p[GIS_DP3][GIS_DP3] = sn->rdot_sigma * sn->rdot_sigma;
}

/* The radius and its rate of the sample only enter the 3D equations' interpolation, not
 * their right-hand side (gis_ins.h): through a gap the last fix's are kept. */
static void radius_mechanise(gis_filter_impl *filter, const gis_input *in, const gis_real dw[3],
                      gis_real dt, gis_ins_sample *b)
{
    (void)dw;
    b->r = in->has_gnss ? in->r : filter->prev.r;
    b->rdot = in->has_gnss ? in->rdot : filter->prev.rdot;
    gis_ins3d_propagate(filter->ins.d3.x, &filter->prev, b, dt);
}

static void radius_computed_qp(const gis_filter_impl *filter, const gis_real w[3], gis_real q[3],
                        gis_real p[3])
{
    const gis_ins3d_state *s = &filter->ins.d3;
    int i;
    (void)w;
    for (i = 0; i < 3; ++i) {
        q[i] = s->x[GIS_INS3_Q1 + i];
        p[i] = s->x[GIS_INS3_P1 + i];
    }
}

static void radius_align_point(const gis_filter_impl *filter, gis_real *r, gis_real p[2])
{
    const gis_ins3d_state *s = &filter->ins.d3;
    *r = s->x[GIS_INS3_Q3];
    p[0] = s->x[GIS_INS3_P1];
    p[1] = s->x[GIS_INS3_P2];
}

/* v = −ε: the radius spec's white error (docs/design.md §3a). */
static gis_real radius_measurement_variance(const gis_errmodel_point *pt,
                                     const gis_sensor_spec *sensors)
{
    (void)pt;
    return sensors->radius_sigma * sensors->radius_sigma;
}

static gis_real radius_measurement(const gis_filter_impl *filter, const gis_input *in,
                            const gis_real dw[3], gis_real h[GIS_NX], gis_real *z)
{
    const gis_errmodel_point *pt = &filter->point;
    const gis_real *q = pt->q;
    const gis_real rq = gis_sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    int i;
    (void)dw;
    for (i = 0; i < GIS_NX; ++i) {
        h[i] = GIS_R(0.0);
    }
    /* δJ = |q̂| − J̃ ≈ (q/|q|)·δq − ε_gm − ε_white (docs/design.md §3a) */
    h[GIS_DQ1] = q[0] / rq;
    h[GIS_DQ2] = q[1] / rq;
    h[GIS_DQ3] = q[2] / rq;
    h[GIS_EG] = filter->kf.active[GIS_EG] ? GIS_R(-1.0) : GIS_R(0.0);
    *z = rq - in->r;
    if (in->r_sigma > GIS_R(0.0)) {
        return in->r_sigma * in->r_sigma;
    }
    return radius_measurement_variance(pt, &filter->cfg.sensors);
}

static void radius_correct(gis_filter_impl *filter)
{
    const gis_real *x = filter->kf.x;
    gis_ins3d_state *s = &filter->ins.d3;
    int i;
    for (i = 0; i < 3; ++i) {
        s->x[GIS_INS3_Q1 + i] -= x[GIS_DQ1 + i];
        s->x[GIS_INS3_P1 + i] -= x[GIS_DP1 + i];
    }
}

/* Nothing carries over: the radius comes with every fix, and the 3D-INS through gaps. */
static void radius_end_epoch(gis_filter_impl *filter, const gis_input *in, const gis_real dw[3],
                      const gis_real q[3], const gis_real p[3])
{
    (void)filter;
    (void)in;
    (void)dw;
    (void)q;
    (void)p;
}

static int radius_block_predict(const unsigned char active[GIS_NX])
{
    (void)active;
    return 0;
}

static void radius_system_matrix(const gis_errmodel_point *pt, const gis_config *cfg, gis_matrix *am)
{
    /* δq̇ = −ω×δq + δp ;  δṗ = Γ δq − ω×δp − g + f  (linearised eq. 1) */
    static const int qrow[3] = {GIS_DQ1, GIS_DQ2, GIS_DQ3};
    static const int prow[3] = {GIS_DP1, GIS_DP2, GIS_DP3};
    static const int grow[3] = {GIS_G1, GIS_G2, GIS_G3};
    gis_real (*const a)[GIS_NX] = am->m;
    const gis_real *w = pt->w;
    int i;
    int j;
    gis_errmodel_clear(am);
    for (i = 0; i < 3; ++i) {
        a[qrow[i]][prow[i]] = GIS_R(1.0);
        a[prow[i]][grow[i]] = GIS_R(-1.0);
        for (j = 0; j < 3; ++j) {
            a[prow[i]][qrow[j]] = pt->gamma[i][j];
        }
    }
    /* −ω× as a matrix: rows (0, ω3, −ω2), (−ω3, 0, ω1), (ω2, −ω1, 0) */
    for (i = 0; i < 2; ++i) {
        const int *rows = i == 0 ? qrow : prow;
        a[rows[0]][rows[1]] = w[2];
        a[rows[0]][rows[2]] = -w[1];
        a[rows[1]][rows[0]] = -w[2];
        a[rows[1]][rows[2]] = w[0];
        a[rows[2]][rows[0]] = w[1];
        a[rows[2]][rows[1]] = -w[0];
    }
    a[GIS_DP3][GIS_F3] = GIS_R(1.0);
    /* docs/design.md §3a: ε̇_gm = −ε_gm/τ + w */
    a[GIS_EG][GIS_EG] = -GIS_R(1.0) / cfg->sensors.radius_gm_tau;
    gis_errmodel_system_slow(cfg, pt, am);
}

static void radius_process_noise(const gis_errmodel_point *pt, const gis_config *cfg,
                          const unsigned char active[GIS_NX], gis_real dt_s, gis_matrix *qd)
{
    const gis_sensor_spec *sn = &cfg->sensors;
    const gis_real dt2 = dt_s * dt_s;
    gis_errmodel_noise_inertial(pt, sn, active, dt_s, qd);
    /* the white part of f3: δṗ3 += f3, with its share that grows with the horizontal
     * acceleration (σ² = σ_v² + c² |f_h + g_h|², docs/design.md §11b) */
    qd->m[GIS_DP3][GIS_DP3] += sn->accel_v_sigma * sn->accel_v_sigma * dt2;
    qd->m[GIS_DP3][GIS_DP3] += sn->accel_v_coupling * sn->accel_v_coupling * pt->fh2 * dt2;
    gis_errmodel_noise_slow(cfg, active, pt->speed, dt_s, qd);
}

const gis_scheme_ops gis_scheme_radius_3d = {
    .active_states = radius_active_states,
    .start = radius_start,
    .mechanise = radius_mechanise,
    .computed_qp = radius_computed_qp,
    .align_point = radius_align_point,
    .measurement = radius_measurement,
    .correct = radius_correct,
    .end_epoch = radius_end_epoch,
    .block_predict = radius_block_predict,
    .system = radius_system_matrix,
    .process_noise = radius_process_noise,
    .measurement_variance = radius_measurement_variance,
};
