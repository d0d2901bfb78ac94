#include "gis/gis_filter.h"

#include <stddef.h>

#include "gis/gis_field.h"
#include "gis_filter_impl.h"
#include "gis_lag_hooks.h"
#include "gis_scheme.h"

/* The caller's storage holds the implementation, with at most GIS_FILTER_SLACK bytes to
 * spare, so that the size gis_filter.h states (and README quotes) is the library's own:
 * a change of the implementation that breaks either bound stops the build (an array of
 * negative size in gis_filter_init). */
#define GIS_FILTER_SLACK 16u
#define GIS_FILTER_FITS                                                                    \
    (sizeof(gis_filter_impl) <= sizeof(gis_filter) &&                                      \
     sizeof(gis_filter) - sizeof(gis_filter_impl) <= GIS_FILTER_SLACK)

/* Time constant of the low-pass applied to differenced ω when ω̇ is not in the stream:
 * the difference of white gyro noise grows as 1/dt, the true ω̇ varies over minutes. */
#define DW_LOWPASS_TAU_S 2.0

static int finite3(const gis_real v[3])
{
    return gis_isfinite(v[0]) && gis_isfinite(v[1]) && gis_isfinite(v[2]);
}

static int within3(const gis_real v[3], gis_real bound)
{
    return gis_fabs(v[0]) <= bound && gis_fabs(v[1]) <= bound && gis_fabs(v[2]) <= bound;
}

/* The epoch's GNSS horizontal velocity is used: configured first, so that a caller who never
 * sets vh (the paper's inputs) has has_vh never read. */
static int uses_vh(const gis_filter_impl *filter, const gis_input *in)
{
    return filter->cfg.sensors.gnss_vh_sigma > GIS_R(0.0) && in->has_gnss && in->has_vh;
}

/* Every range of input_fault at once, each written so that a NaN fails it (a comparison
 * with a NaN is false) and an infinity exceeds it. When it holds, every value is finite
 * too, so the epoch of valid inputs (all of them in flight) skips input_fault's tests one
 * by one, which only name the fault. */
static int all_in_range(const gis_filter_impl *filter, const gis_input *in)
{
    const gis_real half_pi = GIS_R(0.5 * 3.14159265358979323846);
    return gis_time_valid(in->t) && within3(in->f, GIS_R(GIS_MAX_SPECIFIC_FORCE)) && within3(in->w, GIS_R(GIS_MAX_RATE)) &&
           (!in->has_dw || within3(in->dw, GIS_R(GIS_MAX_RATE_DERIVATIVE))) &&
           (!in->has_gnss ||
            (in->r >= GIS_R(GIS_MIN_RADIUS) && in->r <= GIS_R(GIS_MAX_RADIUS) &&
             gis_fabs(in->rdot) <= GIS_R(GIS_MAX_RDOT) && gis_fabs(in->rddot) <= GIS_R(GIS_MAX_RDDOT) &&
             gis_fabs(in->lat) <= half_pi && in->r_sigma >= GIS_R(0.0) &&
             in->r_sigma <= GIS_R(GIS_MAX_RADIUS_SIGMA))) &&
           (!uses_vh(filter, in) || (gis_fabs(in->vh[0]) <= GIS_R(GIS_MAX_VH) &&
                                     gis_fabs(in->vh[1]) <= GIS_R(GIS_MAX_VH)));
}

/* Which check an epoch's values fail (all_in_range did not hold): a non-finite value first,
 * then one out of its range. */
static gis_status input_fault(const gis_filter_impl *filter, const gis_input *in)
{
    if (!gis_isfinite(in->t.frac) || !finite3(in->f) || !finite3(in->w) ||
        (in->has_dw && !finite3(in->dw))) {
        return GIS_ERR_NONFINITE;
    }
    if (in->has_gnss && (!gis_isfinite(in->r) || !gis_isfinite(in->rdot) ||
                         !gis_isfinite(in->rddot) || !gis_isfinite(in->lat) ||
                         !gis_isfinite(in->r_sigma))) {
        return GIS_ERR_NONFINITE;
    }
    if (uses_vh(filter, in) && (!gis_isfinite(in->vh[0]) || !gis_isfinite(in->vh[1]))) {
        return GIS_ERR_NONFINITE;
    }
    /* finite, so out of a range */
    return GIS_ERR_RANGE;
}

