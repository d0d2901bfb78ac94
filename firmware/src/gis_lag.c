#include "gis/gis_lag.h"

#include <stddef.h>

#include "gis_filter_impl.h"
#include "gis_lag_hooks.h"

/* s: the slack of the time comparisons (a snapshot is due at t − t_last ≥ spacing, given
 * out at age ≥ lag), so that epochs on a nominal grid fall on the same side here and in
 * the numpy reference (tools/gisref/lag.py, TIME_SLACK_S) */
#define TIME_SLACK_S 1e-6

/* The snapshots are kept in the filter's compact order (its n_active states in increasing
 * index, gis_kf.idx): the active set is fixed from a (re)start to the next, and only the
 * open snapshots, all of the current stretch, are moved, through the common map T
 * (gis/gis_lag.h). */

/* T ← I and the sums of the updates since (pend_z, pend_v) ← 0: the start of a spacing. */
static void map_identity(gis_lag *lag)
{
    int i;
    int j;
    lag->map_cur = 0;
    for (i = 0; i < GIS_NX; ++i) {
        lag->pend_z[i] = GIS_R(0.0);
        for (j = 0; j < GIS_NX; ++j) {
            lag->map[0][i][j] = i == j ? GIS_R(1.0) : GIS_R(0.0);
            lag->pend_v[i][j] = GIS_R(0.0);
        }
    }
}

/* What the updates since the last snapshot add to a snapshot with covariances c
 * (compact, n states): dz = cᵀ pend_z and dv = cᵀ pend_v c, so that its z and v as of now
 * are z + dz and v − dv (gis/gis_lag.h). pend is 0 outside the stretch's active states
 * (an update writes no more). Inlined with a constant n, as the Kalman core's loops. */
GIS_ALWAYS_INLINE void pending_n(const gis_lag *lag, const gis_real c[GIS_NX], int n, gis_real *dz,
                                 gis_real *dv)
{
    gis_real sz = GIS_R(0.0);
    gis_real sv = GIS_R(0.0);
    int a;
    int b;
    for (a = 0; a < n; ++a) {
        /* pend_v is symmetric (to rounding: its entries are formed as (w_a/S) w_b): its
         * upper triangle, the off-diagonal terms twice */
        gis_real row = GIS_R(0.0);
        GIS_UNROLL
        for (b = a + 1; b < n; ++b) {
            row += lag->pend_v[a][b] * c[b];
        }
        sz += c[a] * lag->pend_z[a];
        sv += c[a] * (lag->pend_v[a][a] * c[a] + GIS_R(2.0) * row);
    }
    *dz = sz;
    *dv = sv;
}

/* Snapshot k's z and v as of now: an open one's with the updates since the last snapshot
 * (pending_n); a closed one's as stored (its updates were folded in at the restart). */
static void current_of(const gis_lag *lag, int k, gis_real *z, gis_real *v)
{
    gis_real dz = GIS_R(0.0);
    gis_real dv = GIS_R(0.0);
    if (k >= lag->closed) {
        pending_n(lag, lag->snap[k].c, lag->n_active, &dz, &dv);
    }
    *z = lag->snap[k].z + dz;
    *v = lag->snap[k].v - dv;
}

/* Defined below, with the snapshots' taking: the restart folds its stretch the same way. */
GIS_NEVER_INLINE void rebase(gis_lag *lag, int n);

gis_status gis_lag_init(gis_lag *lag, const gis_lag_config *cfg)
{
    gis_real needed;
    int i;
    if (lag == NULL || cfg == NULL) {
        return GIS_ERR_NULL;
    }
    if (!gis_isfinite(cfg->lag_s) || !gis_isfinite(cfg->spacing_s) || !(cfg->lag_s > GIS_R(0.0)) ||
        !(cfg->spacing_s > GIS_R(0.0))) {
        return GIS_ERR_CONFIG;
    }
    /* held at most: the snapshots younger than the lag, one per spacing, plus the one taken
     * at the epoch the oldest is given out (an epoch grid off the spacing adds no more:
     * snapshots are at least spacing_s apart) */
    needed = gis_ceil(cfg->lag_s / cfg->spacing_s) + GIS_R(1.0);
    if (needed > GIS_R(GIS_LAG_MAX_SNAPSHOTS)) {
        return GIS_ERR_CONFIG;
    }
    lag->cfg = *cfg;
    lag->count = 0;
    lag->closed = 0;
    lag->has_last = 0;
    lag->last_t.sec = 0;
    lag->last_t.frac = GIS_R(0.0);
    lag->f3_pos = 0;
    lag->n_active = 0;
    lag->n_motion = 0;
    lag->f3_var = GIS_R(0.0);
    for (i = 0; i < GIS_NX; ++i) {
        lag->cap_scale[i] = GIS_R(1.0);
    }
    map_identity(lag);
    return GIS_OK;
}

