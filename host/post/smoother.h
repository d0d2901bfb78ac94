/* Fixed-interval Rauch–Tung–Striebel smoother of the flight filter (gis run --smooth).
 *
 * The backward pass needs, per epoch, on the active states (n of them: 6 for dalembert-2d,
 * up to 10 for radius-3d with the GNSS error and slope states): the filtered error state
 * after the closed-loop reset, the correction that reset applied, the filtered covariance,
 * the transition and process noise that predicted into the epoch, and the epoch itself:
 * 2 + 2n + n² + n(n+1) doubles. Rather than spill those (1.8 kB per epoch), the final forward pass checkpoints
 * the filter (its whole storage) at the start of every segment of RTS_SEGMENT epochs; the
 * backward pass takes the segments from the last, re-runs each from its checkpoint over
 * the replay file (line_pass.h: the same inputs, configuration and row policy, so the
 * same records bit for bit), holds that segment's records in memory and smooths it. Disk:
 * sizeof(gis_filter) per segment, under 2 bytes per epoch; memory: one segment (under
 * 11 MB), whatever the line's length; time: one more forward pass.
 *
 * With closed-loop resets the smoothed error state is referred to the corrected
 * trajectory: x_s(k) = x_f(k) + C_k (x_s(k+1) + c(k+1) − Φ x_f(k)),
 * C_k = P_f(k) Φᵀ P_p(k+1)⁻¹, P_s(k) = P_f(k) + C_k (P_s(k+1) − P_p(k+1)) C_kᵀ,
 * with c(k+1) the correction applied at k+1. */
#ifndef GIS_HOST_SMOOTHER_H
#define GIS_HOST_SMOOTHER_H

#include <stddef.h>
#include <stdio.h>

#include "gis/gis_filter.h"

#define RTS_SEGMENT 4096L /* epochs re-run and smoothed at once */
#define RTS_VALUES 3      /* doubles per epoch of the backward pass: g3_s, σ, σ given f3 */

typedef struct {
    FILE *fp;            /* the checkpoints, one gis_filter per segment */
    char path[4200];
    long n_records;      /* epochs of the final pass */
    long n_checkpoints;  /* segments */
    int na;              /* active states */
    int idx[GIS_NX];     /* their indices */
    size_t rec_doubles;  /* doubles per epoch in a segment's records */
    /* the vertical accelerometer's bias instability (a first-order Gauss–Markov wander the
     * filter's constant f3 does not follow), added to σ given f3 as its departure from the
     * line's mean (bias_drift.h); 0: none stated. Set after rts_open. */
    double drift_sigma;  /* m/s², its σ */
    double drift_tau_s;  /* s, its correlation time */
} rts_store;

/* Create the checkpoint file next to near_path. 0 ok, -1 with message. */
int rts_open(rts_store *rs, const char *near_path, const gis_config *cfg, char *err,
             size_t errlen);

/* Before the final pass steps its next epoch (the replay's records in order): the
 * checkpoint at a segment start. 0 ok, -1 write failed. */
int rts_before_epoch(rts_store *rs, const gis_filter *filter);

/* Backward pass over the replay the final pass read (with its configuration cfg): writes
 * (g3_s m/s², σ m/s², σ given f3 m/s²) for every epoch to out (RTS_VALUES doubles each, in
 * epoch order, by record index); σ given f3 = √(P_gg − P_gf²/P_ff + V_b(t)) of the
 * smoothed covariance, the line's constant offset (the vertical accelerometer bias, which
 * only g3 − f3 sees and a survey's ties remove) apart, with V_b(t) the wander of that bias
 * about its mean over the line's span (drift_sigma, drift_tau_s; docs/design.md §6). An epoch the filter refused has NaN (the merge repeats the previous value); an
 * epoch that (re)initialised the filter starts a smoothing interval. 0 ok, -1 with
 * message. */
int rts_backward(rts_store *rs, FILE *replay, const gis_config *cfg, FILE *out, char *err,
                 size_t errlen);

void rts_close(rts_store *rs);

#endif
