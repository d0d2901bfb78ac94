/* Passes of the flight filter over a whole line on the host: the row policy that every
 * pass applies to an epoch, and the likelihood tuning of an auto key of the configuration
 * (README "Tuning the anomaly model"), which replays the parsed line once per candidate. */
#ifndef GIS_HOST_LINE_PASS_H
#define GIS_HOST_LINE_PASS_H

#include <stdio.h>

#include "filter_config.h"
#include "gis/gis_filter.h"
#include "gis/gis_lag.h"
#include "stream_rows.h"
#include "tune.h"

/* What step_epoch did besides the filter step, for the caller's warnings. */
typedef struct {
    int gnss_dropped; /* GNSS values were refused: the epoch was used without GNSS */
    int restarted;    /* a gap longer than dt_max restarted the filter */
    double gap_s;     /* s, that gap */
} epoch_events;

/* The row policy of gis run (README "Row policy"), the same in every pass: GNSS out of range → the
 * epoch without GNSS; a gap beyond dt_max → restart. in->has_gnss may be cleared. With lag
 * (NULL: none) the epoch goes through gis_lag_step, and lo gets what it gives out. */
gis_status line_step(gis_filter *filter, gis_lag *lag, const gis_config *cfg, gis_input *in,
                     gis_output *out, gis_lag_output *lo, epoch_events *ev);

/* Parse the whole stream into a replay file of epoch_record (created beside out_path,
 * unlinked at once), rewound; *records gets their count. The tuning passes, the final pass
 * and the smoother's re-runs read it instead of the stream. 0 ok, −1 with the message in
 * err. */
int line_replay_build(run_input *ri, const char *out_path, FILE **replay_out, long *records,
                      char *err, size_t errlen);

/* Maximise the innovation log-likelihood (the radius's and the GNSS velocity's innovations;
 * the radius's alone for the accelerometers' VRW, docs/design.md §7c) over key, one pass of the filter over the replay per candidate, and set the maximum in
 * cfg; h (s) is the IMU's sampling interval for a noise key. The replay is rewound. 0 ok,
 * −1 with the message in err. */
int line_tune(FILE *replay, long records, filter_tune_key key, double h, gis_config *cfg,
              gis_filter *filter, tune_result *res, char *err, size_t errlen);

#endif
