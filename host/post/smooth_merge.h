/* The smoothed columns of gis run --smooth: the backward pass of the RTS store, and the
 * estimate file rewritten with g3_rts, g3_rts_sigma (and, with --gnss, dg_rts,
 * dg_rts_sigma from the per-row dg_ref) appended to every forward row. */
#ifndef GIS_HOST_SMOOTH_MERGE_H
#define GIS_HOST_SMOOTH_MERGE_H

#include <stdio.h>

#include "out_file.h"
#include "smoother.h"

/* of (the forward rows, a temporary of out_file) is replaced by a new temporary holding
 * the merged file; geo_side holds one double per row (dg_ref, mGal) or is NULL. Prints
 * the smoother's one-line summary. 0 ok, -1 with the message in err. */
int rts_merge(out_file *of, rts_store *rts, FILE *geo_side, const char *out_path, char *err,
              size_t errlen);

#endif
