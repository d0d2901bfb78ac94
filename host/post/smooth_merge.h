/* The smoothed columns of gis run --smooth: the backward pass of the RTS store, then every
 * forward row written once, with g3_rts, g3_rts_sigma, g3_rts_sigma_tied (and, with --gnss,
 * dg_rts, dg_rts_sigma, dg_rts_sigma_tied from the row's dg_ref) appended.
 *
 * The forward rows are not kept on disk from the forward pass (as text they are 40 % of the
 * output again): a third pass over the replay gives them, in order, through a row source,
 * so that what the run holds on disk besides its inputs and its output is the replay, the
 * checkpoints and the smoothed values (docs/design.md §6). */
#ifndef GIS_HOST_SMOOTH_MERGE_H
#define GIS_HOST_SMOOTH_MERGE_H

#include <stdio.h>

#include "estimate_out.h"
#include "out_file.h"
#include "smoother.h"
#include "stream_rows.h"

/* The next forward row, in order: its text without the newline into line (at most
 * ESTIMATE_ROW_MAX) and its dg_ref (mGal; ignored without --gnss). 1 a row, 0 no more, −1
 * with the message in err. */
typedef int (*rts_row_source)(void *ctx, char line[ESTIMATE_ROW_MAX], double *dg_ref, char *err,
                              size_t errlen);

/* The backward pass over the replay the final pass read (with its configuration cfg:
 * rts_backward re-runs its segments), then the rows of next_row, each with its smoothed
 * columns (and the dg ones when with_dg), appended to of (the output's temporary, its
 * header written). The source must give exactly the final pass's rows. Prints the
 * smoother's one-line summary, with the bytes per epoch held on disk. 0 ok, −1 with the
 * message in err. */
int rts_merge(out_file *of, rts_store *rts, FILE *replay, const gis_config *cfg, int with_dg,
              rts_row_source next_row, void *ctx, char *err, size_t errlen);

#endif