/* Every check on one epoch's inputs, before anything is changed; dt_s, the step from the
 * previous epoch (s), for an initialised filter. */
static gis_status check_input(const gis_filter_impl *filter, const gis_input *in, gis_real *dt_s)
{
    if (!all_in_range(filter, in)) {
        return input_fault(filter, in);
    }
    if (filter->initialised) {
        const gis_real dt = gis_time_diff(in->t, filter->t_prev);
        if (!(dt > GIS_R(0.0)) || dt > filter->cfg.dt_max) {
            return GIS_ERR_TIME;
        }
        *dt_s = dt;
    } else if (!in->has_gnss) {
        return GIS_ERR_NOT_INITIALISED;
    } else {
        /* the first epoch, with GNSS: it initialises the filter */
    }
    return GIS_OK;
}

gis_status gis_filter_init(gis_filter *storage, const gis_config *cfg)
{
    gis_filter_impl *filter;
    gis_status st;
    (void)sizeof(char[GIS_FILTER_FITS ? 1 : -1]);
    if (storage == NULL || cfg == NULL) {
        return GIS_ERR_NULL;
    }
    st = gis_config_check(cfg);
    if (st != GIS_OK) {
        return st;
    }
    filter = gis_impl(storage);
    filter->cfg = *cfg;
    filter->initialised = 0;
    filter->rejects_in_row = 0;
    return GIS_OK;
}

/* Along-track ground speed from the platform rate (docs/design.md §3: ω = transport + Earth rate):
 * v_E = (ω2 − Ω cos φ) r, v_N = −ω1 r. */
static gis_real ground_speed(const gis_real w[3], gis_real r, gis_real cos_lat, gis_real floor_v)
{
    const gis_real ve = (w[1] - GIS_R(GIS_EARTH_RATE) * cos_lat) * r;
    const gis_real vn = -w[0] * r;
    const gis_real v = gis_sqrt(ve * ve + vn * vn);
    return v > floor_v ? v : floor_v;
}

/* sin and cos of the GNSS latitude, exactly, kept as the anchor of set_latitude. */
static void anchor_latitude(gis_filter_impl *filter, gis_real lat)
{
    filter->lat_anchor = lat;
    filter->sin_anchor = gis_sin(lat);
    filter->cos_anchor = gis_cos(lat);
    filter->sin_lat = filter->sin_anchor;
    filter->cos_lat = filter->cos_anchor;
}

/* sin and cos of the latitude by the angle-sum formula from the anchor, with the series
 * of sin δ and cos δ to δ³ and δ⁴: for |δ| ≤ 1e-3 rad (6 km) their first omitted terms,
 * δ⁵/120 and δ⁶/720, are below 1e-16, so the result is the library's to rounding, at a
 * tenth of its cost; beyond that the anchor moves (exact sin and cos again). */
static void set_latitude(gis_filter_impl *filter, gis_real lat)
{
    const gis_real d = lat - filter->lat_anchor;
    if (gis_fabs(d) > GIS_R(1e-3)) {
        anchor_latitude(filter, lat);
    } else {
        const gis_real d2 = d * d;
        const gis_real sd = d * (GIS_R(1.0) - d2 / GIS_R(6.0));
        const gis_real cd = GIS_R(1.0) - GIS_R(0.5) * d2 * (GIS_R(1.0) - d2 / GIS_R(12.0));
        filter->sin_lat = filter->sin_anchor * cd + filter->cos_anchor * sd;
        filter->cos_lat = filter->cos_anchor * cd - filter->sin_anchor * sd;
    }
}