/* Var(f3) is positive (f3_sigma0 > 0, and an update that would take a variance below 0 is
 * refused); with a configured floor of 0 it could reach 0 with Cov(f3, z) = 0, where this
 * keeps the limit, v, with no branch: far below any variance of f3 (its default floor is
 * 1e-20), so it changes nothing else. */
#define F3_VAR_TINY GIS_R(1e-30)

/* The variance of open snapshot k given f3 at the last epoch (docs/design.md §6b), from
 * its variance v as of now (current_of): v − Cov(f3, z)²/Var(f3), with
 * Cov(δx_now, z) = T c. */
static gis_real tied_variance(const gis_lag *lag, int k, gis_real v)
{
    const gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real cf = GIS_R(0.0);
    int b;
    for (b = 0; b < GIS_NX; ++b) {
        cf += t[lag->f3_pos][b] * lag->snap[k].c[b];
    }
    return v - cf * cf / (lag->f3_var + F3_VAR_TINY);
}

void gis_lag_restart(gis_lag *lag)
{
    int k;
    /* the stretch's snapshots lose their link to f3: their variance given it is the one of
     * the stretch's last epoch, kept */
    for (k = lag->closed; k < lag->count; ++k) {
        gis_real z;
        gis_real v;
        current_of(lag, k, &z, &v);
        lag->snap[k].v_tied = tied_variance(lag, k, v);
    }
    /* the stretch's updates folded into its snapshots as when a snapshot is taken (their
     * c is not used again) */
    rebase(lag, lag->n_active);
    lag->closed = lag->count;
    lag->has_last = 0;
}

/* 1 when some snapshot is still moved by the filter's epochs. */
static int any_open(const gis_lag *lag)
{
    return lag->count > lag->closed;
}

/* dst ← src over n entries. */
GIS_ALWAYS_INLINE void copy_n(gis_real dst[GIS_NX], const gis_real src[GIS_NX], int n)
{
    int j;
    GIS_UNROLL
    for (j = 0; j < n; ++j) {
        dst[j] = src[j];
    }
}

/* acc ← f x over n entries. */
GIS_ALWAYS_INLINE void set_scaled_n(gis_real acc[GIS_NX], gis_real f, const gis_real x[GIS_NX], int n)
{
    int j;
    GIS_UNROLL
    for (j = 0; j < n; ++j) {
        acc[j] = f * x[j];
    }
}

/* acc += f x over n entries. */
GIS_ALWAYS_INLINE void add_scaled_n(gis_real acc[GIS_NX], gis_real f, const gis_real x[GIS_NX], int n)
{
    int j;
    GIS_UNROLL
    for (j = 0; j < n; ++j) {
        acc[j] += f * x[j];
    }
}

/* Row i of T' = Φ T: Σ_e Φ[i][e] T[e], summed in increasing e, every term taken. For a
 * row with zeros (lag_carry_row_sparse) the same sum over Φ[i][e] ≠ 0 only: a skipped
 * term is 0 · T[e][j] = ±0, which leaves a sum unchanged. */
GIS_ALWAYS_INLINE void lag_carry_row_dense(gis_real tn_row[GIS_NX], gis_real t[GIS_NX][GIS_NX],
                                           const gis_real *phi_row, const int *idx, int n)
{
    gis_real acc[GIS_NX];
    int e;
    set_scaled_n(acc, phi_row[idx[0]], t[0], n); /* the first term alone: 0 + x is x */
    GIS_UNROLL
    for (e = 1; e < n; ++e) {
        add_scaled_n(acc, phi_row[idx[e]], t[e], n);
    }
    copy_n(tn_row, acc, n);
}

