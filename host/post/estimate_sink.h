/* Where gis run's estimate goes: the output file (written whole or not at all), and with
 * --smooth the smoother's checkpoints and, at the end, every row written once with its
 * smoothed columns (smooth_merge.h: the forward pass only counts its rows, a third pass
 * gives them again). One object, so that the command only says what to write and when. */
#ifndef GIS_HOST_ESTIMATE_SINK_H
#define GIS_HOST_ESTIMATE_SINK_H

#include <stdio.h>

#include "estimate_out.h"
#include "gnss_feed.h"
#include "lag_out.h"
#include "out_file.h"
#include "smooth_merge.h"
#include "smoother.h"

typedef struct {
    out_file of;
    int of_open;
    rts_store rts;       /* --smooth */
    int rts_open;
    row_geo geo;         /* --gnss: this row's position and dg_ref */
    lag_track lag;       /* --lag */
    int lag_open;
    gis_time lag_last_t; /* s, the last epoch the smoother stepped */
    long rows;           /* data rows written */
} estimate_sink;

/* Open out_path (a temporary until the commit) and write h; with h->smooth the smoother's
 * store for cfg. 0, or −1 with the message. */
int estimate_sink_open(estimate_sink *s, const char *out_path, const estimate_header *h,
                       const gis_config *cfg, char *err, size_t errlen);

/* Before the filter steps the next epoch: the smoother's checkpoint (with --smooth). */
int estimate_sink_before_epoch(estimate_sink *s, const gis_filter *filter, char *err,
                               size_t errlen);

/* --gnss: the row's geodetic position and dg_ref at t_rel (s since the run's origin) from
 * the feed (gnss_feed_position), into geo (on set). */
void estimate_geo_at(gnss_feed *feed, double t_rel, row_geo *geo);

/* --gnss: this row's geo (estimate_geo_at). */
void estimate_sink_geo(estimate_sink *s, gnss_feed *feed, double t_rel);

/* --lag: the smoother to step the filter with (NULL without --lag). */
gis_lag *estimate_sink_lag(estimate_sink *s);

/* --lag, after the step of the epoch whose row is written next (status st, epoch t): its
 * snapshot and the estimate given out (lo). 0, or −1 with the message. */
int estimate_sink_lag_epoch(estimate_sink *s, gis_status st, gis_time t, const gis_lag_output *lo,
                            char *err, size_t errlen);

/* One row (estimate_write_row); with --smooth only counted (the merge writes it). */
void estimate_sink_row(estimate_sink *s, const gis_output *o, const char *t_text,
                       unsigned flags, int valid);

/* With --smooth the backward pass over the replay and the rows of next_row (the forward
 * rows again, rts_merge) with their smoothed columns, with --lag the lagged columns (the
 * window left at the end included) merged after them; then the output renamed into place,
 * with late_header ("# ..." lines known only at the end, as the verdict of --qc; NULL or
 * "": none) as the header's last lines. 0, or −1 with the message (nothing left behind). */
int estimate_sink_commit(estimate_sink *s, FILE *replay, const gis_config *cfg,
                         rts_row_source next_row, void *ctx, const char *out_path,
                         const char *late_header, char *err, size_t errlen);

/* Release whatever is open, removing an output not committed. */
void estimate_sink_close(estimate_sink *s);

#endif
