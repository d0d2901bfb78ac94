#include "gis_kalman.h"

#include <stddef.h>

int gis_active_indices(const unsigned char active[GIS_NX], int idx[GIS_NX])
{
    int n = 0;
    int i;
    for (i = 0; i < GIS_NX; ++i) {
        if (active[i]) {
            idx[n] = i;
            ++n;
        }
    }
    return n;
}

/* For the 2D scheme's layout the core's loops index P with these constants instead of
 * kf->idx, so that an unrolled loop addresses each entry directly: the same operations in
 * the same order, so the same numbers bit for bit, at a fraction of the address
 * arithmetic. */
static const int layout_2d[GIS_KF_LAYOUT_2D_N] = {GIS_KF_LAYOUT_2D_STATES};

void gis_kf_activate(gis_kf *kf)
{
    int a;
    kf->n_active = gis_active_indices(kf->active, kf->idx);
    kf->layout_2d = kf->n_active == GIS_KF_LAYOUT_2D_N;
    for (a = 0; a < GIS_KF_LAYOUT_2D_N && kf->layout_2d; ++a) {
        kf->layout_2d = kf->idx[a] == layout_2d[a];
    }
}

/* v ← Φ v on the n states idx (the active ones, increasing); the others are not read or
 * written: the state's prediction. */
static void transition_active(const int idx[GIS_NX], int n, const gis_matrix *phim, gis_real v[GIS_NX])
{
    const gis_real (*const phi)[GIS_NX] = phim->m;
    gis_real vn[GIS_NX];
    int i;
    int k;
    for (i = 0; i < n; ++i) {
        gis_real s = GIS_R(0.0);
        for (k = 0; k < n; ++k) {
            s += phi[idx[i]][idx[k]] * v[idx[k]];
        }
        vn[i] = s;
    }
    for (i = 0; i < n; ++i) {
        v[idx[i]] = vn[i];
    }
}

void gis_kf_predict(gis_kf *kf, const gis_matrix *phim, const gis_matrix *qdm,
                    gis_matrix *workm)
{
    const gis_real (*const phi)[GIS_NX] = phim->m;
    const gis_real (*const qd)[GIS_NX] = qdm->m;
    gis_real (*const work)[GIS_NX] = workm->m;
    int idx[GIS_NX];
    const int n = gis_active_indices(kf->active, idx);
    int i;
    int j;
    int k;
    /* everything on the active block only; inhibited rows and columns stay 0 */
    transition_active(idx, n, phim, kf->x);
    /* work = Φ P, skipping the zeros of the sparse Φ */
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            work[idx[i]][idx[j]] = GIS_R(0.0);
        }
        for (k = 0; k < n; ++k) {
            const gis_real f = phi[idx[i]][idx[k]];
            if (f == GIS_R(0.0)) {
                continue;
            }
            for (j = 0; j < n; ++j) {
                work[idx[i]][idx[j]] += f * kf->p[idx[k]][idx[j]];
            }
        }
    }
    /* P = work Φᵀ + Q, upper triangle computed, mirrored (exact symmetry) */
    for (i = 0; i < n; ++i) {
        for (j = i; j < n; ++j) {
            gis_real s = GIS_R(0.0);
            for (k = 0; k < n; ++k) {
                const gis_real f = phi[idx[j]][idx[k]];
                if (f != GIS_R(0.0)) {
                    s += work[idx[i]][idx[k]] * f;
                }
            }
            s += GIS_R(0.5) * (qd[idx[i]][idx[j]] + qd[idx[j]][idx[i]]);
            kf->p[idx[i]][idx[j]] = s;
            kf->p[idx[j]][idx[i]] = s;
        }
    }
}

/* The update on the n active states ix (kf->idx, or layout_2d when they are those), in
 * compact order (a, b index ix). Inlined with a constant n and ix by gis_kf_update_scalar,
 * so that the compiler lays the loops out straight for the filter's usual layout. */
