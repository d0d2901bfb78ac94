/* The fixed-lag smoother's share of one filter epoch (gis/gis_lag.h, docs/design.md §6b):
 * what gis_filter.c calls, at the prediction, around each scalar update and at the
 * conditioning, when the epoch is stepped with a gis_lag. Each moves the open snapshots
 * (those of the filter's current stretch) as the augmented filter would. Private to the
 * library; defined in gis_lag.c. */
#ifndef GIS_LAG_HOOKS_H
#define GIS_LAG_HOOKS_H

#include "gis/gis_lag.h"
#include "gis_kalman.h"
#include "gis_predict2d.h"

/* The filter restarted at this epoch: the snapshots held so far are closed (their
 * stretch has ended; they drain, final, one per epoch). */
void gis_lag_restart(gis_lag *lag);

/* c ← Φ c for every open snapshot, Φ on the filter's active states. */
void gis_lag_carry(gis_lag *lag, const gis_kf *kf, const gis_matrix *phi);

/* The same with Φ in the 2D scheme's block form. */
void gis_lag_carry_block(gis_lag *lag, const gis_kf *kf, const gis_predict2d *m);

/* After a scalar update of the filter with row h, accepted, with innovation y and
 * variance s, and u = P h (P before it) written by that update (gis_kf_update_scalar's
 * ph_out) into lag->u. */
void gis_lag_update(gis_lag *lag, const gis_kf *kf, const gis_real h[GIS_NX], gis_real y,
                    gis_real s);

/* After a conditioning of the filter that capped some variance (gis_kf_condition, its
 * factors written into lag->cap_scale): T's row of every capped state is scaled as P's
 * row was, so that each snapshot's Cov(δx_i, z) is scaled with it; the factors are reset
 * to 1. */
void gis_lag_condition(gis_lag *lag, const gis_kf *kf);

#endif
