/* Gravity on board a fixed time behind the aircraft: the fixed-lag smoother of g3
 * (docs/design.md §6b).
 *
 * Every spacing_s the filter's g3 is kept as a snapshot: its value z, its variance v and
 * its cross-covariance c = Cov(δx, z) with the filter's error state. A snapshot never
 * changes, so it is a state of an augmented filter with Φ = 1 and no noise, and each epoch
 * moves only its own numbers: c ← Φ c at the prediction, and at each scalar update (row h,
 * innovation y, variance S, u = P h before it, a = cᵀh) z ← z + (a/S) y, v ← v − a²/S,
 * c ← c − (a/S) u. z and √v are then at every moment the fixed-interval smoothed g3 of the
 * snapshot's epoch from the data so far; when its age reaches lag_s it is given out. No
 * backward pass, no stored records: memory is set by the number of snapshots,
 * lag_s / spacing_s, whatever the line's length.
 *
 * Every open snapshot's c goes through the same maps, so they are kept at the epoch of the
 * newest snapshot, c_j(now) = T c_j, and only T (n × n, n the active states) is carried:
 * T ← Φ T at the prediction; at an update, with w = Tᵀh, a_j = wᵀc_j and
 * T ← T − u wᵀ/S. As c_j does not change between two snapshots, neither do z_j and v_j
 * need to: Σ a_j y/S = c_jᵀ Σ w y/S and Σ a_j²/S = c_jᵀ (Σ w wᵀ/S) c_j, so an update adds
 * to those two sums only, and they are folded into every z_j, v_j when the next snapshot
 * is taken (and read through them in between). The prediction and the update then cost
 * the same for any number of snapshots. When a snapshot is taken the others are brought
 * to its epoch (c_j ← T c_j) and T restarts at I: T never spans more than one spacing,
 * and no inverse is ever formed.
 *
 * All memory is the caller's (one gis_lag, sizeof in README); no heap, no stdio, no mutable
 * globals; every loop is bounded by GIS_LAG_MAX_SNAPSHOTS. */
#ifndef GIS_LAG_H
#define GIS_LAG_H

#include "gis_filter.h"
#include "gis_real.h"
#include "gis_state.h"
#include "gis_status.h"
#include "gis_time.h"

/* Snapshots one gis_lag holds, fixed at compile time: lag_s / spacing_s + 1 must not
 * exceed it (gis_lag_init). 16 holds 120 s at one snapshot per 10 s, or 60 s at one per
 * 5 s; the cost per epoch grows with the snapshots in use, not with this bound. */
#ifndef GIS_LAG_MAX_SNAPSHOTS
#define GIS_LAG_MAX_SNAPSHOTS 16
#endif

typedef struct {
    gis_real lag_s;     /* s, the age at which a snapshot's estimate is given out, > 0 */
    gis_real spacing_s; /* s, least time between snapshots (the output's decimation), > 0 */
} gis_lag_config;

/* One smoothed value of g3. */
typedef struct {
    gis_time t;        /* s, the epoch it refers to (a past epoch of the filter) */
    gis_real g3;       /* m/s², the anomaly g3 there, smoothed by the data until now */
    gis_real g3_sigma; /* m/s², its standard deviation */
    gis_real g3_sigma_tied; /* m/s², its standard deviation given the filter's f3 (the
                               vertical accelerometer's bias, a constant offset of the
                               line that a survey's ties fix): √(v − Cov(f3, z)²/Var(f3)),
                               docs/design.md §6b */
} gis_lag_estimate;

/* What one epoch gives out: at most one estimate. */
typedef struct {
    int valid;            /* 1: est is given out at this epoch; 0: none */
    int closed;           /* 1: est belongs to the stretch before a restart of the filter
                             and is final, though younger than the lag (the stretch's last
                             snapshots drain one per epoch after it) */
    gis_lag_estimate est; /* when valid */
    int window;           /* snapshots still held after this epoch */
} gis_lag_output;

