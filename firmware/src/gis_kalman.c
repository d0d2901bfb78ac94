#include "gis/gis_kalman.h"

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

void gis_kf_predict(gis_kf *kf, const gis_matrix *phim, const gis_matrix *qdm,
                    gis_matrix *workm)
{
    const gis_real (*const phi)[GIS_NX] = phim->m;
    const gis_real (*const qd)[GIS_NX] = qdm->m;
    gis_real (*const work)[GIS_NX] = workm->m;
    gis_real xn[GIS_NX];
    int idx[GIS_NX];
    const int n = gis_active_indices(kf->active, idx);
    int i;
    int j;
    int k;
    /* everything on the active block only; inhibited rows and columns stay 0 */
    for (i = 0; i < n; ++i) {
        gis_real s = GIS_R(0.0);
        for (k = 0; k < n; ++k) {
            s += phi[idx[i]][idx[k]] * kf->x[idx[k]];
        }
        xn[i] = s;
    }
    for (i = 0; i < n; ++i) {
        kf->x[idx[i]] = xn[i];
    }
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

void gis_kf_update_scalar(gis_kf *kf, const gis_real h[GIS_NX], gis_real z, gis_real r,
                          gis_real gate, int force, gis_kf_update_result *result)
{
    const unsigned char *act = kf->active;
    gis_real u[GIS_NX]; /* P Hᵀ */
    gis_real k_gain[GIS_NX];
    gis_real hx = GIS_R(0.0);
    gis_real s = r;
    gis_real y;
    int i;
    int j;
    for (i = 0; i < GIS_NX; ++i) {
        gis_real acc = GIS_R(0.0);
        if (act[i]) {
            for (j = 0; j < GIS_NX; ++j) {
                if (act[j] && h[j] != GIS_R(0.0)) {
                    acc += kf->p[i][j] * h[j];
                }
            }
            hx += h[i] * kf->x[i];
        }
        u[i] = acc;
    }
    for (i = 0; i < GIS_NX; ++i) {
        if (act[i]) {
            s += h[i] * u[i];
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
    for (i = 0; i < GIS_NX; ++i) {
        k_gain[i] = act[i] ? u[i] / s : GIS_R(0.0);
        if (act[i] && kf->p[i][i] - k_gain[i] * u[i] < GIS_R(0.0)) {
            result->outcome = GIS_KF_REFUSED;
            return;
        }
    }
    /* Joseph form for a scalar measurement:
     * P' = (I − K H) P (I − K H)ᵀ + K R Kᵀ = P − K uᵀ − u Kᵀ + S K Kᵀ, evaluated as
     * written (not collapsed to P − K uᵀ) so that rounding keeps it symmetric and PSD. */
    for (i = 0; i < GIS_NX; ++i) {
        if (!act[i]) {
            continue;
        }
        kf->x[i] += k_gain[i] * y;
        for (j = i; j < GIS_NX; ++j) {
            if (act[j]) {
                const gis_real pij = kf->p[i][j] - k_gain[i] * u[j] - u[i] * k_gain[j] +
                                     s * k_gain[i] * k_gain[j];
                kf->p[i][j] = pij;
                kf->p[j][i] = pij;
            }
        }
    }
    result->outcome = GIS_KF_ACCEPTED;
}

void gis_kf_condition(gis_kf *kf, const gis_real floor_var[GIS_NX],
                      const gis_real cap_var[GIS_NX])
{
    int i;
    int j;
    for (i = 0; i < GIS_NX; ++i) {
        for (j = i + 1; j < GIS_NX; ++j) {
            const gis_real m = GIS_R(0.5) * (kf->p[i][j] + kf->p[j][i]);
            kf->p[i][j] = m;
            kf->p[j][i] = m;
        }
    }
    for (i = 0; i < GIS_NX; ++i) {
        if (!kf->active[i]) {
            continue;
        }
        if (kf->p[i][i] < floor_var[i]) {
            kf->p[i][i] = floor_var[i];
        }
        if (kf->p[i][i] > cap_var[i]) {
            /* scale row and column i by c: P stays PSD, variance becomes the cap */
            const gis_real c = gis_sqrt(cap_var[i] / kf->p[i][i]);
            for (j = 0; j < GIS_NX; ++j) {
                kf->p[i][j] *= c;
                kf->p[j][i] *= c;
            }
        }
    }
}

int gis_kf_is_finite(const gis_kf *kf)
{
    int i;
    int j;
    for (i = 0; i < GIS_NX; ++i) {
        if (!kf->active[i]) {
            continue;
        }
        if (!gis_isfinite(kf->x[i])) {
            return 0;
        }
        for (j = 0; j < GIS_NX; ++j) {
            if (kf->active[j] && !gis_isfinite(kf->p[i][j])) {
                return 0;
            }
        }
    }
    return 1;
}