static void start(gis_filter_impl *filter, const gis_scheme_ops *scheme, const gis_input *in)
{
    const gis_config *cfg = &filter->cfg;
    const gis_sensor_spec *sn = &cfg->sensors;
    gis_kf *kf = &filter->kf;
    gis_real p_sigma = cfg->p_sigma0;
    int i;
    int j;
    anchor_latitude(filter, in->lat);
    for (i = 0; i < 3; ++i) {
        filter->w_prev[i] = in->w[i];
        filter->dw_est[i] = in->has_dw ? in->dw[i] : GIS_R(0.0);
    }
    if (!(p_sigma > GIS_R(0.0))) {
        /* one gyro sample's error times r, and the radius error times ω, set p at start */
        const gis_real wn = gis_sqrt(in->w[0] * in->w[0] + in->w[1] * in->w[1]);
        const gis_real a = sn->gyro_sigma * in->r;
        const gis_real b = wn * sn->radius_sigma;
        p_sigma = gis_sqrt(a * a + b * b);
        if (!(p_sigma > GIS_R(1e-6))) {
            p_sigma = GIS_R(1e-6);
        }
    }
    gis_scheme_active(cfg, kf->active);
    gis_kf_activate(kf);
    {
        /* no prediction at the initialising epoch: its model reads as zeros, not as stale
         * or indeterminate memory */
        static const gis_predict2d identity = {0};
        filter->model2d = identity;
    }
    filter->block_predict = scheme->block_predict(kf->active);
    for (i = 0; i < GIS_NX; ++i) {
        kf->x[i] = GIS_R(0.0);
        for (j = 0; j < GIS_NX; ++j) {
            kf->p[i][j] = GIS_R(0.0);
        }
    }
    kf->p[GIS_DQ1][GIS_DQ1] = cfg->q_sigma0 * cfg->q_sigma0;
    kf->p[GIS_DQ2][GIS_DQ2] = cfg->q_sigma0 * cfg->q_sigma0;
    kf->p[GIS_DP1][GIS_DP1] = p_sigma * p_sigma;
    kf->p[GIS_DP2][GIS_DP2] = p_sigma * p_sigma;
    /* the INS state of the scheme, and the priors of the states only it has */
    scheme->start(filter, in);
    if (kf->active[GIS_EG]) {
        kf->p[GIS_EG][GIS_EG] = sn->radius_gm_sigma * sn->radius_gm_sigma;
    }
    if (cfg->anomaly.estimate_g12) {
        kf->p[GIS_G1][GIS_G1] = cfg->anomaly.g12_sigma0 * cfg->anomaly.g12_sigma0;
        kf->p[GIS_G2][GIS_G2] = cfg->anomaly.g12_sigma0 * cfg->anomaly.g12_sigma0;
    }
    kf->p[GIS_G3][GIS_G3] = cfg->anomaly.g3_sigma0 * cfg->anomaly.g3_sigma0;
    kf->p[GIS_F3][GIS_F3] = cfg->anomaly.f3_sigma0 * cfg->anomaly.f3_sigma0;
#ifdef GIS_G3_SLOPE_STATE
    if (kf->active[GIS_G3S]) {
        kf->p[GIS_G3S][GIS_G3S] = cfg->anomaly.g3s_sigma0 * cfg->anomaly.g3s_sigma0;
    }
#endif
    filter->speed = ground_speed(in->w, in->r, filter->cos_lat, cfg->anomaly.min_speed);
    filter->rejects_in_row = 0;
    filter->t_start = in->t;
    filter->initialised = 1;
}

static void mechanise(gis_filter_impl *filter, const gis_scheme_ops *scheme, const gis_input *in,
                      const gis_real dw[3], gis_real dt)
{
    gis_ins_sample b;
    int i;
    if (in->has_gnss) {
        set_latitude(filter, in->lat);
    }
    for (i = 0; i < 3; ++i) {
        b.f[i] = in->f[i];
        b.w[i] = in->w[i];
    }
    b.sin_lat = filter->sin_lat;
    b.cos_lat = filter->cos_lat;
    scheme->mechanise(filter, in, dw, dt, &b);
    filter->prev = b;
}

static void remember_sample(gis_filter_impl *filter, const gis_input *in)
{
    int i;
    for (i = 0; i < 3; ++i) {
        filter->prev.f[i] = in->f[i];
        filter->prev.w[i] = in->w[i];
    }
    filter->prev.r = in->r;
    filter->prev.rdot = in->rdot;
    filter->prev.sin_lat = filter->sin_lat;
    filter->prev.cos_lat = filter->cos_lat;
}