GIS_ALWAYS_INLINE void lag_carry_row_sparse(gis_real tn_row[GIS_NX], gis_real t[GIS_NX][GIS_NX],
                                            const gis_real *phi_row, const int *idx, int n)
{
    gis_real acc[GIS_NX];
    int j;
    int e;
    GIS_UNROLL
    for (j = 0; j < n; ++j) {
        acc[j] = GIS_R(0.0);
    }
    GIS_UNROLL
    for (e = 0; e < n; ++e) {
        const gis_real f = phi_row[idx[e]];
        if (f != GIS_R(0.0)) {
            add_scaled_n(acc, f, t[e], n);
        }
    }
    copy_n(tn_row, acc, n);
}

/* T' = Φ T, Φ = I + A dt + (A dt)²/2 (docs/design.md §3). The rows of the position and
 * momentum errors (δq, δp: first in the compact order) are nearly full in the 3D scheme
 * (−ω×, Γ and their products), so they are summed without testing each entry; the other
 * states' rows (anomaly, accelerometer, GNSS error: a decay and few couplings) over the
 * nonzeros of Φ's row. Inlined with a constant n by the callers below, as the Kalman
 * core's loops (gis_kalman.c). */
GIS_ALWAYS_INLINE void lag_carry_n(gis_lag *lag, const gis_kf *kf, const gis_matrix *phim, int n)
{
    const gis_real (*const phi)[GIS_NX] = phim->m;
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real (*const tn)[GIS_NX] = lag->map[1 - lag->map_cur];
    int i;
    for (i = 0; i < lag->n_motion; ++i) {
        lag_carry_row_dense(tn[i], t, phi[kf->idx[i]], kf->idx, n);
    }
    for (; i < n; ++i) {
        lag_carry_row_sparse(tn[i], t, phi[kf->idx[i]], kf->idx, n);
    }
    lag->map_cur = 1 - lag->map_cur;
}

void gis_lag_carry(gis_lag *lag, const gis_kf *kf, const gis_matrix *phim)
{
    if (!any_open(lag)) {
        return;
    }
    if (GIS_SPECIALISE && kf->n_active == 8) { /* radius-3d without the GNSS error state */
        lag_carry_n(lag, kf, phim, 8);
    } else {
        lag_carry_n(lag, kf, phim, kf->n_active);
    }
}

/* T' = Φ T with Φ = diag(Φ_K, Φ_D) in the compact order, which is the blocks' order
 * whenever the block form holds (gis_predict2d.h). */
GIS_ALWAYS_INLINE void lag_carry_block_n(gis_lag *lag, const gis_predict2d *m, int n)
{
    const int nd = n - GIS_K2D_N;
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real (*const tn)[GIS_NX] = lag->map[1 - lag->map_cur];
    int i;
    int j;
    int k;
    for (i = 0; i < GIS_K2D_N; ++i) {
        const gis_real *f = m->phi_k[i];
        GIS_UNROLL
        for (j = 0; j < n; ++j) {
            tn[i][j] = f[0] * t[0][j] + f[1] * t[1][j] + f[2] * t[2][j] + f[3] * t[3][j];
        }
    }
    for (i = 0; i < nd; ++i) {
        for (j = 0; j < n; ++j) {
            gis_real s = GIS_R(0.0);
            GIS_UNROLL
            for (k = 0; k < nd; ++k) {
                s += m->phi_d[i][k] * t[GIS_K2D_N + k][j];
            }
            tn[GIS_K2D_N + i][j] = s;
        }
    }
    lag->map_cur = 1 - lag->map_cur;
}

void gis_lag_carry_block(gis_lag *lag, const gis_kf *kf, const gis_predict2d *m)
{
    if (!any_open(lag)) {
        return;
    }
#ifdef GIS_G3_SLOPE_STATE
    lag_carry_block_n(lag, m, kf->n_active); /* the 2D scheme's six states, or seven with the slope */
#else
    (void)kf;
    lag_carry_block_n(lag, m, 6); /* the block form holds with the 2D scheme's six states only */
#endif
}

/* The augmented update (gis/gis_lag.h), after the filter's own, accepted, with u = P h
 * (P before it) in lag->u: w = Tᵀh over the nonzeros of h (one for the velocity and
 * alignment rows, a few for the schemes' measurements; T is not changed by the filter's
 * update), then T −= u wᵀ/S, which is c_j −= (a_j/S) u for every c_j = T c_j at once, and
 * the sums pend_z += w y/S, pend_v += w wᵀ/S, which give every open snapshot its
 * z_j += (a_j/S) y and v_j −= a_j²/S with a_j = wᵀc_j. */
