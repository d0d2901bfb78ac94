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

/* Before a scalar update with row h: h and u = P h on the active states, into the lag's
 * scratch for gis_lag_update. */
void gis_lag_gain_direction(gis_lag *lag, const gis_kf *kf, const gis_real h[GIS_NX]);

/* After that update, accepted, with innovation y and variance s. */
void gis_lag_update(gis_lag *lag, const gis_kf *kf, gis_real y, gis_real s);

/* After the conditioning: a variance that was above its cap (before[], the diagonal of P
 * just before) had its row and column of P scaled by √(cap/before); c's entry likewise. */
void gis_lag_condition(gis_lag *lag, const gis_kf *kf, const gis_real before[GIS_NX],
                       const gis_real cap_var[GIS_NX]);

#endif
