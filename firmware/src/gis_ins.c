#include "gis_ins.h"

#include "gis/gis_field.h"

/* The sample at fraction s of the interval [a, b] of length dt (see gis_ins.h). */
static void interpolate(const gis_ins_sample *a, const gis_ins_sample *b, gis_real dt,
                        gis_real s, gis_ins_sample *out)
{
    const gis_real u = GIS_R(1.0) - s;
    /* Cubic Hermite basis: the value is a bounded combination of r_a, r_b and dt·ṙ, so
     * GNSS noise on r is not amplified (its derivative would be: hence ṙ linear). */
    const gis_real h00 = (GIS_R(1.0) + GIS_R(2.0) * s) * u * u;
    const gis_real h10 = s * u * u;
    const gis_real h01 = s * s * (GIS_R(3.0) - GIS_R(2.0) * s);
    const gis_real h11 = -s * s * u;
    int i;
    for (i = 0; i < 3; ++i) {
        out->f[i] = u * a->f[i] + s * b->f[i];
        out->w[i] = u * a->w[i] + s * b->w[i];
    }
    out->r = h00 * a->r + h10 * dt * a->rdot + h01 * b->r + h11 * dt * b->rdot;
    out->rdot = u * a->rdot + s * b->rdot;
    out->sin_lat = u * a->sin_lat + s * b->sin_lat;
    out->cos_lat = u * a->cos_lat + s * b->cos_lat;
}

void gis_ins2d_rate(const gis_ins_sample *s, const gis_real x[GIS_INS2_N],
                    gis_real xdot[GIS_INS2_N])
{
    const gis_real *w = s->w;
    const gis_real q1 = x[GIS_INS2_Q1];
    const gis_real q2 = x[GIS_INS2_Q2];
    gis_real q[3];
    gis_real g[3];
    /* docs/design.md §3: q3 = r̃, p3 = ṙ̃ − ω2 q1 + ω1 q2 */
    const gis_real p3 = s->rdot - w[1] * q1 + w[0] * q2;
    q[0] = q1;
    q[1] = q2;
    q[2] = s->r;
    gis_field_platform(q, s->sin_lat, s->cos_lat, g, 0);
    xdot[GIS_INS2_Q1] = -w[1] * s->r + w[2] * q2 + x[GIS_INS2_P1];
    xdot[GIS_INS2_Q2] = -w[2] * q1 + w[0] * s->r + x[GIS_INS2_P2];
    xdot[GIS_INS2_P1] = -w[1] * p3 + w[2] * x[GIS_INS2_P2] + g[0] + s->f[0];
    xdot[GIS_INS2_P2] = -w[2] * x[GIS_INS2_P1] + w[0] * p3 + g[1] + s->f[1];
}

void gis_ins3d_rate(const gis_ins_sample *s, const gis_real x[GIS_INS3_N], gis_real xdot[GIS_INS3_N])
{
    const gis_real *w = s->w;
    const gis_real *q = x;
    const gis_real *p = &x[3];
    gis_real g[3];
    gis_field_platform(q, s->sin_lat, s->cos_lat, g, 0);
    /* q̇ = −ω × q + p ;  ṗ = −ω × p + G(q) + F  (paper eq. 1) */
    xdot[0] = -(w[1] * q[2] - w[2] * q[1]) + p[0];
    xdot[1] = -(w[2] * q[0] - w[0] * q[2]) + p[1];
    xdot[2] = -(w[0] * q[1] - w[1] * q[0]) + p[2];
    xdot[3] = -(w[1] * p[2] - w[2] * p[1]) + g[0] + s->f[0];
    xdot[4] = -(w[2] * p[0] - w[0] * p[2]) + g[1] + s->f[1];
    xdot[5] = -(w[0] * p[1] - w[1] * p[0]) + g[2] + s->f[2];
}

/* Right-hand side of the 2D (n_state = 4) or 3D (n_state = 6) equations. Direct calls,
 * not a function pointer, so that the static stack analysis sees the whole call tree. */
static void rate(int n_state, const gis_ins_sample *s, const gis_real *x, gis_real *xdot)
{
    if (n_state == GIS_INS2_N) {
        gis_ins2d_rate(s, x, xdot);
    } else {
        gis_ins3d_rate(s, x, xdot);
    }
}

/* Classic RK4 over [a, b] with n equal sub-steps; n_state ≤ GIS_INS3_N. The stages are summed as
 * they come (k1 + 2k2 + 2k3 + k4) and one interpolated sample is reused, to keep the
 * stack frame small. Inlined into each propagate with its constant n_state. */
GIS_ALWAYS_INLINE void rk4(int n_state, gis_real *x, const gis_ins_sample *a, const gis_ins_sample *b,
                gis_real dt)
{
    gis_real k[GIS_INS3_N];
    gis_real acc[GIS_INS3_N];
    gis_real tmp[GIS_INS3_N];
    gis_ins_sample s;
    int n = (int)gis_ceil(dt / GIS_R(GIS_INS_MAX_STEP_S));
    gis_real h;
    int step;
    int i;
    /* bounds of the loop below: gis_filter_step passes 0 < dt <= GIS_DT_MAX_S (16 s, 64
     * sub-steps), so neither clamp is reached from the filter; they hold for other callers */
    if (n < 1) {
        n = 1;
    }
    if (n > GIS_INS_MAX_SUBSTEPS) {
        n = GIS_INS_MAX_SUBSTEPS;
    }
    h = dt / (gis_real)n;
    for (step = 0; step < n; ++step) {
        /* the interval's own ends are the samples a and b themselves (interpolate gives
         * them exactly there), so they are not rebuilt */
        const gis_ins_sample *start = &s;
        const gis_ins_sample *end = &s;
        if (step == 0) {
            start = a;
        } else {
            interpolate(a, b, dt, (gis_real)step / (gis_real)n, &s);
        }
        rate(n_state, start, x, k); /* k1 */
        GIS_UNROLL
        for (i = 0; i < n_state; ++i) {
            acc[i] = k[i];
            tmp[i] = x[i] + GIS_R(0.5) * h * k[i];
        }
        interpolate(a, b, dt, (GIS_R(0.5) + (gis_real)step) / (gis_real)n, &s);
        rate(n_state, &s, tmp, k); /* k2 */
        GIS_UNROLL
        for (i = 0; i < n_state; ++i) {
            acc[i] += GIS_R(2.0) * k[i];
            tmp[i] = x[i] + GIS_R(0.5) * h * k[i];
        }
        rate(n_state, &s, tmp, k); /* k3 */
        GIS_UNROLL
        for (i = 0; i < n_state; ++i) {
            acc[i] += GIS_R(2.0) * k[i];
            tmp[i] = x[i] + h * k[i];
        }
        if (step + 1 == n) {
            end = b;
        } else {
            const int done = step + 1;
            interpolate(a, b, dt, (gis_real)done / (gis_real)n, &s);
        }
        rate(n_state, end, tmp, k); /* k4 */
        GIS_UNROLL
        for (i = 0; i < n_state; ++i) {
            x[i] += h / GIS_R(6.0) * (acc[i] + k[i]);
        }
    }
}

void gis_ins2d_propagate(gis_real x[GIS_INS2_N], const gis_ins_sample *a,
                         const gis_ins_sample *b, gis_real dt_s)
{
    rk4(GIS_INS2_N, x, a, b, dt_s);
}

void gis_ins3d_propagate(gis_real x[GIS_INS3_N], const gis_ins_sample *a, const gis_ins_sample *b,
                         gis_real dt_s)
{
    rk4(GIS_INS3_N, x, a, b, dt_s);
}
