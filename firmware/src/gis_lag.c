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

static void map_identity(gis_lag *lag)
{
    int i;
    int j;
    lag->map_cur = 0;
    for (i = 0; i < GIS_NX; ++i) {
        for (j = 0; j < GIS_NX; ++j) {
            lag->map[0][i][j] = i == j ? GIS_R(1.0) : GIS_R(0.0);
        }
    }
}

gis_status gis_lag_init(gis_lag *lag, const gis_lag_config *cfg)
{
    gis_real needed;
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
    lag->f3_var = GIS_R(0.0);
    map_identity(lag);
    return GIS_OK;
}

/* Var(f3) is positive (f3_sigma0 > 0, and an update that would take a variance below 0 is
 * refused); with a configured floor of 0 it could reach 0 with Cov(f3, z) = 0, where this
 * keeps the limit, v, with no branch: far below any variance of f3 (its default floor is
 * 1e-20), so it changes nothing else. */
#define F3_VAR_TINY GIS_R(1e-30)

/* The variance of snapshot sn given f3 at the last epoch (docs/design.md §6b):
 * v − Cov(f3, z)²/Var(f3), with Cov(δx_now, z) = T c. */
static gis_real tied_variance(const gis_lag *lag, const gis_lag_snapshot *sn)
{
    const gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real cf = GIS_R(0.0);
    int b;
    for (b = 0; b < GIS_NX; ++b) {
        cf += t[lag->f3_pos][b] * sn->c[b];
    }
    return sn->v - cf * cf / (lag->f3_var + F3_VAR_TINY);
}

void gis_lag_restart(gis_lag *lag)
{
    int k;
    /* the stretch's snapshots lose their link to f3: their variance given it is the one of
     * the stretch's last epoch, kept */
    for (k = lag->closed; k < lag->count; ++k) {
        lag->snap[k].v_tied = tied_variance(lag, &lag->snap[k]);
    }
    lag->closed = lag->count;
    lag->has_last = 0;
}

/* 1 when some snapshot is still moved by the filter's epochs. */
static int any_open(const gis_lag *lag)
{
    return lag->count > lag->closed;
}

/* T' = Φ T, row by row over the nonzeros of Φ's row: A is sparse (docs/design.md §3) and
 * Φ = I + A dt + (A dt)²/2 keeps most of its zeros. Inlined with a constant n by the
 * callers below, as the Kalman core's loops (gis_kalman.c). */
GIS_ALWAYS_INLINE void lag_carry_n(gis_lag *lag, const gis_kf *kf, const gis_matrix *phim, int n)
{
    const gis_real (*const phi)[GIS_NX] = phim->m;
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real (*const tn)[GIS_NX] = lag->map[1 - lag->map_cur];
    int i;
    int j;
    int e;
    for (i = 0; i < n; ++i) {
        const gis_real *row = phi[kf->idx[i]];
        gis_real acc[GIS_NX];
        GIS_UNROLL
        for (j = 0; j < n; ++j) {
            acc[j] = GIS_R(0.0);
        }
        for (e = 0; e < n; ++e) {
            const gis_real f = row[kf->idx[e]];
            if (f != GIS_R(0.0)) {
                const gis_real *te = t[e];
                GIS_UNROLL
                for (j = 0; j < n; ++j) {
                    acc[j] += f * te[j];
                }
            }
        }
        GIS_UNROLL
        for (j = 0; j < n; ++j) {
            tn[i][j] = acc[j];
        }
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

/* u = P h and w = Tᵀ h, over the nonzeros of h (one for the velocity and alignment rows,
 * a few for the schemes' measurements). */
GIS_ALWAYS_INLINE void lag_gain_direction_n(gis_lag *lag, const gis_kf *kf, const gis_real h[GIS_NX],
                                        int n)
{
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real u[GIS_NX];
    gis_real w[GIS_NX];
    int a;
    int b;
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        u[a] = GIS_R(0.0);
        w[a] = GIS_R(0.0);
    }
    for (b = 0; b < n; ++b) {
        const int ib = kf->idx[b];
        const gis_real hb = h[ib];
        if (hb != GIS_R(0.0)) {
            const gis_real *tb = t[b];
            GIS_UNROLL
            for (a = 0; a < n; ++a) {
                u[a] += kf->p[kf->idx[a]][ib] * hb;
                w[a] += tb[a] * hb;
            }
        }
    }
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        lag->u[a] = u[a];
        lag->w[a] = w[a];
    }
}

