/* The smoothed columns of gis run --smooth: the backward pass of the RTS store, and the
 * estimate file rewritten with g3_rts, g3_rts_sigma (and, with --gnss, dg_rts,
 * dg_rts_sigma from the per-row dg_ref) appended to every forward row. */
#ifndef GIS_HOST_SMOOTH_MERGE_H
#define GIS_HOST_SMOOTH_MERGE_H

#include <stdio.h>

#include "out_file.h"
#include "smoother.h"
#include "stream_rows.h"

/* of (the forward rows, a temporary of out_file) is replaced by a new temporary holding
 * the merged file; replay and cfg are what the final pass ran (rts_backward re-runs its
 * segments); geo_side holds one double per row (dg_ref, mGal) or is NULL. Prints the
 * smoother's one-line summary, with the bytes per epoch held on disk. 0 ok, -1 with the
 * message in err. */
int rts_merge(out_file *of, rts_store *rts, FILE *replay, const gis_config *cfg, FILE *geo_side,
              const char *out_path, char *err, size_t errlen);

#endif
