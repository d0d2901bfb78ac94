/* The strapdown front end (gis_strapdown.h; docs/design.md §11). */
#include "gis/gis_strapdown.h"

#include <stddef.h>

#include "gis/gis_config.h"
#include "gis/gis_field.h"

/* Below this angle (rad) the quaternion of a rotation vector is taken from its series to
 * the fourth order: the first term left out, a⁶/46080, is 2e-11 at 0.1 rad, under the
 * double's use here and far under the float's. */
#define SD_SERIES_MAX_ANGLE 0.1
/* Highest |latitude| (rad) the platform rate is formed at: tan φ grows without bound at
 * the pole, where an East-North-Up platform is undefined (89.5°). */
#define SD_MAX_LAT 1.5621
/* A heading-aid window closes at the first GNSS velocity at least its length after its
 * start, to this fraction of it: the epochs' times carry rounding (1e-15 s in double,
 * 6e-8 s in float), far below any GNSS interval. */
#define SD_AID_CLOSE (1.0 - 1e-6)

static void cross3(const gis_real a[3], const gis_real b[3], gis_real c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static gis_real dot3(const gis_real a[3], const gis_real b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* c = a ⊗ b (Hamilton, w x y z); c may not alias a or b. */
static void quat_mul(const gis_real a[4], const gis_real b[4], gis_real c[4])
{
    c[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    c[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    c[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    c[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* The quaternion of the rotation vector v: (cos(a/2), sin(a/2) v/a), a = |v|. */
static void quat_from_rotvec(const gis_real v[3], gis_real q[4])
{
    const gis_real a2 = dot3(v, v);
    gis_real c;
    gis_real s; /* sin(a/2)/a */
    int i;
    if (a2 < GIS_R(SD_SERIES_MAX_ANGLE * SD_SERIES_MAX_ANGLE)) {
        c = GIS_R(1.0) - a2 / GIS_R(8.0) + a2 * a2 / GIS_R(384.0);
        s = GIS_R(0.5) - a2 / GIS_R(48.0) + a2 * a2 / GIS_R(3840.0);
    } else {
        const gis_real a = gis_sqrt(a2);
        c = gis_cos(GIS_R(0.5) * a);
        s = gis_sin(GIS_R(0.5) * a) / a;
    }
    q[0] = c;
    for (i = 0; i < 3; ++i) {
        q[1 + i] = s * v[i];
    }
}

/* out = C(q) v, the body vector v in the quaternion's target axes. */
static void quat_rotate(const gis_real q[4], const gis_real v[3], gis_real out[3])
{
    /* v + 2w (u × v) + 2 u × (u × v), u the vector part */
    const gis_real u[3] = {q[1], q[2], q[3]};
    gis_real t[3];
    gis_real t2[3];
    int i;
    cross3(u, v, t);
    for (i = 0; i < 3; ++i) {
        t[i] *= GIS_R(2.0);
    }
    cross3(u, t, t2);
    for (i = 0; i < 3; ++i) {
        out[i] = v[i] + q[0] * t[i] + t2[i];
    }
}

static void quat_normalise(gis_real q[4])
{
    const gis_real n = gis_sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    int i;
    for (i = 0; i < 4; ++i) {
        q[i] /= n;
    }
}

/* Quaternion of a rotation matrix (Shepperd: from its largest diagonal combination). */
static void quat_from_dcm(gis_real c[3][3], gis_real q[4])
{
    const gis_real tr = c[0][0] + c[1][1] + c[2][2];
    gis_real s;
    if (tr >= c[0][0] && tr >= c[1][1] && tr >= c[2][2]) {
        s = GIS_R(2.0) * gis_sqrt(GIS_R(1.0) + tr);
        q[0] = GIS_R(0.25) * s;
        q[1] = (c[2][1] - c[1][2]) / s;
        q[2] = (c[0][2] - c[2][0]) / s;
        q[3] = (c[1][0] - c[0][1]) / s;
    } else if (c[0][0] >= c[1][1] && c[0][0] >= c[2][2]) {
        s = GIS_R(2.0) * gis_sqrt(GIS_R(1.0) + c[0][0] - c[1][1] - c[2][2]);
        q[0] = (c[2][1] - c[1][2]) / s;
        q[1] = GIS_R(0.25) * s;
        q[2] = (c[0][1] + c[1][0]) / s;
        q[3] = (c[0][2] + c[2][0]) / s;
    } else if (c[1][1] >= c[2][2]) {
        s = GIS_R(2.0) * gis_sqrt(GIS_R(1.0) + c[1][1] - c[0][0] - c[2][2]);
        q[0] = (c[0][2] - c[2][0]) / s;
        q[1] = (c[0][1] + c[1][0]) / s;
        q[2] = GIS_R(0.25) * s;
        q[3] = (c[1][2] + c[2][1]) / s;
    } else {
        s = GIS_R(2.0) * gis_sqrt(GIS_R(1.0) + c[2][2] - c[0][0] - c[1][1]);
        q[0] = (c[1][0] - c[0][1]) / s;
        q[1] = (c[0][2] + c[2][0]) / s;
        q[2] = (c[1][2] + c[2][1]) / s;
        q[3] = GIS_R(0.25) * s;
    }
    quat_normalise(q);
}

/* The rotation whose matrix has as columns the orthonormal triad of a primary vector a
 * and a secondary b: a/|a|, (a×b)/|a×b| and their cross product, as a quaternion. 0 ok,
 * −1 when a and b are (nearly) parallel. Two such rotations give the TRIAD attitude. */
GIS_NEVER_INLINE int triad_quat(const gis_real a[3], const gis_real b[3], gis_real q[4])
{
    gis_real t1[3];
    gis_real t2[3];
    gis_real t3[3];
    gis_real m[3][3];
    gis_real n1 = gis_sqrt(dot3(a, a));
    gis_real n2;
    int i;
    cross3(a, b, t2);
    n2 = gis_sqrt(dot3(t2, t2));
    if (!(n1 > GIS_R(0.0)) || !(n2 > GIS_R(1e-6) * n1 * gis_sqrt(dot3(b, b)))) {
        return -1;
    }
    for (i = 0; i < 3; ++i) {
        t1[i] = a[i] / n1;
        t2[i] /= n2;
    }
    cross3(t1, t2, t3);
    for (i = 0; i < 3; ++i) {
        m[i][0] = t1[i];
        m[i][1] = t2[i];
        m[i][2] = t3[i];
    }
    quat_from_dcm(m, q);
    return 0;
}

/* The absolute rate of the computed level frame (docs/design.md §11): ω1 = −(p2 + k q2)/r,
 * ω2 = (p1 + k q1)/r, ω3 = (p1/r) tan φ, k = 1/τ the levelling gain (0 without it). */
static void platform_rate(const gis_strapdown_config *cfg, const gis_strapdown_nav *nav,
                          gis_real w[3])
{
    const gis_real k = (nav->has_tilt && cfg->level_tau_s > GIS_R(0.0))
                           ? GIS_R(1.0) / cfg->level_tau_s : GIS_R(0.0);
    w[0] = -(nav->p[1] + k * nav->q[1]) / nav->r;
    w[1] = (nav->p[0] + k * nav->q[0]) / nav->r;
    w[2] = nav->p[0] / nav->r * gis_sin(nav->lat) / gis_cos(nav->lat);
}

gis_strapdown_config gis_strapdown_default_config(void)
{
    gis_strapdown_config c;
    c.align_s = GIS_R(60.0);
    c.heading = GIS_SD_HEADING_GIVEN;
    c.level_tau_s = GIS_R(300.0);
    c.aid_window_s = GIS_R(10.0);
    c.aid_vel_sigma = GIS_R(0.05);
    c.aid_heading_sigma = GIS_R(0.0523598775598299); /* 3° */
    c.aid_fit_s2 = GIS_R(0.0);
    return c;
}

/* The heading aid's state at the start: no window, the heading's variance of cfg. */
static void aid_reset(gis_strapdown *fe, const gis_strapdown_config *cfg)
{
    int i;
    for (i = 0; i < 2; ++i) {
        fe->aid_v0[i] = GIS_R(0.0);
        fe->aid_dv[i] = GIS_R(0.0);
        fe->aid_a_prev[i] = GIS_R(0.0);
        fe->aid_lp1[i] = GIS_R(0.0);
        fe->aid_lp2[i] = GIS_R(0.0);
    }
    fe->aid_t = GIS_R(0.0);
    fe->aid_t_prev = fe->t_prev; /* zero, as init leaves it */
    fe->aid_t0 = fe->t_prev;
    fe->aid_r = GIS_R(0.0);
    fe->aid_lat = GIS_R(0.0);
    fe->aid_rdot = GIS_R(0.0);
    fe->aid_g_north = GIS_R(0.0);
    fe->aid_var = cfg->aid_heading_sigma * cfg->aid_heading_sigma;
    fe->aid_applied = GIS_R(0.0);
    fe->aid_used = 0;
    fe->aid_open = 0;
    fe->aid_lp_on = 0;
}

gis_status gis_strapdown_init(gis_strapdown *fe, const gis_strapdown_config *cfg)
{
    int i;
    if (!fe || !cfg) {
        return GIS_ERR_NULL;
    }
    if (!(cfg->align_s > GIS_R(0.0)) || !(cfg->align_s <= GIS_R(GIS_SD_MAX_ALIGN_S)) ||
        (cfg->heading != GIS_SD_HEADING_GIVEN && cfg->heading != GIS_SD_HEADING_GYROCOMPASS) ||
        (cfg->level_tau_s != GIS_R(0.0) && !(cfg->level_tau_s >= GIS_R(GIS_SD_MIN_LEVEL_TAU_S))) ||
        !gis_isfinite(cfg->level_tau_s) || !(cfg->aid_window_s >= GIS_R(0.0)) ||
        !(cfg->aid_window_s <= GIS_R(GIS_SD_MAX_AID_WINDOW_S)) || !(cfg->aid_vel_sigma > GIS_R(0.0)) ||
        !gis_isfinite(cfg->aid_vel_sigma) || !(cfg->aid_heading_sigma > GIS_R(0.0)) ||
        !(cfg->aid_heading_sigma <= GIS_R(1.0)) || !(cfg->aid_fit_s2 >= GIS_R(0.0)) ||
        !(cfg->aid_fit_s2 <= GIS_R(100.0))) {
        return GIS_ERR_CONFIG;
    }
    fe->cfg = *cfg;
    for (i = 0; i < 4; ++i) {
        fe->quat[i] = GIS_R(0.0);
        fe->quat_out[i] = GIS_R(0.0);
    }
    fe->quat[0] = GIS_R(1.0);
    fe->quat_out[0] = GIS_R(1.0);
    for (i = 0; i < 3; ++i) {
        fe->pending[i] = GIS_R(0.0);
    }
    for (i = 0; i < 3; ++i) {
        fe->dtheta_prev[i] = GIS_R(0.0);
        fe->dv_prev[i] = GIS_R(0.0);
        fe->f_prev[i] = GIS_R(0.0);
        fe->w_prev[i] = GIS_R(0.0);
        fe->sum_dv[i] = GIS_R(0.0);
        fe->sum_dtheta[i] = GIS_R(0.0);
        fe->p_start[i] = GIS_R(0.0);
    }
    fe->dt_prev = GIS_R(0.0);
    fe->t_prev.sec = 0;
    fe->t_prev.frac = GIS_R(0.0);
    fe->align_t = GIS_R(0.0);
    fe->started = 0;
    fe->aligned = 0;
    fe->have_f = 0;
    aid_reset(fe, cfg);
    return GIS_OK;
}

gis_status gis_strapdown_set_attitude(gis_strapdown *fe, const gis_real quat_bp[4])
{
    gis_real n = GIS_R(0.0);
    int i;
    if (!fe || !quat_bp) {
        return GIS_ERR_NULL;
    }
    for (i = 0; i < 4; ++i) {
        if (!gis_isfinite(quat_bp[i])) {
            return GIS_ERR_NONFINITE;
        }
        n += quat_bp[i] * quat_bp[i];
    }
    if (!(n > GIS_R(0.5)) || !(n < GIS_R(2.0))) {
        return GIS_ERR_RANGE; /* not a rotation quaternion up to rounding */
    }
    for (i = 0; i < 4; ++i) {
        fe->quat[i] = quat_bp[i];
    }
    quat_normalise(fe->quat);
    for (i = 0; i < 4; ++i) {
        fe->quat_out[i] = fe->quat[i];
    }
    for (i = 0; i < 3; ++i) {
        fe->pending[i] = GIS_R(0.0);
    }
    fe->aligned = 1;
    fe->have_f = 0;
    return GIS_OK;
}

static gis_status check_inputs(const gis_imu_increment *inc, const gis_strapdown_nav *nav)
{
    int i;
    if (!gis_time_valid(inc->t) || !gis_isfinite(nav->r) || !gis_isfinite(nav->lat) ||
        !gis_isfinite(nav->heading) || !gis_isfinite(nav->q[0]) || !gis_isfinite(nav->q[1])) {
        return GIS_ERR_NONFINITE;
    }
    for (i = 0; i < 3; ++i) {
        if (!gis_isfinite(inc->dtheta[i]) || !gis_isfinite(inc->dv[i]) ||
            !gis_isfinite(nav->p[i])) {
            return GIS_ERR_NONFINITE;
        }
        if (gis_fabs(inc->dtheta[i]) > GIS_R(GIS_SD_MAX_DTHETA) ||
            gis_fabs(inc->dv[i]) > GIS_R(GIS_SD_MAX_DV) ||
            gis_fabs(nav->p[i]) > GIS_R(GIS_SD_MAX_SPEED)) {
            return GIS_ERR_RANGE;
        }
    }
    if (gis_fabs(nav->q[0]) > GIS_R(GIS_SD_MAX_OFFSET) ||
        gis_fabs(nav->q[1]) > GIS_R(GIS_SD_MAX_OFFSET)) {
        return GIS_ERR_RANGE;
    }
    if (!(nav->r >= GIS_R(GIS_MIN_RADIUS)) || !(nav->r <= GIS_R(GIS_MAX_RADIUS)) ||
        gis_fabs(nav->lat) > GIS_R(SD_MAX_LAT)) {
        return GIS_ERR_RANGE;
    }
    return GIS_OK;
}

/* What the window's mean of a vector v, fixed in the level frame, is in the inertially
 * fixed first body's axes, expressed in the level frame of the window's middle: the frame
 * turns at ω over T, which keeps v's component along ω and shrinks the rest by
 * sinc(|ω|T/2) (1 − x²/6 + x⁴/120; the next term, x⁶/5040, is 1e-9 at the longest window).
 * Without it, the Earth's turn over a 60 s window tilts the level by 4e-7 rad. */
static void mean_over_turn(const gis_real w[3], gis_real T, gis_real v[3])
{
    const gis_real w2 = dot3(w, w);
    const gis_real x2 = GIS_R(0.25) * w2 * T * T;
    const gis_real shrink = GIS_R(1.0) - x2 / GIS_R(6.0) + x2 * x2 / GIS_R(120.0);
    gis_real along;
    int i;
    if (!(w2 > GIS_R(0.0))) {
        return;
    }
    along = dot3(w, v) / w2;
    for (i = 0; i < 3; ++i) {
        v[i] = along * w[i] + shrink * (v[i] - along * w[i]);
    }
}

/* The platform image of the body's x axis when the heading is given: azimuth h from North
 * in the platform's horizontal plane (normal to Up, the geocentric radius), and the same
 * angle to the specific force as in the body, x·f̂ = c. With x = (α sin h, α cos h, z),
 * α A + z B = c, α² + z² = 1 (A, B the horizontal and vertical parts of f̂ along h):
 * α = (cA + B√(A² + B² − c²))/(A² + B²), the root near a level x. −1 when the body x axis
 * is too close to the force to be given a heading (within 6°). */
static int heading_vector(const gis_real f_b[3], const gis_real x_b[3],
                          const gis_real f_p[3], gis_real heading, gis_real x_p[3])
{
    const gis_real nfb = gis_sqrt(dot3(f_b, f_b));
    const gis_real nfp = gis_sqrt(dot3(f_p, f_p));
    const gis_real sh = gis_sin(heading);
    const gis_real ch = gis_cos(heading);
    gis_real c;
    gis_real a;
    gis_real b;
    gis_real disc;
    gis_real alpha;
    if (!(nfb > GIS_R(0.0)) || !(nfp > GIS_R(0.0))) {
        return -1;
    }
    c = dot3(x_b, f_b) / (nfb * gis_sqrt(dot3(x_b, x_b)));
    a = (f_p[0] * sh + f_p[1] * ch) / nfp;
    b = f_p[2] / nfp;
    disc = a * a + b * b - c * c;
    if (!(disc > GIS_R(0.01)) || !(b > GIS_R(0.5))) {
        return -1;
    }
    alpha = (c * a + b * gis_sqrt(disc)) / (a * a + b * b);
    x_p[0] = alpha * sh;
    x_p[1] = alpha * ch;
    x_p[2] = (c - alpha * a) / b;
    return 0;
}

/* End of the alignment window (docs/design.md §11). The mean specific force and rate of
 * the window in the first body's axes (inertially fixed over it), brought to the last
 * body's axes, against what the level frame expects: F = Δp/T + ω × p̄ − G at the window's
 * middle, its mean over the frame's turn (mean_over_turn), turned on to the window's end;
 * and either the rate ω (gyrocompassing) or the body x axis at the given heading. TRIAD of
 * the two pairs gives the attitude at the window's end. 0 ok, −1 when the vectors give no
 * attitude. */
typedef struct {
    const gis_real *sum_dv;     /* m/s, Δv summed over the window, first body's axes */
    const gis_real *sum_dtheta; /* rad, Δθ summed likewise */
    const gis_real *p_start;    /* m/s, nav.p at the window's start */
    const gis_real *attitude;   /* last body → first body, w x y z */
    gis_real T;                 /* s, the window's length */
    gis_sd_heading heading;
} alignment_sums;

GIS_NEVER_INLINE int finish_alignment(const alignment_sums *fe, const gis_strapdown_nav *nav,
                                      const gis_real w_now[3], gis_real quat_new[4])
{
    const gis_real T = fe->T;
    const gis_real q_up[3] = {GIS_R(0.0), GIS_R(0.0), nav->r};
    gis_real v[3];
    gis_real f_b[3];     /* m/s², mean specific force, last body's axes */
    gis_real f_p[3];     /* m/s², what it must be, platform axes at the window's end */
    gis_real sec_b[3];   /* secondary vector, last body's axes */
    gis_real sec_p[3];   /* its image, platform axes */
    gis_real g[3];
    gis_real q_inv[4];   /* first body → last body */
    gis_real q_tb[4];    /* triad axes → last body axes */
    gis_real q_tp[4];    /* triad axes → platform axes */
    int i;
    q_inv[0] = fe->attitude[0];
    for (i = 0; i < 3; ++i) {
        q_inv[1 + i] = -fe->attitude[1 + i];
        v[i] = GIS_R(0.5) * (fe->p_start[i] + nav->p[i]);
    }
    cross3(w_now, v, f_p);
    gis_field_platform(q_up, gis_sin(nav->lat), gis_cos(nav->lat), g, NULL);
    for (i = 0; i < 3; ++i) {
        f_p[i] += (nav->p[i] - fe->p_start[i]) / T - g[i];
        g[i] = GIS_R(-0.5) * T * w_now[i]; /* the frame's turn over the second half */
        v[i] = fe->sum_dv[i] / T;
    }
    mean_over_turn(w_now, T, f_p);
    quat_from_rotvec(g, q_tb);
    quat_rotate(q_tb, f_p, g);
    for (i = 0; i < 3; ++i) {
        f_p[i] = g[i];
    }
    quat_rotate(q_inv, v, f_b);
    if (fe->heading == GIS_SD_HEADING_GYROCOMPASS) {
        for (i = 0; i < 3; ++i) {
            v[i] = fe->sum_dtheta[i] / T;
            sec_p[i] = w_now[i]; /* along the axis of the turn: the same at every time */
        }
        quat_rotate(q_inv, v, sec_b);
    } else {
        sec_b[0] = GIS_R(1.0);
        sec_b[1] = GIS_R(0.0);
        sec_b[2] = GIS_R(0.0);
        if (heading_vector(f_b, sec_b, f_p, nav->heading, sec_p) != 0) {
            return -1;
        }
    }
    if (triad_quat(f_b, sec_b, q_tb) != 0 || triad_quat(f_p, sec_p, q_tp) != 0) {
        return -1;
    }
    /* C_bp = M_p M_bᵀ: q_tp ⊗ q_tb* */
    q_tb[1] = -q_tb[1];
    q_tb[2] = -q_tb[2];
    q_tb[3] = -q_tb[3];
    quat_mul(q_tp, q_tb, quat_new);
    quat_normalise(quat_new);
    return 0;
}

/* v turned by the small rotation vector p: v + p × v + ½ p × (p × v) (the next term,
 * |p|³/6, is 2e-13 at the largest pending rotation). */
static void small_rotate(const gis_real p[3], const gis_real v[3], gis_real out[3])
{
    gis_real a[3];
    gis_real b[3];
    int i;
    cross3(p, v, a);
    cross3(p, a, b);
    for (i = 0; i < 3; ++i) {
        out[i] = v[i] + a[i] + GIS_R(0.5) * b[i];
    }
}

/* The attitude the front end holds: q ⊗ q(pending), normalised. */
static void attitude_of(const gis_real q[4], const gis_real pending[3], gis_real out[4])
{
    gis_real qp[4];
    quat_from_rotvec(pending, qp);
    quat_mul(q, qp, out);
    quat_normalise(out);
}

/* Compose the rotation φ (rad, body axes at the interval's start) into the pending
 * rotation (pending then φ: p + φ + ½ p × φ, the BCH series to its second term; the third,
 * |p|²|φ|/12, is under 1e-7 of φ), and fold the pending rotation into q once it passes
 * GIS_SD_PENDING_MAX_RAD. Why: a quaternion updated by a rotation of 1e-8 rad rounds it
 * away in float (its components keep 6e-8), so a slow torque (the levelling, the Earth rate
 * against the body) would be lost; summed as a vector of at most 1e-4 rad, it keeps 6e-12. */
#define GIS_SD_PENDING_MAX_RAD 1e-4
static void attitude_advance(gis_real q[4], gis_real pending[3], const gis_real phi[3])
{
    gis_real c[3];
    int i;
    cross3(pending, phi, c);
    for (i = 0; i < 3; ++i) {
        pending[i] += phi[i] + GIS_R(0.5) * c[i];
    }
    if (dot3(pending, pending) > GIS_R(GIS_SD_PENDING_MAX_RAD * GIS_SD_PENDING_MAX_RAD)) {
        gis_real qn[4];
        attitude_of(q, pending, qn);
        for (i = 0; i < 4; ++i) {
            q[i] = qn[i];
        }
        for (i = 0; i < 3; ++i) {
            pending[i] = GIS_R(0.0);
        }
    }
}

gis_status gis_strapdown_step(gis_strapdown *fe, const gis_imu_increment *inc,
                              const gis_strapdown_nav *nav, gis_input *out, int *ready)
{
    gis_real dt;
    gis_real w_now[3];
    gis_real phi[3];      /* rad, body rotation vector of the interval */
    gis_real dvb[3];      /* m/s, Δv in the interval's first body axes */
    gis_real t1[3];
    gis_real t2[3];
    gis_real q[4];        /* the attitude's quaternion and pending rotation, updated */
    gis_real pend[3];
    gis_status st;
    int i;
    if (!fe || !inc || !nav || !out || !ready) {
        return GIS_ERR_NULL;
    }
    *ready = 0;
    st = check_inputs(inc, nav);
    if (st != GIS_OK) {
        return st;
    }
    platform_rate(&fe->cfg, nav, w_now);
    if (!fe->started) {
        /* the first sample only opens the time base; its increments, over an interval of
         * unknown start, seed the coning and sculling terms */
        fe->started = 1;
        fe->t_prev = inc->t;
        for (i = 0; i < 3; ++i) {
            fe->dtheta_prev[i] = inc->dtheta[i];
            fe->dv_prev[i] = inc->dv[i];
            fe->p_start[i] = nav->p[i];
            fe->w_prev[i] = w_now[i];
        }
        return GIS_OK;
    }
    dt = gis_time_diff(inc->t, fe->t_prev);
    if (!(dt >= GIS_R(GIS_SD_MIN_DT_S)) || !(dt <= GIS_R(GIS_DT_MAX_S))) {
        return GIS_ERR_TIME;
    }
    /* coning, two samples: φ = Δθ + (1/12) Δθ(k−1) × Δθ(k) */
    cross3(fe->dtheta_prev, inc->dtheta, t1);
    for (i = 0; i < 3; ++i) {
        phi[i] = inc->dtheta[i] + t1[i] / GIS_R(12.0);
    }
    /* rotation ½ Δθ × Δv and sculling (1/12)(Δθ(k−1) × Δv(k) + Δv(k−1) × Δθ(k)) */
    cross3(inc->dtheta, inc->dv, t1);
    for (i = 0; i < 3; ++i) {
        dvb[i] = inc->dv[i] + GIS_R(0.5) * t1[i];
    }
    cross3(fe->dtheta_prev, inc->dv, t1);
    cross3(fe->dv_prev, inc->dtheta, t2);
    for (i = 0; i < 3; ++i) {
        dvb[i] += (t1[i] + t2[i]) / GIS_R(12.0);
    }
    for (i = 0; i < 4; ++i) {
        q[i] = fe->quat[i];
    }
    for (i = 0; i < 3; ++i) {
        pend[i] = fe->pending[i];
    }
    /* Δv and, aligning, φ in the axes the attitude maps to (the first body's while
     * aligning, the platform's after) */
    small_rotate(pend, dvb, t2);
    quat_rotate(q, t2, t1);
    if (!fe->aligned) {
        /* aligning: sums in the first body's axes, which are inertially fixed */
        gis_real sum_dv[3];
        gis_real sum_dtheta[3];
        small_rotate(pend, phi, t2);
        for (i = 0; i < 3; ++i) {
            sum_dv[i] = fe->sum_dv[i] + t1[i];
        }
        quat_rotate(q, t2, t1);
        for (i = 0; i < 3; ++i) {
            sum_dtheta[i] = fe->sum_dtheta[i] + t1[i];
        }
        attitude_advance(q, pend, phi);
        if (fe->align_t + dt >= fe->cfg.align_s) {
            gis_real att[4];
            gis_real q_end[4];
            alignment_sums end;
            attitude_of(q, pend, att);
            end.sum_dv = sum_dv;
            end.sum_dtheta = sum_dtheta;
            end.p_start = fe->p_start;
            end.attitude = att;
            end.T = fe->align_t + dt;
            end.heading = fe->cfg.heading;
            if (finish_alignment(&end, nav, w_now, q_end) != 0) {
                return GIS_ERR_RANGE; /* heading vector along the force: no attitude */
            }
            for (i = 0; i < 4; ++i) {
                q[i] = q_end[i];
                fe->quat_out[i] = q_end[i];
            }
            for (i = 0; i < 3; ++i) {
                pend[i] = GIS_R(0.0);
            }
            fe->aligned = 1;
            fe->have_f = 0;
        }
        for (i = 0; i < 3; ++i) {
            fe->sum_dv[i] = sum_dv[i];
            fe->sum_dtheta[i] = sum_dtheta[i];
        }
        fe->align_t += dt;
    } else {
        /* the platform turns by ζ over the interval, ω interpolated linearly between the
         * epochs as the filter interpolates it; F is the interval's mean in the turning
         * platform axes, Δv − ½ ζ × Δv */
        gis_real zeta[3];
        gis_real f_now[3];
        gis_real q_inv[4];
        for (i = 0; i < 3; ++i) {
            zeta[i] = GIS_R(0.5) * (fe->w_prev[i] + w_now[i]) * dt;
        }
        cross3(zeta, t1, t2);
        for (i = 0; i < 3; ++i) {
            f_now[i] = (t1[i] - GIS_R(0.5) * t2[i]) / dt;
        }
        /* q(−ζ) ⊗ A ⊗ q(φ) = A ⊗ q(φ − ζ_b − ½ ζ_b × φ), ζ_b = C_pb ζ (the next terms are
         * ζ_b² φ/12, 1e-16 rad): the body and the level frame turn together at the Earth
         * rate, and their difference is what is integrated */
        q_inv[0] = q[0];
        for (i = 0; i < 3; ++i) {
            q_inv[1 + i] = -q[1 + i];
        }
        quat_rotate(q_inv, zeta, t1);
        for (i = 0; i < 3; ++i) {
            t1[i] = -t1[i];
        }
        cross3(pend, t1, t2);
        for (i = 0; i < 3; ++i) {
            zeta[i] = t1[i] - t2[i]; /* −ζ_b = −C(pending)ᵀ C(q)ᵀ ζ, to first order in the
                                        pending rotation (ζ is 1e-6 rad: 1e-15 left out) */
        }
        cross3(zeta, phi, t1);
        for (i = 0; i < 3; ++i) {
            phi[i] += zeta[i] + GIS_R(0.5) * t1[i];
        }
        if (fe->have_f) {
            /* epoch t(k−1): the two interval means interpolated to it (they sit at the
             * intervals' middles) */
            const gis_real wsum = dt + fe->dt_prev;
            out->t = fe->t_prev;
            for (i = 0; i < 3; ++i) {
                out->f[i] = (dt * fe->f_prev[i] + fe->dt_prev * f_now[i]) / wsum;
                out->w[i] = fe->w_prev[i];
                out->dw[i] = GIS_R(0.0);
            }
            out->has_dw = 0;
            out->has_gnss = 0;
            out->r = GIS_R(0.0);
            out->rdot = GIS_R(0.0);
            out->rddot = GIS_R(0.0);
            out->lat = GIS_R(0.0);
            out->r_sigma = GIS_R(0.0);
            out->vh[0] = GIS_R(0.0);
            out->vh[1] = GIS_R(0.0);
            out->has_vh = 0;
            *ready = 1;
        }
        attitude_of(fe->quat, fe->pending, fe->quat_out);
        attitude_advance(q, pend, phi);
        for (i = 0; i < 3; ++i) {
            fe->f_prev[i] = f_now[i];
        }
        fe->have_f = 1;
    }
    for (i = 0; i < 4; ++i) {
        fe->quat[i] = q[i];
    }
    for (i = 0; i < 3; ++i) {
        fe->pending[i] = pend[i];
        fe->dtheta_prev[i] = inc->dtheta[i];
        fe->dv_prev[i] = inc->dv[i];
        fe->w_prev[i] = w_now[i];
    }
    fe->dt_prev = dt;
    fe->t_prev = inc->t;
    return GIS_OK;
}

/* The horizontal kinematic acceleration of the level frame (docs/design.md §11c, eq. H1):
 * ṗ = F + G − ω × p for the inertial velocity p in axes turning at ω; G's horizontal part
 * is the J2 term's North component (evaluated at each GNSS epoch: it changes by 1e-9 m/s²
 * between them), p's vertical the GNSS radius rate. */
static void aid_accel(const gis_strapdown *fe, const gis_real f[2], const gis_real w[3],
                      const gis_real v_h[2], gis_real a[2])
{
    a[0] = f[0] - (w[1] * fe->aid_rdot - w[2] * v_h[1]);
    a[1] = f[1] + fe->aid_g_north - (w[2] * v_h[0] - w[0] * fe->aid_rdot);
}

/* v turned by eps about Up (E, N components). */
static void turn_up(const gis_real v[2], gis_real eps, gis_real out[2])
{
    const gis_real c = gis_cos(eps);
    const gis_real s = gis_sin(eps);
    out[0] = c * v[0] - s * v[1];
    out[1] = s * v[0] + c * v[1];
}

/* Turn the platform by eps (rad) about its Up axis: body→platform ← q(eps ẑ) ⊗ body→platform. */
static void rotate_about_up(gis_real q[4], gis_real eps)
{
    const gis_real qz[4] = {gis_cos(GIS_R(0.5) * eps), GIS_R(0.0), GIS_R(0.0),
                            gis_sin(GIS_R(0.5) * eps)};
    const gis_real a[4] = {q[0], q[1], q[2], q[3]};
    quat_mul(qz, a, q);
}

/* A closed window: its heading error ε from the velocity's change d against the
 * integrated acceleration a (eq. H2: d − a = (R(ε) − I) a, so sin ε = (a × (d − a))_z / |a|²,
 * σ_ε = √2 σ_v / |a|), gated, folded into the heading error's variance and applied. */
static gis_real aid_close(gis_strapdown *fe, const gis_real vh[2])
{
    const gis_real *a = fe->aid_dv;
    const gis_real a2 = a[0] * a[0] + a[1] * a[1];
    const gis_real d0 = vh[0] - fe->aid_v0[0] - a[0];
    const gis_real d1 = vh[1] - fe->aid_v0[1] - a[1];
    gis_real eps;
    gis_real r_eps;
    gis_real gain;
    if (!(a2 >= GIS_R(GIS_SD_AID_MIN_DV) * GIS_R(GIS_SD_AID_MIN_DV))) {
        return GIS_R(0.0);
    }
    eps = (a[0] * d1 - a[1] * d0) / a2;
    r_eps = GIS_R(2.0) * fe->cfg.aid_vel_sigma * fe->cfg.aid_vel_sigma / a2;
    if (!(eps * eps <= GIS_R(GIS_SD_AID_GATE) * GIS_R(GIS_SD_AID_GATE) * (fe->aid_var + r_eps))) {
        return GIS_R(0.0);
    }
    gain = fe->aid_var / (fe->aid_var + r_eps);
    eps *= gain;
    fe->aid_var *= GIS_R(1.0) - gain;
    rotate_about_up(fe->quat, eps);
    rotate_about_up(fe->quat_out, eps);
    {
        /* the last interval's mean force, which the next epoch's is interpolated with, and
         * the jerk's lags, turned with the platform */
        const gis_real f_h[2] = {fe->f_prev[0], fe->f_prev[1]};
        const gis_real l1[2] = {fe->aid_lp1[0], fe->aid_lp1[1]};
        const gis_real l2[2] = {fe->aid_lp2[0], fe->aid_lp2[1]};
        turn_up(f_h, eps, fe->f_prev);
        turn_up(l1, eps, fe->aid_lp1);
        turn_up(l2, eps, fe->aid_lp2);
    }
    fe->aid_applied += eps;
    fe->aid_used += 1;
    return eps;
}

/* The horizontal force through two first-order lags of τ (eq. H3): for a force changing
 * at j, the lags trail it by τ and 2τ, so j = (lag1 − lag2)/τ; dt the epoch's interval. */
static void aid_lags(gis_strapdown *fe, const gis_real f[3], gis_real dt)
{
    const gis_real alpha = dt / (GIS_R(GIS_SD_AID_JERK_TAU_S) + dt);
    int i;
    for (i = 0; i < 2; ++i) {
        if (!fe->aid_lp_on) { /* the first epoch: the lags start at the force */
            fe->aid_lp1[i] = f[i];
            fe->aid_lp2[i] = f[i];
        } else {
            fe->aid_lp1[i] += alpha * (f[i] - fe->aid_lp1[i]);
            fe->aid_lp2[i] += alpha * (fe->aid_lp1[i] - fe->aid_lp2[i]);
        }
    }
    fe->aid_lp_on = 1;
}

/* The GNSS velocity less its fit's bias aid_fit_s2 · j. */
static void aid_velocity(const gis_strapdown *fe, const gis_real vh[2], gis_real v[2])
{
    const gis_real k = fe->cfg.aid_fit_s2 / GIS_R(GIS_SD_AID_JERK_TAU_S);
    v[0] = vh[0] - k * (fe->aid_lp1[0] - fe->aid_lp2[0]);
    v[1] = vh[1] - k * (fe->aid_lp1[1] - fe->aid_lp2[1]);
}

gis_status gis_strapdown_heading_aid(gis_strapdown *fe, const gis_input *in,
                                     gis_real *applied_rad)
{
    gis_real v_gnss[2];
    gis_real a[2];
    gis_real v_h[2];
    gis_real dt = GIS_R(0.0);
    gis_real eps = GIS_R(0.0);
    int i;
    if (!fe || !in) {
        return GIS_ERR_NULL;
    }
    if (applied_rad) {
        *applied_rad = GIS_R(0.0);
    }
    if (!fe->aligned || fe->cfg.aid_window_s == GIS_R(0.0)) {
        return GIS_OK;
    }
    for (i = 0; i < 3; ++i) {
        if (!gis_isfinite(in->f[i]) || !gis_isfinite(in->w[i])) {
            return GIS_ERR_NONFINITE;
        }
    }
    if (in->has_gnss && in->has_vh) {
        if (!gis_isfinite(in->vh[0]) || !gis_isfinite(in->vh[1]) || !gis_isfinite(in->r) ||
            !gis_isfinite(in->lat) || !gis_isfinite(in->rdot)) {
            return GIS_ERR_NONFINITE;
        }
        if (!(in->r > GIS_R(0.5) * GIS_R(GIS_WGS84_A)) || !(gis_fabs(in->lat) <= GIS_R(SD_MAX_LAT)) ||
            !(gis_fabs(in->vh[0]) <= GIS_R(GIS_MAX_VH)) || !(gis_fabs(in->vh[1]) <= GIS_R(GIS_MAX_VH)) ||
            !(gis_fabs(in->rdot) <= GIS_R(GIS_MAX_RDOT))) {
            return GIS_ERR_RANGE; /* the filter's own limits (gis_filter.h) */
        }
    }
    if (fe->aid_lp_on) {
        dt = gis_time_diff(in->t, fe->aid_t_prev);
        if (!(dt > GIS_R(0.0)) || !(dt <= GIS_R(GIS_DT_MAX_S))) {
            return GIS_ERR_TIME;
        }
    }
    aid_lags(fe, in->f, dt);
    fe->aid_t_prev = in->t;
    if (fe->aid_open) {
        for (i = 0; i < 2; ++i) {
            v_h[i] = fe->aid_v0[i] + fe->aid_dv[i];
        }
        aid_accel(fe, in->f, in->w, v_h, a);
        for (i = 0; i < 2; ++i) {
            fe->aid_dv[i] += GIS_R(0.5) * (fe->aid_a_prev[i] + a[i]) * dt;
            fe->aid_a_prev[i] = a[i];
        }
        fe->aid_t = gis_time_diff(in->t, fe->aid_t0); /* not a sum: no rounding drift */
        if (fe->aid_t > GIS_R(GIS_SD_MAX_AID_WINDOW_S)) {
            fe->aid_open = 0; /* a GNSS outage: the integral has drifted, start afresh */
        }
    }
    if (!(in->has_gnss && in->has_vh)) {
        return GIS_OK;
    }
    fe->aid_r = in->r;
    fe->aid_lat = in->lat;
    fe->aid_rdot = in->rdot;
    {
        gis_real g_up;
        gis_field_spherical(in->r, gis_sin(in->lat), gis_cos(in->lat), &g_up, &fe->aid_g_north);
    }
    aid_velocity(fe, in->vh, v_gnss);
    if (fe->aid_open && fe->aid_t >= fe->cfg.aid_window_s * GIS_R(SD_AID_CLOSE)) {
        eps = aid_close(fe, v_gnss);
        fe->aid_open = 0;
    }
    if (!fe->aid_open) {
        /* a window opens at a GNSS velocity, its integrand from it, with this epoch's force
         * as the correction just applied has turned it */
        gis_real f_h[2];
        const gis_real f_given[2] = {in->f[0], in->f[1]};
        turn_up(f_given, eps, f_h);
        aid_accel(fe, f_h, in->w, v_gnss, a);
        for (i = 0; i < 2; ++i) {
            fe->aid_v0[i] = v_gnss[i];
            fe->aid_dv[i] = GIS_R(0.0);
            fe->aid_a_prev[i] = a[i];
        }
        fe->aid_t = GIS_R(0.0);
        fe->aid_t0 = in->t;
        fe->aid_open = 1;
    }
    if (applied_rad) {
        *applied_rad = eps;
    }
    return GIS_OK;
}

void gis_strapdown_nav_from(const gis_output *out, gis_real lat, gis_strapdown_nav *nav)
{
    int i;
    if (!out || !nav) {
        return;
    }
    for (i = 0; i < 3; ++i) {
        nav->p[i] = out->p[i];
    }
    nav->q[0] = out->q[0];
    nav->q[1] = out->q[1];
    nav->r = out->q[2];
    nav->lat = lat;
    nav->has_tilt = 1;
}

gis_status gis_strapdown_attitude(const gis_strapdown *fe, gis_real quat_bp[4])
{
    int i;
    if (!fe || !quat_bp) {
        return GIS_ERR_NULL;
    }
    if (!fe->aligned) {
        return GIS_ERR_NOT_INITIALISED;
    }
    for (i = 0; i < 4; ++i) {
        quat_bp[i] = fe->quat_out[i];
    }
    return GIS_OK;
}

/* The lever arm in platform axes at the epoch last given out (both accessors below). */
static gis_status lever_platform(const gis_strapdown *fe, const gis_real lever_b[3],
                                 gis_real lever_p[3])
{
    if (!fe || !lever_b || !lever_p) {
        return GIS_ERR_NULL;
    }
    if (!fe->aligned) {
        return GIS_ERR_NOT_INITIALISED;
    }
    quat_rotate(fe->quat_out, lever_b, lever_p);
    return GIS_OK;
}

gis_status gis_strapdown_lever(const gis_strapdown *fe, const gis_real lever_b[3],
                               gis_real lever_p[3])
{
    return lever_platform(fe, lever_b, lever_p);
}

gis_status gis_strapdown_lever_up(const gis_strapdown *fe, const gis_real lever_b[3],
                                  gis_real *up_m)
{
    gis_real lp[3];
    gis_status st;
    if (!up_m) {
        return GIS_ERR_NULL;
    }
    st = lever_platform(fe, lever_b, lp);
    if (st == GIS_OK) {
        *up_m = lp[2];
    }
    return st;
}
