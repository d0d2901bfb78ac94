#include "estimate_sink.h"

#include <math.h>
#include <string.h>


int estimate_sink_open(estimate_sink *s, const char *out_path, const estimate_header *h,
                       const gis_config *cfg, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    if (out_open(&s->of, out_path, err, errlen) != 0) {
        return -1;
    }
    s->of_open = 1;
    estimate_write_header(s->of.fp, h);
    s->geo.on = h->gnss_path != NULL;
    if (h->smooth) {
        if (rts_open(&s->rts, out_path, cfg, err, errlen) != 0) {
            return -1;
        }
        s->rts_open = 1;
        if (h->tuning) {
            imu_datasheet_bias_drift(&h->tuning->sheet, &s->rts.drift_sigma, &s->rts.drift_tau_s);
        }
    }
    if (h->lag_s > 0.0) {
        if (lag_track_open(&s->lag, h->lag_s, h->lag_spacing_s, err, errlen) != 0) {
            return -1;
        }
        s->lag_open = 1;
    }
    return 0;
}

gis_lag *estimate_sink_lag(estimate_sink *s)
{
    return s->lag_open ? &s->lag.lag : NULL;
}

int estimate_sink_lag_epoch(estimate_sink *s, gis_status st, gis_time t, const gis_lag_output *lo,
                            char *err, size_t errlen)
{
    if (!s->lag_open) {
        return 0;
    }
    if (st == GIS_OK) {
        s->lag_last_t = t;
    }
    return lag_track_epoch(&s->lag, st, s->rows, t, s->geo.on ? s->geo.dg_ref_mgal : NAN, lo, err,
                           errlen);
}

int estimate_sink_before_epoch(estimate_sink *s, const gis_filter *filter, char *err,
                               size_t errlen)
{
    if (s->rts_open && rts_before_epoch(&s->rts, filter) != 0) {
        snprintf(err, errlen, "cannot write the smoother's checkpoint file");
        return -1;
    }
    return 0;
}

void estimate_geo_at(gnss_feed *feed, double t_rel, row_geo *geo)
{
    double la, lo;
    gnss_feed_position(feed, t_rel, &la, &lo, &geo->h, &geo->dg_ref_mgal);
    geo->lat_deg = la * (180.0 / 3.14159265358979323846);
    geo->lon_deg = lo * (180.0 / 3.14159265358979323846);
    geo->on = 1;
}

void estimate_sink_geo(estimate_sink *s, gnss_feed *feed, double t_rel)
{
    estimate_geo_at(feed, t_rel, &s->geo);
}

void estimate_sink_row(estimate_sink *s, const gis_output *o, const char *t_text,
                       unsigned flags, int valid)
{
    if (!s->rts_open) {
        estimate_write_row(s->of.fp, o, t_text, flags, valid, &s->geo);
    }
    s->rows += 1;
}

int estimate_sink_commit(estimate_sink *s, FILE *replay, const gis_config *cfg,
                         rts_row_source next_row, void *ctx, const char *out_path,
                         const char *late_header, char *err, size_t errlen)
{
    if (s->rts_open && rts_merge(&s->of, &s->rts, replay, cfg, s->geo.on, next_row, ctx, err,
                                 errlen) != 0) {
        return -1;
    }
    if (s->lag_open) {
        if (lag_track_finish(&s->lag, s->lag_last_t, err, errlen) != 0 ||
            lag_merge(&s->of, &s->lag, s->geo.on, out_path, err, errlen) != 0) {
            return -1;
        }
        fprintf(stderr, "gis run: fixed-lag smoother: %ld estimates of g3 given out %g s after "
                "their epoch (a snapshot every %g s), %ld with less (before a restart and at the "
                "end of the line)\n", s->lag.given, s->lag.lag_s, s->lag.spacing_s,
                s->lag.given_early);
    }
    s->of_open = 0; /* out_commit consumes it, whatever it returns */
    return late_header && late_header[0] ? out_commit_with_header(&s->of, late_header, err, errlen)
                                         : out_commit(&s->of, err, errlen);
}

void estimate_sink_close(estimate_sink *s)
{
    if (s->of_open) {
        out_abort(&s->of);
        s->of_open = 0;
    }
    if (s->rts_open) {
        rts_close(&s->rts);
        s->rts_open = 0;
    }
    if (s->lag_open) {
        lag_track_close(&s->lag);
        s->lag_open = 0;
    }
}
