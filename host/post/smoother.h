/* Fixed-interval Rauch–Tung–Striebel smoother of the flight filter (gis run --smooth).
 *
 * The forward pass records, per epoch, what the backward pass needs on the active states
 * (n of them: 6 for dalembert-2d, 8 for radius-3d): the filtered error state after the
 * closed-loop reset, the correction that reset applied, the filtered covariance, and the
 * transition and process noise that predicted into the epoch. That is 1 + 2n + n² +
 * n(n+1) doubles: 728 bytes per epoch for dalembert-2d (2.6 GB for a 10-hour 100 Hz
 * line), spilled to a temporary file, never held in memory; the backward pass reads it
 * in blocks from the end.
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

typedef struct {
    FILE *fp;
    char path[4200];
    long n_records;
    int na;              /* active states */
    int idx[GIS_NX];     /* their indices */
    size_t rec_doubles;
} rts_store;

/* Create the spill file next to near_path. 0 ok, -1 with message. */
int rts_open(rts_store *rs, const char *near_path, const gis_config *cfg, char *err,
             size_t errlen);

/* Record the epoch just processed. ok = 0 for an epoch the filter refused (it then
 * carries the previous value); segment_start for an epoch that (re)initialised it. */
int rts_push(rts_store *rs, const gis_filter *filter, int ok, int segment_start);

/* Backward pass: writes (g3_s m/s², σ m/s²) for every record to out (2 doubles each, in
 * epoch order, by record index). 0 ok, -1 with message. */
int rts_backward(rts_store *rs, FILE *out, char *err, size_t errlen);

void rts_close(rts_store *rs);

#endif