GIS_ALWAYS_INLINE void lag_update_n(gis_lag *lag, const gis_kf *kf, const gis_real h[GIS_NX],
                                    gis_real y, gis_real s, int n)
{
    const gis_real inv_s = GIS_R(1.0) / s;
    const gis_real y_s = y * inv_s;
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real w[GIS_NX];
    int a;
    int b;
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        w[a] = GIS_R(0.0);
    }
    for (b = 0; b < n; ++b) {
        const gis_real hb = h[kf->idx[b]];
        if (hb != GIS_R(0.0)) {
            const gis_real *tb = t[b];
            GIS_UNROLL
            for (a = 0; a < n; ++a) {
                w[a] += tb[a] * hb;
            }
        }
    }
    for (a = 0; a < n; ++a) {
        const gis_real ua = lag->u[a] * inv_s;
        GIS_UNROLL
        for (b = 0; b < n; ++b) {
            t[a][b] -= ua * w[b];
        }
    }
    for (a = 0; a < n; ++a) {
        const gis_real wa = w[a] * inv_s;
        lag->pend_z[a] += w[a] * y_s;
        GIS_UNROLL
        for (b = 0; b < n; ++b) {
            lag->pend_v[a][b] += wa * w[b];
        }
    }
}

void gis_lag_update(gis_lag *lag, const gis_kf *kf, const gis_real h[GIS_NX], gis_real y,
                    gis_real s)
{
    if (GIS_SPECIALISE && kf->n_active == 6) {
        lag_update_n(lag, kf, h, y, s, 6);
    } else if (GIS_SPECIALISE && kf->n_active == 8) {
        lag_update_n(lag, kf, h, y, s, 8);
    } else {
        lag_update_n(lag, kf, h, y, s, kf->n_active);
    }
}

void gis_lag_condition(gis_lag *lag, const gis_kf *kf)
{
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    int a;
    int b;
    for (a = 0; a < kf->n_active; ++a) {
        const gis_real scale = lag->cap_scale[a];
        if (scale != GIS_R(1.0)) {
            for (b = 0; b < kf->n_active; ++b) {
                t[a][b] *= scale;
            }
            lag->cap_scale[a] = GIS_R(1.0);
        }
    }
}

/* The open snapshots brought to this epoch: the updates since the last snapshot folded
 * into each z_j, v_j (pending_n), c_j ← T c_j, then T ← I and the sums cleared. The old
 * c_j in the smoother's scratch (not on the stack: gis/gis_lag.h). */
GIS_ALWAYS_INLINE void rebase_n(gis_lag *lag, int n)
{
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real *const c = lag->scratch;
    int k;
    int a;
    int b;
    for (k = lag->closed; k < lag->count; ++k) {
        gis_lag_snapshot *sn = &lag->snap[k];
        gis_real dz;
        gis_real dv;
        GIS_UNROLL
        for (a = 0; a < n; ++a) {
            c[a] = sn->c[a];
        }
        pending_n(lag, c, n, &dz, &dv);
        sn->z += dz;
        sn->v -= dv;
        for (a = 0; a < n; ++a) {
            gis_real s = GIS_R(0.0);
            GIS_UNROLL
            for (b = 0; b < n; ++b) {
                s += t[a][b] * c[b];
            }
            sn->c[a] = s;
        }
    }
    map_identity(lag);
}

/* Once per spacing; with a constant n for the 3D scheme's eight states, whose shorter
 * spacings it would otherwise weigh on (the 2D scheme's six are cheap either way). Not
 * inlined: its frame stays out of the epoch's. */
GIS_NEVER_INLINE void rebase(gis_lag *lag, int n)
{
    if (GIS_SPECIALISE && n == 8) {
        rebase_n(lag, 8);
    } else {
        rebase_n(lag, n);
    }
}

/* σ of a variance that rounding can take a few ulp below 0: v only decreases from the
 * filter's P_gg, the variance given f3 is a difference of two near ones; clamped, so that
 * σ is always a number. */
static gis_real sigma_of(gis_real v)
{
    return v > GIS_R(0.0) ? gis_sqrt(v) : GIS_R(0.0);
}

/* Snapshot k as an estimate: an open one's variance given f3 from the map, a closed
 * one's as kept at the restart. */
static void estimate_of(const gis_lag *lag, int k, gis_lag_estimate *est)
{
    const gis_lag_snapshot *sn = &lag->snap[k];
    gis_real v;
    est->t = sn->t;
    current_of(lag, k, &est->g3, &v);
    est->g3_sigma = sigma_of(v);
    est->g3_sigma_tied = sigma_of(k < lag->closed ? sn->v_tied : tied_variance(lag, k, v));
}

