#define _POSIX_C_SOURCE 200809L
#include "line_pass.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The filter's epoch, with the fixed-lag smoother when there is one. */
static gis_status one_step(gis_filter *filter, gis_lag *lag, const gis_input *in,
                           gis_output *out, gis_lag_output *lo)
{
    return lag != NULL ? gis_lag_step(lag, filter, in, out, lo) : gis_filter_step(filter, in, out);
}

gis_status line_step(gis_filter *filter, gis_lag *lag, const gis_config *cfg, gis_input *in,
                     gis_output *out, gis_lag_output *lo, epoch_events *ev)
{
    gis_status st = one_step(filter, lag, in, out, lo);
    ev->gnss_dropped = 0;
    ev->restarted = 0;
    ev->gap_s = 0.0;
    if ((st == GIS_ERR_RANGE || st == GIS_ERR_NONFINITE) && in->has_gnss) {
        in->has_gnss = 0;
        if (one_step(filter, lag, in, out, lo) == GIS_OK) {
            ev->gnss_dropped = 1;
            st = GIS_OK;
        } else {
            in->has_gnss = 1;
        }
    }
    if (st == GIS_ERR_TIME) {
        ev->restarted = 1;
        gis_filter_state last;
        gis_filter_get_state(filter, &last);
        ev->gap_s = (double)gis_time_diff(in->t, last.t_last);
        gis_filter_init(filter, cfg);
        /* the smoother closes its window at the restart's first epoch */
        st = one_step(filter, lag, in, out, lo);
    }
    return st;
}

/* A tuning pass: the whole line from the replay file with the auto key at 10^x. */
typedef struct {
    FILE *replay;
    long records;
    gis_config cfg;
    filter_tune_key key;
    double h; /* s, the IMU's sampling interval (noise keys) */
    gis_filter *filter;
    int pass;
    int is_tty;
    long used; /* epochs that entered the likelihood in the last pass */
} tune_pass;

/* The GNSS horizontal velocity's share of the likelihood (docs/design.md §11b, §7c): the
 * measurements of the line are the radius and, where used, the velocity, and it is the
 * velocity's innovations that see a gyro's noise through the horizontal channel. */
static double vh_loglik(const gis_output *out, double gate_sigma)
{
    double ll = 0.0;
    int axis;
    for (axis = 0; axis < 2; ++axis) {
        const double y = (double)out->vh_innovation[axis];
        const double s = (double)out->vh_innovation_sigma[axis];
        if (s > 0.0) {
            ll += tune_epoch_loglik(y, s, gate_sigma > 0.0 && fabs(y) > gate_sigma * s, gate_sigma);
        }
    }
    return ll;
}

static double tune_objective_pass(void *user, double x)
{
    tune_pass *tp = (tune_pass *)user;
    gis_config cfg = tp->cfg;
    epoch_record rec;
    double ll = 0.0;
    long n;
    filter_tune_apply(tp->key, pow(10.0, x), tp->h, &cfg);
    tp->pass += 1;
    tp->used = 0;
    if (tp->is_tty) {
        fprintf(stderr, "\rgis run: tuning %s, pass %d (10^%.2f)   ", filter_tune_name(tp->key),
                tp->pass, x);
    }
    if (gis_filter_init(tp->filter, &cfg) != GIS_OK || fseek(tp->replay, 0L, SEEK_SET) != 0) {
        return NAN;
    }
    for (n = 0; n < tp->records; ++n) {
        gis_output out;
        epoch_events ev;
        if (replay_read(tp->replay, &rec) != 0) {
            return NAN;
        }
        if (line_step(tp->filter, NULL, &cfg, &rec.in, &out, NULL, &ev) != GIS_OK) {
            continue;
        }
        if ((out.flags & (GIS_FLAG_UPDATED | GIS_FLAG_GATED)) && out.innovation_sigma > 0.0) {
            ll += tune_epoch_loglik(out.innovation, out.innovation_sigma,
                                    (out.flags & GIS_FLAG_GATED) != 0, (double)cfg.gate_sigma);
            tp->used += 1;
        }
        if (tp->key != FILTER_TUNE_ACCEL_VRW) {
            /* the accelerometers' noise by the radius alone: in turns the velocity fits'
             * errors, which its white σ does not describe, drove the VRW to 6x the truth on
             * a survey pattern, and with it the vertical channel's noise (6.7 mGal against
             * 1.4); the gyros' noise needs the velocity (docs/design.md §7c) */
            ll += vh_loglik(&out, (double)cfg.gate_sigma);
        }
    }
    return tp->used > 0 ? ll : NAN; /* no measurement: nothing to choose by */
}

int line_replay_build(run_input *ri, const char *out_path, FILE **replay_out, long *records,
                      char *err, size_t errlen)
{
    char path[1100];
    int fd;
    FILE *fp;
    epoch_record rec;
    long offset = 0;
    int got;
    snprintf(path, sizeof path, "%.1000s.replay.XXXXXX", out_path);
    fd = mkstemp(path);
    if (fd < 0 || !(fp = fdopen(fd, "w+b"))) {
        snprintf(err, errlen, "%.900s: cannot create the replay file: %s", path, strerror(errno));
        if (fd >= 0) {
            close(fd);
            unlink(path);
        }
        return -1;
    }
    unlink(path); /* removed whatever happens; the open handle keeps it */
    *replay_out = fp;
    *records = 0;
    memset(&rec, 0, sizeof rec);
    while ((got = stream_read_record(ri, &rec, &offset, err, errlen)) > 0) {
        if (replay_write(fp, &rec) != 0) {
            snprintf(err, errlen, "%.900s: cannot write the replay file", path);
            return -1;
        }
        *records += 1;
    }
    if (got < 0) {
        return -1;
    }
    if (*records == 0) {
        snprintf(err, errlen, "%s: no data rows", ri->path);
        return -1;
    }
    return fflush(fp) == 0 && fseek(fp, 0L, SEEK_SET) == 0 ? 0 : -1;
}

int line_tune(FILE *replay, long records, filter_tune_key key, double h, gis_config *cfg,
              gis_filter *filter, tune_result *res, char *err, size_t errlen)
{
    tune_pass tp;
    double lo, hi;
    tp.replay = replay;
    tp.records = records;
    tp.cfg = *cfg;
    tp.key = key;
    tp.h = h;
    tp.filter = filter;
    tp.pass = 0;
    tp.is_tty = isatty(STDERR_FILENO);
    filter_tune_range(key, &lo, &hi);
    /* a grid point per decade, then golden section to 0.05 decade (12 % in the value:
     * the likelihood is flat there, the estimate's RMS changes by under 1 %) */
    tp.used = 0;
    if (tune_maximise(tune_objective_pass, &tp, lo, hi, (int)(hi - lo) + 1, 0.05, res) != 0) {
        if (tp.is_tty) {
            fprintf(stderr, "\n");
        }
        snprintf(err, errlen, "tuning %s: %s", filter_tune_name(key),
                 tp.used == 0 ? "no GNSS measurement was used on the line: nothing to tune on"
                              : "a pass failed (replay read or filter refused the configuration)");
        return -1;
    }
    if (tp.is_tty) {
        fprintf(stderr, "\r%60s\r", "");
    }
    filter_tune_apply(key, pow(10.0, res->x), h, cfg);
    return fseek(replay, 0L, SEEK_SET) == 0 ? 0 : -1;
}