void gis_lag_gain_direction(gis_lag *lag, const gis_kf *kf, const gis_real h[GIS_NX])
{
    if (GIS_SPECIALISE && kf->n_active == 6) {
        lag_gain_direction_n(lag, kf, h, 6);
    } else if (GIS_SPECIALISE && kf->n_active == 8) {
        lag_gain_direction_n(lag, kf, h, 8);
    } else {
        lag_gain_direction_n(lag, kf, h, kf->n_active);
    }
}

/* The augmented update (gis/gis_lag.h): a_j = wᵀc_j, z_j += (a_j/S) y, v_j −= a_j²/S,
 * and T −= u wᵀ/S, which is c_j −= (a_j/S) u for every c_j = T c_j at once. */
GIS_ALWAYS_INLINE void lag_update_n(gis_lag *lag, gis_real y, gis_real s, int n)
{
    const gis_real inv_s = GIS_R(1.0) / s;
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real w[GIS_NX];
    int k;
    int a;
    int b;
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        w[a] = lag->w[a];
    }
    for (k = lag->closed; k < lag->count; ++k) {
        gis_lag_snapshot *sn = &lag->snap[k];
        gis_real dot = GIS_R(0.0);
        gis_real gain;
        GIS_UNROLL
        for (a = 0; a < n; ++a) {
            dot += w[a] * sn->c[a];
        }
        gain = dot * inv_s;
        sn->z += gain * y;
        sn->v -= gain * dot;
    }
    for (a = 0; a < n; ++a) {
        const gis_real ua = lag->u[a] * inv_s;
        GIS_UNROLL
        for (b = 0; b < n; ++b) {
            t[a][b] -= ua * w[b];
        }
    }
}

void gis_lag_update(gis_lag *lag, const gis_kf *kf, gis_real y, gis_real s)
{
    if (GIS_SPECIALISE && kf->n_active == 6) {
        lag_update_n(lag, y, s, 6);
    } else if (GIS_SPECIALISE && kf->n_active == 8) {
        lag_update_n(lag, y, s, 8);
    } else {
        lag_update_n(lag, y, s, kf->n_active);
    }
}

void gis_lag_condition(gis_lag *lag, const gis_kf *kf, const gis_real before[GIS_NX],
                       const gis_real cap_var[GIS_NX])
{
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    int a;
    int b;
    for (a = 0; a < kf->n_active; ++a) {
        const int i = kf->idx[a];
        if (before[i] > cap_var[i]) {
            /* row i of P scaled: so is δx_i's covariance with every z, T's row i */
            const gis_real scale = gis_sqrt(cap_var[i] / before[i]);
            for (b = 0; b < kf->n_active; ++b) {
                t[a][b] *= scale;
            }
        }
    }
}

/* The open snapshots brought to this epoch, c_j ← T c_j, and T ← I. */
static void rebase(gis_lag *lag, int n)
{
    gis_real (*const t)[GIS_NX] = lag->map[lag->map_cur];
    gis_real *const tmp = lag->scratch;
    int k;
    int a;
    int b;
    for (k = lag->closed; k < lag->count; ++k) {
        gis_real *c = lag->snap[k].c;
        for (a = 0; a < n; ++a) {
            gis_real s = GIS_R(0.0);
            for (b = 0; b < n; ++b) {
                s += t[a][b] * c[b];
            }
            tmp[a] = s;
        }
        for (a = 0; a < n; ++a) {
            c[a] = tmp[a];
        }
    }
    map_identity(lag);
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
    est->t = sn->t;
    est->g3 = sn->z;
    est->g3_sigma = sigma_of(sn->v);
    est->g3_sigma_tied = sigma_of(k < lag->closed ? sn->v_tied : tied_variance(lag, sn));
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