/* One snapshot (the library's; read through gis_lag_window). */
typedef struct {
    gis_time t;         /* s, its epoch */
    gis_real z;         /* m/s², smoothed g3 of that epoch */
    gis_real v;         /* (m/s²)², its variance */
    gis_real v_tied;    /* (m/s²)², its variance given f3, set when the snapshot is closed
                           by a restart (open snapshots compute it when read) */
    gis_real c[GIS_NX]; /* Cov(δx, z) at the newest snapshot's epoch (Cov(δx_now, z) =
                           T c) on the filter's active states in increasing order
                           (compact): units of gis_state.h times m/s² */
} gis_lag_snapshot;

/* The smoother's storage: give it to gis_lag_init, then to gis_lag_step with its filter;
 * do not write it. */
typedef struct {
    gis_lag_config cfg;
    gis_lag_snapshot snap[GIS_LAG_MAX_SNAPSHOTS]; /* oldest first */
    int count;           /* snapshots held */
    int closed;          /* of them, the first ones that belong to a stretch before a
                            restart: no longer moved, given out first */
    int has_last;        /* 1 once a snapshot was taken since the last (re)start */
    gis_time last_t;     /* s, epoch of that snapshot */
    gis_real map[2][GIS_NX][GIS_NX]; /* T, compact order (units of gis_state.h over each
                                        other), and the scratch of its next value */
    int map_cur;                     /* which of the two is T */
    gis_real pend_z[GIS_NX];         /* Σ w y/S over the updates since T was last I
                                        (compact; units of gis_state.h⁻¹ times m/s²):
                                        every open z_j is z_j + c_jᵀ pend_z */
    gis_real pend_v[GIS_NX][GIS_NX]; /* Σ w wᵀ/S over the same updates (units of
                                        gis_state.h over each other, inverted): every
                                        open v_j is v_j − c_jᵀ pend_v c_j */
    int f3_pos;          /* f3's place in the compact order of the current stretch */
    int n_active;        /* the filter's active states over the current stretch */
    int n_motion;        /* of them, the position and momentum errors (δq, δp: the first
                            in the compact order) */
    gis_real f3_var;     /* (m/s²)², the filter's Var(f3) at the end of the last epoch */
    /* The library's scratch within an epoch, kept off the stack so that an epoch's stack
     * is the same with a lag: an update's u = P h (compact, written by the filter's
     * update), one snapshot's covariances as a snapshot is taken (T c), and the
     * factors of the filter's conditioning (1 but for a state whose variance it just
     * capped). */
    gis_real u[GIS_NX];
    gis_real cap_scale[GIS_NX];
    gis_real scratch[GIS_NX];
} gis_lag;

/* Prepare lag with cfg (copied). GIS_ERR_CONFIG (lag untouched) for a lag or spacing not
 * positive and finite, or for more snapshots than GIS_LAG_MAX_SNAPSHOTS. */
gis_status gis_lag_init(gis_lag *lag, const gis_lag_config *cfg);

/* gis_filter_step of filter with the smoother carried along: out as gis_filter_step's,
 * and lag_out the estimate given out at this epoch, if any. One lag per filter, stepped
 * at every epoch with it (an epoch stepped without it breaks the link: gis_lag_init again).
 * The first snapshot is taken at the first epoch stepped, after a restart at the restart's
 * epoch. On a status other than GIS_OK nothing changes (GIS_ERR_NUMERIC: the filter
 * restarts and the window is emptied, its values being no better than the state that
 * failed). */
gis_status gis_lag_step(gis_lag *lag, gis_filter *filter, const gis_input *in, gis_output *out,
                        gis_lag_output *lag_out);

/* Snapshots held now. */
int gis_lag_count(const gis_lag *lag);

/* The i-th snapshot held (0: the oldest), smoothed by the data so far: at the end of a
 * line the estimates of its last lag_s. GIS_ERR_RANGE when i is not below gis_lag_count. */
gis_status gis_lag_window(const gis_lag *lag, int i, gis_lag_estimate *est);

#endif