/* Closed loop: subtract the estimated errors from the mechanisation, zero them. */
static void correct_mechanisation(gis_filter_impl *filter, const gis_scheme_ops *scheme)
{
    gis_real *x = filter->kf.x;
    int k;
    for (k = 0; k < 6; ++k) {
        filter->correction[k] += x[GIS_DQ1 + k];
    }
    scheme->correct(filter);
    for (k = GIS_DQ1; k <= GIS_DP3; ++k) {
        x[k] = GIS_R(0.0);
    }
}

/* The update with the smoother's snapshots moved too; its scratch (P h from the filter's
 * update) is the smoother's own (gis_lag), so that the stack of an epoch is the same with
 * or without one. */
GIS_NEVER_INLINE void update_lagged(gis_filter_impl *filter, gis_lag *lag, const gis_real h[GIS_NX],
                                    gis_real z, gis_real r, int force, gis_kf_update_result *res)
{
    gis_kf_update_scalar(&filter->kf, h, z, r, filter->cfg.gate_sigma, force, res, lag->u);
    if (res->outcome == GIS_KF_ACCEPTED) {
        gis_lag_update(lag, &filter->kf, h, res->innovation, res->s);
    }
}

/* One scalar update of the filter (gis_kf_update_scalar), and of the fixed-lag smoother's
 * open snapshots when the epoch is stepped with one (lag not NULL, gis/gis_lag.h). */
GIS_ALWAYS_INLINE void update(gis_filter_impl *filter, gis_lag *lag, const gis_real h[GIS_NX],
                              gis_real z, gis_real r, int force, gis_kf_update_result *res)
{
    if (lag != NULL && lag->count > lag->closed) {
        update_lagged(filter, lag, h, z, r, force, res);
    } else {
        gis_kf_update_scalar(&filter->kf, h, z, r, filter->cfg.gate_sigma, force, res, NULL);
    }
}

/* The conditioning (gis_kf_condition) with the smoother's snapshots scaled where a variance
 * was capped (rare: the factors go to the smoother's own storage, gis_lag). */
GIS_NEVER_INLINE void condition_lagged(gis_filter_impl *filter, gis_lag *lag)
{
    if (gis_kf_condition(&filter->kf, filter->cfg.var_floor, filter->cfg.var_cap, lag->cap_scale) > 0) {
        gis_lag_condition(lag, &filter->kf);
    }
}

/* The GNSS horizontal velocity, one scalar update per axis (docs/design.md §11b):
 * z = p_i − ṽ_i with δp_i = p_i − p_i,true, so H = e(δp_i) and R = gnss_vh_sigma². The
 * gate applies as to the radius; the flags report the radius update only. */
static void velocity_updates(gis_filter_impl *filter, gis_lag *lag, const gis_scheme_ops *scheme,
                             const gis_input *in, gis_real h[GIS_NX], gis_output *out)
{
    const gis_real s = filter->cfg.sensors.gnss_vh_sigma;
    gis_real q[3];
    gis_real p[3];
    gis_kf_update_result res;
    int axis;
    int i;
    for (axis = 0; axis < 2; ++axis) {
        scheme->computed_qp(filter, in->w, q, p);
        for (i = 0; i < GIS_NX; ++i) {
            h[i] = GIS_R(0.0);
        }
        h[GIS_DP1 + axis] = GIS_R(1.0);
        update(filter, lag, h, p[axis] - in->vh[axis], s * s, 0, &res);
        /* reported for the host's likelihood of the noise figures (README "Sensor noise
         * from the line"); S > 0 as R = gnss_vh_sigma² > 0 here */
        out->vh_innovation[axis] = res.innovation;
        out->vh_innovation_sigma[axis] = res.s > GIS_R(0.0) ? gis_sqrt(res.s) : GIS_R(0.0);
        if (res.outcome == GIS_KF_ACCEPTED) {
            correct_mechanisation(filter, scheme);
        }
    }
}

/* The estimate of this epoch from the corrected state, with q and p the scheme's computed
 * position and momentum (m, m/s) at it. */
