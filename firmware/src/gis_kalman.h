/* Kalman filter core on the fixed state layout: covariance prediction and the scalar
 * measurement update, with the safeguards of flight estimators (PX4 EKF2, ArduPilot EKF3, the Crazyflie Kalman core):
 * the optimal-gain update P − K uᵀ, exact symmetry (mirrored writes), variance floors and caps, refusal of an update that
 * would make a variance negative, and a normalised innovation gate. Inhibited states are
 * skipped everywhere. All memory is the caller's. */
#ifndef GIS_KALMAN_H
#define GIS_KALMAN_H

#include "gis/gis_real.h"
#include "gis/gis_state.h"

typedef struct {
    gis_real x[GIS_NX];         /* state estimate, units of gis_state.h */
    gis_real p[GIS_NX][GIS_NX]; /* covariance, products of those units */
    unsigned char active[GIS_NX]; /* 1: estimated, 0: inhibited (row/column kept 0) */
    int n_active;                 /* how many are active: set by gis_kf_activate */
    int idx[GIS_NX];              /* their indices in increasing order: the same */
    int layout_2d;                /* 1: idx is the 2D scheme's six states (δq1 δq2 δp1 δp2
                                     g3 f3), for the core's constant-index forms: the same */
} gis_kf;

/* The 2D scheme's six states in increasing order (δq1 δq2 δp1 δp2 g3 f3), the filter's
 * usual layout: the core's constant-index forms are for it (layout_2d), and the 2D
 * scheme's block prediction orders its blocks by it (gis_predict2d.c). A list, to go
 * inside an initialiser's braces. */
#define GIS_KF_LAYOUT_2D_N 6
#define GIS_KF_LAYOUT_2D_STATES GIS_DQ1, GIS_DQ2, GIS_DP1, GIS_DP2, GIS_G3, GIS_F3

/* Indices of the active states (flag 1) in increasing order into idx; returns how many. */
int gis_active_indices(const unsigned char active[GIS_NX], int idx[GIS_NX]);

/* Derive n_active, idx and layout_2d from active; call after every change of active. */
void gis_kf_activate(gis_kf *kf);

/* Outcome of one scalar update. */
typedef enum {
    GIS_KF_ACCEPTED = 0,
    GIS_KF_GATED = 1,    /* normalised innovation beyond the gate: not applied */
    GIS_KF_REFUSED = 2   /* would make a variance negative, or S not positive: not applied */
} gis_kf_outcome;

typedef struct {
    gis_real innovation; /* measurement units, y − H x */
    gis_real s;          /* innovation variance H P Hᵀ + R */
    gis_real nis;        /* normalised innovation squared y²/S */
    gis_kf_outcome outcome;
} gis_kf_update_result;

/* x ← Φ x, P ← Φ P Φᵀ + Q on the active states. work is caller scratch. */
void gis_kf_predict(gis_kf *kf, const gis_matrix *phi, const gis_matrix *qd,
                    gis_matrix *work);

/* Scalar update with measurement residual z (the measurement minus its value at the
 * nominal state, so the innovation is z − H x), row h and noise variance r.
 * gate: reject when y²/S > gate² (gate ≤ 0 disables). force: apply even beyond the gate.
 * ph_out: NULL, or where P hᵀ (P as before the update) is written in compact order
 * (kf->idx), whatever the outcome: the fixed-lag smoother's u (gis_lag.c). */
void gis_kf_update_scalar(gis_kf *kf, const gis_real h[GIS_NX], gis_real z, gis_real r,
                          gis_real gate, int force, gis_kf_update_result *result,
                          gis_real ph_out[GIS_NX]);

/* Raise variances below floor, scale down rows/columns whose variance exceeds cap (keeps
 * P positive semi-definite and exactly symmetric). P is not symmetrised: every function
 * here writes mirrored entries with one value. Returns how many were scaled; scale_out:
 * NULL, or where each scaled state's factor √(cap/P_ii) is written, in compact order
 * (kf->idx; the other entries are left as they are): the fixed-lag smoother's. */
int gis_kf_condition(gis_kf *kf, const gis_real floor_var[GIS_NX],
                     const gis_real cap_var[GIS_NX], gis_real scale_out[GIS_NX]);

/* 1 when every active entry of x and P is finite. */
int gis_kf_is_finite(const gis_kf *kf);

#endif
