/* gis run --lag S: the flight library's fixed-lag smoother of g3 (gis/gis_lag.h) carried
 * along the forward pass, its estimates kept as they are given out (each S after its
 * epoch) and, at the end, written at the rows of the epochs they refer to: g3_lag,
 * g3_lag_sigma, g3_lag_age, g3_lag_sigma_tied and with --gnss dg_lag, dg_lag_sigma,
 * dg_lag_sigma_tied (README "Gravity on board a fixed time behind"). Rows between snapshots
 * get nan. */
#ifndef GIS_HOST_LAG_OUT_H
#define GIS_HOST_LAG_OUT_H

#include <stdio.h>

#include "gis/gis_lag.h"
#include "out_file.h"

/* The default spacing of the snapshots (s) for a lag (s): 10 s, or more where 10 s would
 * need more snapshots than GIS_LAG_MAX_SNAPSHOTS holds. */
double lag_default_spacing(double lag_s);

typedef struct {
    gis_lag lag;
    double lag_s;            /* s */
    double spacing_s;        /* s */
    /* the snapshots held, oldest first: their output row (0-based data row) and dg_ref
     * there (mGal), matched to the library's in order */
    long pend_row[GIS_LAG_MAX_SNAPSHOTS];
    double pend_ref[GIS_LAG_MAX_SNAPSHOTS];
    int n_pend;
    FILE *side;              /* records of lag_record, in row order */
    long given;              /* estimates given out at their lag */
    long given_early;        /* given out younger than the lag (before a restart, at the
                                end of the line) */
} lag_track;

/* Prepare for lag_s and spacing_s (s). 0, or −1 with the message in err. */
int lag_track_open(lag_track *lt, double lag_s, double spacing_s, char *err, size_t errlen);

/* After gis_lag_step at output row `row` (0-based data row), epoch t: record a snapshot
 * taken at it (dg_ref_mgal: the row's, NaN without --gnss) and the estimate given out, if
 * any. st is the step's status. 0, or −1 with the message (side file write). */
int lag_track_epoch(lag_track *lt, gis_status st, long row, gis_time t, double dg_ref_mgal,
                    const gis_lag_output *lo, char *err, size_t errlen);

/* At the end of the line, epoch t_end: the snapshots still held, smoothed by the whole
 * line, written with their (shorter) age. 0, or −1 with the message. */
int lag_track_finish(lag_track *lt, gis_time t_end, char *err, size_t errlen);

/* The output temporary of (its header already naming the lag columns, after any other
 * appended columns) rewritten with the lag columns appended to every row: with_dg adds
 * dg_lag, dg_lag_sigma, dg_lag_sigma_tied. 0, or −1 with the message (of is then aborted by the caller). */
int lag_merge(out_file *of, lag_track *lt, int with_dg, const char *out_path, char *err,
              size_t errlen);

void lag_track_close(lag_track *lt);

#endif