static void fill_output(const gis_filter_impl *filter, const gis_input *in, const gis_real q[3],
                        const gis_real p[3], gis_output *out)
{
    const gis_kf *kf = &filter->kf;
    int i;
    out->t = in->t;
    for (i = 0; i < 3; ++i) {
        const int gi = GIS_G1 + i;
        const int qi = GIS_DQ1 + i;
        const int pi = GIS_DP1 + i;
        out->g[i] = kf->x[gi];
        out->g_sigma[i] = kf->active[gi] ? gis_sqrt(kf->p[gi][gi]) : GIS_R(0.0);
        out->q[i] = q[i] - kf->x[qi];
        out->p[i] = p[i] - kf->x[pi];
        out->q_sigma[i] = kf->active[qi] ? gis_sqrt(kf->p[qi][qi]) : GIS_R(0.0);
        out->p_sigma[i] = kf->active[pi] ? gis_sqrt(kf->p[pi][pi]) : GIS_R(0.0);
    }
    out->f3 = kf->x[GIS_F3];
    out->f3_sigma = gis_sqrt(kf->p[GIS_F3][GIS_F3]);
    out->tilt[0] = out->q[0] / out->q[2];
    out->tilt[1] = out->q[1] / out->q[2];
}

/* Level-platform alignment (start-up window): the paper's initial condition
 * p1 = ω̃2 r̃, p2 = −ω̃1 r̃ (docs/design.md §3) held as two scalar measurements of δp with the
 * noise of one gyro and one radius sample, so that the initial momentum error averages
 * down instead of being frozen in from the first sample. Ideal-platform assumption, as
 * the paper's own initialisation; only during cfg.align_s after (re)initialisation. */
static void align(gis_filter_impl *filter, gis_lag *lag, const gis_scheme_ops *scheme,
                  const gis_input *in, gis_real h[GIS_NX])
{
    const gis_sensor_spec *sn = &filter->cfg.sensors;
    gis_real r;
    gis_real p[2];
    gis_kf_update_result res;
    int axis;
    int i;
    scheme->align_point(filter, &r, p);
    for (axis = 0; axis < 2; ++axis) {
        const int state = axis == 0 ? GIS_DP1 : GIS_DP2;
        const gis_real ideal = axis == 0 ? in->w[1] * r : -in->w[0] * r;
        const gis_real w_other = axis == 0 ? in->w[1] : in->w[0];
        const gis_real var = sn->gyro_sigma * sn->gyro_sigma * r * r +
                             w_other * w_other * sn->radius_sigma * sn->radius_sigma;
        gis_real r_now;
        if (axis > 0) {
            /* the momentum as the first axis's correction left it (r stays the epoch's) */
            scheme->align_point(filter, &r_now, p);
        }
        for (i = 0; i < GIS_NX; ++i) {
            h[i] = GIS_R(0.0);
        }
        h[state] = GIS_R(1.0);
        update(filter, lag, h, p[axis] - ideal, var, 0, &res);
        /* not accepted only for a momentum error beyond the gate (5σ of one gyro sample,
         * 0.15 m/s) at start-up, which no test flight has: the epoch then keeps its p */
        if (res.outcome == GIS_KF_ACCEPTED) {
            correct_mechanisation(filter, scheme);
        }
    }
}

/* The linearisation point of this epoch: the computed state after the mechanisation,
 * the measured rate and the normal field there (gravity and gradient). */
GIS_ALWAYS_INLINE void set_point(gis_filter_impl *filter, const gis_scheme_ops *scheme, const gis_input *in)
{
    gis_errmodel_point *pt = &filter->point;
    int i;
    scheme->computed_qp(filter, in->w, pt->q, pt->p);
    for (i = 0; i < 3; ++i) {
        pt->w[i] = in->w[i];
    }
    gis_field_platform(pt->q, filter->sin_lat, filter->cos_lat, pt->g, pt->gamma);
    /* the horizontal acceleration f + g (the normal field's horizontal part in the
     * geocentric axes, 0.03 m/s², is not a manoeuvre) */
    {
        const gis_real a1 = in->f[0] + pt->g[0];
        const gis_real a2 = in->f[1] + pt->g[1];
        pt->fh2 = a1 * a1 + a2 * a2;
    }
}

