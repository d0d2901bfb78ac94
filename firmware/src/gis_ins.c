#include "gis_ins.h"

#include "gis/gis_field.h"

/* The sample at fraction s of the interval [a, b] of length dt (see gis_ins.h). Inlined, so
 * that the midpoint of an epoch of one sub-step (the usual one) has its basis folded into
 * constants: 0.5 and 0.125 are exact, so the numbers are those of the general form. */
GIS_ALWAYS_INLINE void interpolate(const gis_ins_sample *a, const gis_ins_sample *b, gis_real dt,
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

/* The horizontal field over one epoch of the 2D-INS, linearised about the epoch's start
 * instead of evaluated in full (a square root and two divisions) at each RK4 stage
 * (docs/design.md §3 and §4, gis_field_platform): G1 = −k q1 and G2 = −k q2 + c sφ cφ, where
 * k = μ/|q|³ and c = −(μ/|q|²)·3 J2 (a/|q|)² depend on |q| alone. With
 * δ = (|q|² − |q_a|²)/(2 |q_a|²), formed as a sum of products of differences and sums so
 * that nothing cancels, |q|⁻³ and |q|⁻⁴ are |q_a|⁻³ (1 − 3δ) and |q_a|⁻⁴ (1 − 4δ) to first
 * order; the remainder, 7.5 δ² and 12 δ², stays below 1e-6 of G even on the longest
 * accepted epoch (16 s at 100 m/s vertical: δ = 2.5e-4), and near 1e-13 at the rates
 * flown. */
typedef struct {
    gis_real q_a[3];      /* m, q1, q2 and the radius sample at the epoch's start */
    gis_real inv_2qa2;    /* 1/m², 1/(2 |q|²) there */
    gis_real k_a;         /* 1/s², μ/|q|³ there */
    gis_real c_a;         /* m/s², the J2 north term per sφ cφ there */
} field2d_lin;

static void field2d_linearise(const gis_ins_sample *a, const gis_real x[GIS_INS2_N],
                              field2d_lin *lin)
{
    const gis_real q1 = x[GIS_INS2_Q1];
    const gis_real q2 = x[GIS_INS2_Q2];
    const gis_real r2 = q1 * q1 + q2 * q2 + a->r * a->r;
    const gis_real r = gis_sqrt(r2);
    const gis_real a_over_r = GIS_R(GIS_WGS84_A) / r;
    const gis_real mu_r2 = GIS_R(GIS_WGS84_GM) / r2;
    lin->q_a[0] = q1;
    lin->q_a[1] = q2;
    lin->q_a[2] = a->r;
    lin->inv_2qa2 = GIS_R(0.5) / r2;
    lin->k_a = mu_r2 / r;
    lin->c_a = -mu_r2 * GIS_R(3.0) * GIS_R(GIS_WGS84_J2) * a_over_r * a_over_r;
}

/* Right-hand side of the 2D-INS equations at one instant (docs/design.md §3: q3 = r̃,
 * p3 = ṙ̃ − ω2 q1 + ω1 q2), with the field of field2d_lin. */
static void ins2d_rate_linear(const field2d_lin *lin, const gis_ins_sample *s,
                              const gis_real x[GIS_INS2_N], gis_real xdot[GIS_INS2_N])
{
    const gis_real *w = s->w;
    const gis_real q1 = x[GIS_INS2_Q1];
    const gis_real q2 = x[GIS_INS2_Q2];
    const gis_real p3 = s->rdot - w[1] * q1 + w[0] * q2;
    const gis_real d = ((q1 - lin->q_a[0]) * (q1 + lin->q_a[0]) + (q2 - lin->q_a[1]) * (q2 + lin->q_a[1]) +
                        (s->r - lin->q_a[2]) * (s->r + lin->q_a[2])) *
                       lin->inv_2qa2;
    const gis_real k = lin->k_a * (GIS_R(1.0) - GIS_R(3.0) * d);
    const gis_real c = lin->c_a * (GIS_R(1.0) - GIS_R(4.0) * d);
    xdot[GIS_INS2_Q1] = -w[1] * s->r + w[2] * q2 + x[GIS_INS2_P1];
    xdot[GIS_INS2_Q2] = -w[2] * q1 + w[0] * s->r + x[GIS_INS2_P2];
    xdot[GIS_INS2_P1] = -w[1] * p3 + w[2] * x[GIS_INS2_P2] - k * q1 + s->f[0];
    xdot[GIS_INS2_P2] = -w[2] * x[GIS_INS2_P1] + w[0] * p3 - k * q2 + c * s->sin_lat * s->cos_lat +
                        s->f[1];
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

/* Right-hand side of the 2D (n_state = 4, the field linearised over the epoch) or 3D
 * (n_state = 6) equations. Direct calls, not a function pointer, so that the static stack
 * analysis sees the whole call tree. */
static void rate(int n_state, const field2d_lin *lin, const gis_ins_sample *s, const gis_real *x,
                 gis_real *xdot)
{
    if (n_state == GIS_INS2_N) {
        ins2d_rate_linear(lin, s, x, xdot);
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
    field2d_lin lin = {{GIS_R(0.0), GIS_R(0.0), GIS_R(0.0)}, GIS_R(0.0), GIS_R(0.0), GIS_R(0.0)};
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
    if (n_state == GIS_INS2_N) {
        field2d_linearise(a, x, &lin);
    }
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
        rate(n_state, &lin, start, x, k); /* k1 */
        GIS_UNROLL
        for (i = 0; i < n_state; ++i) {
            acc[i] = k[i];
            tmp[i] = x[i] + GIS_R(0.5) * h * k[i];
        }
        if (n == 1) {
            interpolate(a, b, dt, GIS_R(0.5), &s);
        } else {
            interpolate(a, b, dt, (GIS_R(0.5) + (gis_real)step) / (gis_real)n, &s);
        }
        rate(n_state, &lin, &s, tmp, k); /* k2 */
        GIS_UNROLL
        for (i = 0; i < n_state; ++i) {
            acc[i] += GIS_R(2.0) * k[i];
            tmp[i] = x[i] + GIS_R(0.5) * h * k[i];
        }
        rate(n_state, &lin, &s, tmp, k); /* k3 */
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
        rate(n_state, &lin, end, tmp, k); /* k4 */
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