GIS_ALWAYS_INLINE void update_n(gis_kf *kf, const gis_real h[GIS_NX], gis_real z, gis_real r,
                                gis_real gate, int force, gis_kf_update_result *result,
                                gis_real ph_out[GIS_NX], const int *ix, int n)
{
    gis_real u[GIS_NX]; /* P Hᵀ */
    gis_real k_gain[GIS_NX];
    gis_real hx = GIS_R(0.0);
    gis_real s = r;
    gis_real y;
    int a;
    int b;
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        hx += h[ix[a]] * kf->x[ix[a]];
    }
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        const gis_real *pa = kf->p[ix[a]];
        gis_real acc = GIS_R(0.0);
        GIS_UNROLL
        for (b = 0; b < n; ++b) {
            acc += pa[ix[b]] * h[ix[b]];
        }
        u[a] = acc;
        s += h[ix[a]] * acc;
    }
    if (ph_out != NULL) {
        GIS_UNROLL
        for (a = 0; a < n; ++a) {
            ph_out[a] = u[a];
        }
    }
    y = z - hx;
    result->innovation = y;
    result->s = s;
    result->nis = (s > GIS_R(0.0) && gis_isfinite(s)) ? y * y / s : GIS_R(-1.0);
    /* S = 0 is tested; a non-finite S or y needs a non-finite P or z, which the filter's
     * input checks and finiteness test keep out */
    if (!(s > GIS_R(0.0)) || !gis_isfinite(s) || !gis_isfinite(y)) {
        result->outcome = GIS_KF_REFUSED;
        return;
    }
    if (!force && gate > GIS_R(0.0) && y * y > gate * gate * s) {
        result->outcome = GIS_KF_GATED;
        return;
    }
    /* The new variance P_ii − u_i²/S must stay non-negative (PX4's
     * checkAndFixCovarianceUpdate): otherwise P was not positive definite; refuse. */
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        k_gain[a] = u[a] / s;
        if (kf->p[ix[a]][ix[a]] - k_gain[a] * u[a] < GIS_R(0.0)) {
            result->outcome = GIS_KF_REFUSED;
            return;
        }
    }
    /* P' = P − K uᵀ with the optimal gain K = u/S (docs/design.md §3). The Joseph form
     * (I − K H) P (I − K H)ᵀ + K R Kᵀ expands to P − K uᵀ − u Kᵀ + S K Kᵀ, the same value
     * with three roundings more per entry: for the optimal gain it adds nothing. Symmetry
     * is kept by forming the upper triangle once and mirroring it; a variance that
     * rounding would turn negative was refused above. */
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        gis_real *pa = kf->p[ix[a]];
        const gis_real ka = k_gain[a];
        kf->x[ix[a]] += ka * y;
        GIS_UNROLL
        for (b = a; b < n; ++b) {
            const gis_real pij = pa[ix[b]] - ka * u[b];
            pa[ix[b]] = pij;
            kf->p[ix[b]][ix[a]] = pij;
        }
    }
    result->outcome = GIS_KF_ACCEPTED;
}

void gis_kf_update_scalar(gis_kf *kf, const gis_real h[GIS_NX], gis_real z, gis_real r,
                          gis_real gate, int force, gis_kf_update_result *result,
                          gis_real ph_out[GIS_NX])
{
    if (GIS_SPECIALISE && kf->layout_2d) {
        update_n(kf, h, z, r, gate, force, result, ph_out, layout_2d, GIS_KF_LAYOUT_2D_N);
    } else {
        update_n(kf, h, z, r, gate, force, result, ph_out, kf->idx, kf->n_active);
    }
}

GIS_ALWAYS_INLINE int condition_n(gis_kf *kf, const gis_real floor_var[GIS_NX],
                                  const gis_real cap_var[GIS_NX], gis_real scale_out[GIS_NX],
                                  const int *ix, int n)
{
    /* no symmetrisation: every writer of P (both predictions, the update, the cap below)
     * writes a pair of mirrored entries with one value, so P is exactly symmetric */
    int scaled = 0;
    int a;
    int j;
    GIS_UNROLL
    for (a = 0; a < n; ++a) {
        const int i = ix[a];
        if (kf->p[i][i] < floor_var[i]) {
            kf->p[i][i] = floor_var[i];
        }
        if (kf->p[i][i] > cap_var[i]) {
            /* scale row and column i by c: P stays PSD, variance becomes the cap */
            const gis_real c = gis_sqrt(cap_var[i] / kf->p[i][i]);
            scaled += 1;
            if (scale_out != NULL) {
                scale_out[a] = c;
            }
            for (j = 0; j < GIS_NX; ++j) {
                kf->p[i][j] *= c;
                kf->p[j][i] *= c;
            }
        }
    }
    return scaled;
}

/* The sum of the active entries of x and P in the rows a0 ≤ a < a1 of the compact order. */
GIS_ALWAYS_INLINE gis_real sum_rows(const gis_kf *kf, const int *ix, int n, int a0, int a1)
{
    gis_real s = GIS_R(0.0);
    int a;
    int b;
    GIS_UNROLL
    for (a = a0; a < a1; ++a) {
        const gis_real *pa = kf->p[ix[a]];
        s += kf->x[ix[a]];
        GIS_UNROLL
        for (b = 0; b < n; ++b) {
            s += pa[ix[b]];
        }
    }
    return s;
}

GIS_ALWAYS_INLINE int is_finite_n(const gis_kf *kf, const int *ix, int n)
{
    /* a sum is finite only when every term is (NaN and ±Inf propagate; the variances are
     * capped far below overflow, so a finite sum of finite terms cannot overflow). The
     * rows' two halves are summed apart and added at the end: two independent chains of
     * additions, half as long, which the processor overlaps (the answer does not depend on
     * the grouping). */
    return gis_isfinite(sum_rows(kf, ix, n, 0, n / 2) + sum_rows(kf, ix, n, n / 2, n));
}

int gis_kf_condition(gis_kf *kf, const gis_real floor_var[GIS_NX],
                     const gis_real cap_var[GIS_NX], gis_real scale_out[GIS_NX])
{
    if (GIS_SPECIALISE && kf->layout_2d) { /* see gis_kf_update_scalar */
        return condition_n(kf, floor_var, cap_var, scale_out, layout_2d, GIS_KF_LAYOUT_2D_N);
    }
    return condition_n(kf, floor_var, cap_var, scale_out, kf->idx, kf->n_active);
}

int gis_kf_is_finite(const gis_kf *kf)
{
    return GIS_SPECIALISE && kf->layout_2d ? is_finite_n(kf, layout_2d, GIS_KF_LAYOUT_2D_N)
                                           : is_finite_n(kf, kf->idx, kf->n_active);
}