/* x ← Φ x, P ← Φ P Φᵀ + Q over dt: in the block form of gis_predict2d.h where the scheme
 * says it holds, on the whole layout from the scheme's model otherwise. */
static void predict(gis_filter_impl *filter, gis_lag *lag, const gis_scheme_ops *scheme,
                    gis_real dt)
{
    const gis_errmodel_point *pt = &filter->point;
    if (filter->block_predict) {
        gis_predict2d_model(pt, &filter->cfg, filter->kf.active, dt, &filter->model2d);
        gis_predict2d_apply(&filter->model2d, &filter->kf, &filter->work);
        if (lag != NULL) {
            gis_lag_carry_block(lag, &filter->kf, &filter->model2d);
        }
    } else {
        scheme->system(pt, &filter->cfg, &filter->work_a);
        gis_errmodel_transition(&filter->work_a, filter->kf.active, dt, &filter->work_phi,
                                &filter->work);
        scheme->process_noise(pt, &filter->cfg, filter->kf.active, dt, &filter->work_q);
        gis_kf_predict(&filter->kf, &filter->work_phi, &filter->work_q, &filter->work);
        if (lag != NULL) {
            gis_lag_carry(lag, &filter->kf, &filter->work_phi);
        }
    }
}

/* The epoch of gis_filter_step, with the fixed-lag smoother's share when lag is not NULL. */
static gis_status step(gis_filter *storage, gis_lag *lag, const gis_input *in, gis_output *out)
{
    gis_filter_impl *filter;
    const gis_scheme_ops *scheme;
    gis_status st;
    gis_errmodel_point *pt;
    gis_real dw[3];
    gis_real h[GIS_NX];
    gis_real q[3];
    gis_real p[3];
    gis_real z = GIS_R(0.0);
    gis_real dt = GIS_R(0.0);
    gis_real r_var;
    gis_kf_update_result res;
    unsigned flags = 0u;
    int i;
    if (storage == NULL || in == NULL || out == NULL) {
        return GIS_ERR_NULL;
    }
    filter = gis_impl(storage);
    scheme = gis_scheme_ops_of(filter->cfg.scheme);
    st = check_input(filter, in, &dt);
    if (st != GIS_OK) {
        return st;
    }
    pt = &filter->point;
    for (i = 0; i < 6; ++i) {
        filter->correction[i] = GIS_R(0.0);
    }
    if (in->has_gnss) {
        flags |= GIS_FLAG_GNSS;
    }
    if (!filter->initialised) {
        start(filter, scheme, in);
        if (lag != NULL) {
            gis_lag_restart(lag);
        }
        remember_sample(filter, in);
        flags |= GIS_FLAG_INIT;
        for (i = 0; i < 3; ++i) {
            dw[i] = filter->dw_est[i];
        }
        set_point(filter, scheme, in);
        pt->speed = filter->speed;
    } else {
        const gis_real alpha = dt / (dt + GIS_R(DW_LOWPASS_TAU_S));
        for (i = 0; i < 3; ++i) {
            if (in->has_dw) {
                filter->dw_est[i] = in->dw[i];
            } else {
                const gis_real d = (in->w[i] - filter->w_prev[i]) / dt;
                filter->dw_est[i] += alpha * (d - filter->dw_est[i]);
            }
            filter->w_prev[i] = in->w[i];
            dw[i] = filter->dw_est[i];
        }
        mechanise(filter, scheme, in, dw, dt);
        set_point(filter, scheme, in);
        filter->speed = ground_speed(in->w, pt->q[2], filter->cos_lat, filter->cfg.anomaly.min_speed);
        pt->speed = filter->speed;
        predict(filter, lag, scheme, dt);
    }
    filter->t_prev = in->t;
    out->innovation = GIS_R(0.0);
    out->innovation_sigma = GIS_R(0.0);
    out->nis = GIS_R(-1.0);
    for (i = 0; i < 2; ++i) {
        out->vh_innovation[i] = GIS_R(0.0);
        out->vh_innovation_sigma[i] = GIS_R(0.0);
    }
    if (in->has_gnss) {
        int force = 0;
        if (filter->cfg.gate_max_rejects > 0 &&
            filter->rejects_in_row >= filter->cfg.gate_max_rejects) {
            force = 1;
        }
        r_var = scheme->measurement(filter, in, dw, h, &z);
        update(filter, lag, h, z, r_var, force, &res);
        out->innovation = res.innovation;
        /* S > 0 whenever R > 0, which gis_config_check ensures for both schemes: the 0 is
         * for a refused update's report only */
        out->innovation_sigma = res.s > GIS_R(0.0) ? gis_sqrt(res.s) : GIS_R(0.0);
        out->nis = res.nis;
        if (res.outcome == GIS_KF_ACCEPTED) {
            flags |= GIS_FLAG_UPDATED;
            if (force) {
                flags |= GIS_FLAG_FORCED;
            }
            filter->rejects_in_row = 0;
            correct_mechanisation(filter, scheme);
        } else if (res.outcome == GIS_KF_GATED) {
            flags |= GIS_FLAG_GATED;
            filter->rejects_in_row += 1;
        } else {
            /* the covariance safeguard (a variance would turn negative, S not positive or a
             * non-finite innovation): not reached by valid inputs in double precision, kept
             * for the single-precision build and for corrupted memory */
            flags |= GIS_FLAG_REFUSED;
        }
    }
    if (gis_time_diff(in->t, filter->t_start) < filter->cfg.align_s) {
        align(filter, lag, scheme, in, h);
    }
    if (uses_vh(filter, in)) {
        /* the third update of the epoch, after the radius and the level-platform
         * pseudo-measurement (align); h is their scratch row */
        velocity_updates(filter, lag, scheme, in, h, out);
    }
    if (lag != NULL) {
        condition_lagged(filter, lag);
    } else {
        (void)gis_kf_condition(&filter->kf, filter->cfg.var_floor, filter->cfg.var_cap, NULL);
    }
    /* the corrected computed state, for what the scheme carries over and for the output */
    scheme->computed_qp(filter, in->w, q, p);
    scheme->end_epoch(filter, in, dw, q, p);
    /* defensive: every input was checked finite and in range, and no test (nor the fuzzer)
     * has reached this; if it ever happens the filter restarts rather than report NaN */
    if (!gis_kf_is_finite(&filter->kf)) {
        filter->initialised = 0;
        return GIS_ERR_NUMERIC;
    }
    fill_output(filter, in, q, p, out);
    out->flags = flags;
    return GIS_OK;
}