/* Where f3 is in the filter's compact order, for tied_variance: fixed from a (re)start to
 * the next, so found when a stretch's snapshot is taken. */
static int f3_position(const gis_kf *kf)
{
    int a;
    /* f3 is active in every scheme (f3_sigma0 > 0, gis_config_check): the search ends on it */
    for (a = 0; a < kf->n_active - 1 && kf->idx[a] != GIS_F3; ++a) {
    }
    return a;
}

/* How many of the active states are position and momentum errors: they come first in
 * the compact order (GIS_DQ1 … GIS_DP3 are the lowest indices, gis_state.h). */
static int motion_count(const gis_kf *kf)
{
    int m = 0;
    int a;
    for (a = 0; a < kf->n_active; ++a) {
        m += kf->idx[a] <= GIS_DP3 ? 1 : 0;
    }
    return m;
}

/* After the filter's epoch: give out the oldest snapshot when closed or due (the rest move
 * up: once per spacing, not per epoch), then take this epoch's when the spacing is
 * reached. */
static void end_epoch(gis_lag *lag, const gis_filter_impl *filter, gis_time t,
                      gis_lag_output *lag_out)
{
    int k;
    lag_out->valid = 0;
    lag_out->closed = 0;
    /* every epoch: a restart at the next needs this stretch's last Var(f3) */
    lag->f3_var = filter->kf.p[GIS_F3][GIS_F3];
    if (lag->count > 0 && (lag->closed > 0 || gis_time_diff(t, lag->snap[0].t) >=
                                                  lag->cfg.lag_s - GIS_R(TIME_SLACK_S))) {
        estimate_of(lag, 0, &lag_out->est);
        lag_out->valid = 1;
        lag_out->closed = lag->closed > 0;
        for (k = 1; k < lag->count; ++k) {
            lag->snap[k - 1] = lag->snap[k];
        }
        lag->count -= 1;
        if (lag->closed > 0) {
            lag->closed -= 1;
        }
    }
    if (lag->count < GIS_LAG_MAX_SNAPSHOTS &&
        (!lag->has_last ||
         gis_time_diff(t, lag->last_t) >= lag->cfg.spacing_s - GIS_R(TIME_SLACK_S))) {
        const gis_kf *kf = &filter->kf;
        gis_lag_snapshot *sn = &lag->snap[lag->count];
        int a;
        rebase(lag, kf->n_active);
        sn->t = t;
        sn->z = kf->x[GIS_G3];
        sn->v = kf->p[GIS_G3][GIS_G3];
        sn->v_tied = sn->v;
        lag->f3_pos = f3_position(kf);
        lag->n_active = kf->n_active;
        lag->n_motion = motion_count(kf);
        for (a = 0; a < GIS_NX; ++a) {
            sn->c[a] = a < kf->n_active ? kf->p[kf->idx[a]][GIS_G3] : GIS_R(0.0);
        }
        lag->count += 1;
        lag->has_last = 1;
        lag->last_t = t;
    }
    lag_out->window = lag->count;
}

gis_status gis_lag_step(gis_lag *lag, gis_filter *filter, const gis_input *in, gis_output *out,
                        gis_lag_output *lag_out)
{
    gis_status st;
    if (lag == NULL || filter == NULL || in == NULL || out == NULL || lag_out == NULL) {
        return GIS_ERR_NULL;
    }
    st = gis_filter_step_lagged(filter, lag, in, out);
    if (st == GIS_ERR_NUMERIC) {
        lag->count = 0;
        lag->closed = 0;
        lag->has_last = 0;
        map_identity(lag);
    }
    if (st != GIS_OK) {
        return st;
    }
    end_epoch(lag, gis_impl_const(filter), in->t, lag_out);
    return GIS_OK;
}

int gis_lag_count(const gis_lag *lag)
{
    return lag == NULL ? 0 : lag->count;
}

gis_status gis_lag_window(const gis_lag *lag, int i, gis_lag_estimate *est)
{
    if (lag == NULL || est == NULL) {
        return GIS_ERR_NULL;
    }
    if (i < 0 || i >= lag->count) {
        return GIS_ERR_RANGE;
    }
    estimate_of(lag, i, est);
    return GIS_OK;
}