gis_status gis_filter_step(gis_filter *filter, const gis_input *in, gis_output *out)
{
    return step(filter, NULL, in, out);
}

gis_status gis_filter_step_lagged(gis_filter *filter, gis_lag *lag, const gis_input *in,
                                  gis_output *out)
{
    return step(filter, lag, in, out);
}

void gis_filter_last_model(const gis_filter *storage, gis_filter_model *model)
{
    const gis_filter_impl *filter = gis_impl_const(storage);
    int i;
    if (filter->block_predict) {
        gis_predict2d_expand(&filter->model2d, &model->phi, &model->q);
    } else {
        model->phi = filter->work_phi;
        model->q = filter->work_q;
    }
    for (i = 0; i < 6; ++i) {
        model->correction[i] = filter->correction[i];
    }
}

void gis_filter_get_state(const gis_filter *storage, gis_filter_state *state)
{
    const gis_filter_impl *filter = gis_impl_const(storage);
    int i;
    int j;
    for (i = 0; i < GIS_NX; ++i) {
        state->x[i] = filter->kf.x[i];
        state->active[i] = filter->kf.active[i];
        for (j = 0; j < GIS_NX; ++j) {
            state->p.m[i][j] = filter->kf.p[i][j];
        }
    }
    state->initialised = filter->initialised;
    state->t_last = filter->t_prev;
}

gis_status gis_filter_active_states(const gis_config *cfg, unsigned char active[GIS_NX])
{
    if (cfg == NULL || active == NULL) {
        return GIS_ERR_NULL;
    }
    if (gis_scheme_ops_of(cfg->scheme) == NULL) {
        return GIS_ERR_CONFIG;
    }
    gis_scheme_active(cfg, active);
    return GIS_OK;
}
