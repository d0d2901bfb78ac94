/* gis run STREAM.csv -o EST.csv [--config FILE] [--scheme NAME] [--smooth]
 * gis run IMU.csv --gnss SOLUTION -o EST.csv [--config FILE] [--smooth]
 *
 * Feeds a gis-stream/1 file epoch by epoch through the flight library and writes the
 * causal estimate (docs/design.md §7–8). Row policy, documented in README.md:
 *   - a malformed file (missing column, text that is not a number, t not finite or not
 *     strictly increasing, wrong field count) is an error: message with file:line:column,
 *     exit 1, no output file;
 *   - an empty or nan GNSS field (r, rdot, rddot, lat) means no GNSS at that epoch;
 *   - a non-finite or out-of-range IMU value (f, w, dw) is a warning naming the line: the
 *     epoch is refused by the filter (state unchanged), the row is written with the last
 *     estimate and flag GIS_FLAG_SKIPPED (64);
 *   - GNSS values out of range are a warning: the epoch is used without GNSS;
 *   - a gap longer than dt_max restarts the filter, with a warning. */
#define _POSIX_C_SOURCE 200809L
#include "commands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli_args.h"
#include "clock.h"
#include "estimate_sink.h"
#include "filter_config.h"
#include "geodesy.h"
#include "gis/gis_filter.h"
#include "gnss_feed.h"
#include "gnss_read.h"
#include "line_pass.h"
#include "line_qc.h"
#include "out_file.h"
#include "stream_rows.h"
#include "tune.h"

#define MAX_WARNINGS_SHOWN 20

static void usage_run(void)
{
    fprintf(stderr,
            "usage: gis run STREAM.csv -o EST.csv [--config FILTER.ini] "
            "[--scheme dalembert-2d|radius-3d] [--smooth]\n"
            "       gis run IMU.csv --gnss SOLUTION.pos|GNSS.csv -o EST.csv [--config FILTER.ini] "
            "[--smooth] [--gnss-max-sdu M] [--gnss-format sow7] [--imu-format kfgins] [--week N]\n"
            "  --profile flight|postprocess  starting configuration before --config (default:\n"
            "                                postprocess with --smooth, flight without)\n"
            "  --platform-out FILE           also write the platform stream the filter took\n"
            "                                (a strapdown log's analytic platform)\n"
            "  --imu-format kfgins           IMU.csv is KF-GINS text (GPS seconds of week, dtheta,\n"
            "                                dv, front-right-down), of the GPS week --week N\n"
            "  --gnss-format sow7            SOLUTION is seven columns from GPS seconds of week\n"
            "                                (--week N); --week serves both\n"
            "  --qc MGAL                     end with the line's verdict, GOOD or RE-FLY, against\n"
            "                                this target sigma of g3 (also in the header)\n"
            "  --lag S                       also g3 (and dg) as the flight library's fixed-lag\n"
            "                                smoother gives it on board, S seconds behind:\n"
            "                                g3_lag, g3_lag_sigma, g3_lag_age, g3_lag_sigma_tied\n"
            "                                (dg_lag, dg_lag_sigma, dg_lag_sigma_tied)\n"
            "  --lag-spacing S               seconds between its snapshots (default 10, or lag/%d\n"
            "                                when that is more)\n"
            "  --config-out FILE             also write the configuration the line ran with (its\n"
            "                                auto keys as chosen on it): --config of the next line\n",
            GIS_LAG_MAX_SNAPSHOTS - 1);
}

typedef struct {
    long warnings;
    const char *path;
} warn_state;

static void warn(warn_state *ws, long line, const char *what)
{
    ws->warnings += 1;
    if (ws->warnings <= MAX_WARNINGS_SHOWN) {
        fprintf(stderr, "%s:%ld: warning: %s\n", ws->path, line, what);
    } else if (ws->warnings == MAX_WARNINGS_SHOWN + 1) {
        fprintf(stderr, "%s: warning: more warnings follow; only their count is reported\n",
                ws->path);
    }
}

/* Everything one run holds. run_cleanup releases whatever is open: the one cleanup path
 * of the command. */
typedef struct {
    /* options */
    const char *in_path, *out_path, *cfg_path, *scheme_name, *gnss_path, *platform_path;
    const char *config_out_path; /* --config-out */
    double max_sdu;  /* m */
    int smooth;
    int profile;     /* -1: by --smooth; 0 flight; 1 postprocess */
    /* configuration */
    gis_config cfg;
    filter_tuning tuning;
    char sensor_note[512]; /* the per-sample σ derived from the IMU's datasheet, or "" */
    tune_result tuned;
    double imu_h;          /* s, the IMU's sampling interval (0: not read) */
    char noise_tuned[512]; /* "# tuned: ..." header lines of the auto noise figures, or "" */
    /* input */
    gnss_format gfmt; /* --gnss-format, --week */
    long kfgins_week; /* --imu-format kfgins: the IMU text's GPS week; −1 a CSV log */
    stream_source src;
    FILE *replay;    /* tuning: the parsed stream, replayed by the final pass */
    long replay_left;
    /* output */
    estimate_sink sink;
    out_file platform;   /* --platform-out */
    int platform_open;
    out_file config_out; /* --config-out */
    int config_out_open;
    warn_state ws;
    long rows, updated, gated, skipped, no_gnss, restarts;
    double t0;
    char err[1024];
    char verdict[1024];  /* --gnss: the solution's verdict after the line (gnss_feed_verdict) */
    double qc_target;    /* mGal, --qc (0: no verdict) */
    gis_qc qc;           /* the flight library's quality control of the final pass: the
                            innovations over windows of minutes, gating, outages, --qc */
    double qc_t_first;   /* s, the run's time of the first epoch it saw */
    double lag_s;        /* s, --lag (0: none) */
    double lag_spacing_s; /* s, --lag-spacing (0: the default for the lag) */
    gis_filter filter_start; /* --smooth: the filter as the final pass began, for the pass
                                that gives its rows again (run_rows_again) */
} run_ctx;

static void run_cleanup(run_ctx *c)
{
    stream_close(&c->src);
    if (c->replay) {
        fclose(c->replay);
        c->replay = NULL;
    }
    estimate_sink_close(&c->sink);
    if (c->platform_open) {
        out_abort(&c->platform);
        c->platform_open = 0;
    }
    if (c->config_out_open) {
        out_abort(&c->config_out);
        c->config_out_open = 0;
    }
}

/* -1: go on; otherwise the exit status. */
static int run_parse_args(run_ctx *c, int argc, char **argv)
{
    int format = 0; /* index in "auto|sow7" */
    int imu_format = 0; /* index in "csv|kfgins" */
    const cli_option opts[] = {
        {"-o", CLI_TEXT, &c->out_path, NULL, 0, 0, NULL, NULL},
        {"--config", CLI_TEXT, &c->cfg_path, NULL, 0, 0, NULL, NULL},
        {"--scheme", CLI_TEXT, &c->scheme_name, NULL, 0, 0, NULL, NULL},
        {"--smooth", CLI_FLAG, &c->smooth, NULL, 0, 0, NULL, NULL},
        {"--profile", CLI_CHOICE, &c->profile, "flight|postprocess", 0, 0, NULL, NULL},
        {"--gnss", CLI_TEXT, &c->gnss_path, NULL, 0, 0, NULL, NULL},
        {"--gnss-format", CLI_CHOICE, &format, "auto|sow7", 0, 0, NULL, NULL},
        {"--imu-format", CLI_CHOICE, &imu_format, "csv|kfgins", 0, 0, NULL, NULL},
        {"--week", CLI_LONG, &c->gfmt.week, NULL, 0, 100000, "a GPS week", NULL},
        {"--gnss-max-sdu", CLI_REAL, &c->max_sdu, NULL, 0, 0, "the largest sdu in metres", NULL},
        {"--platform-out", CLI_TEXT, &c->platform_path, NULL, 0, 0, NULL, NULL},
        {"--qc", CLI_REAL, &c->qc_target, NULL, 0, 0, "the target sigma of g3 in mGal", NULL},
        {"--lag", CLI_REAL, &c->lag_s, NULL, 0, 0, "a lag in seconds", NULL},
        {"--lag-spacing", CLI_REAL, &c->lag_spacing_s, NULL, 0, 0, "a spacing in seconds", NULL},
        {"--config-out", CLI_TEXT, &c->config_out_path, NULL, 0, 0, NULL, NULL},
    };
    const int rc = cli_parse("run", usage_run, opts, sizeof opts / sizeof opts[0], argc, argv,
                             &c->in_path);
    if (rc >= 0) {
        return rc;
    }
    c->gfmt.kind = format == 1 ? GNSS_FORMAT_SOW7 : GNSS_FORMAT_AUTO;
    if (!c->in_path || !c->out_path) {
        usage_run();
        return 2;
    }
    c->kfgins_week = imu_format == 1 ? c->gfmt.week : -1;
    if (c->lag_spacing_s > 0.0 && !(c->lag_s > 0.0)) {
        fprintf(stderr, "gis run: --lag-spacing needs --lag\n");
        return 2;
    }
    if (c->lag_s > 0.0 && !(c->lag_spacing_s > 0.0)) {
        c->lag_spacing_s = lag_default_spacing(c->lag_s);
    }
    if ((c->gfmt.kind == GNSS_FORMAT_SOW7 || imu_format == 1) != (c->gfmt.week >= 0) ||
        ((c->gfmt.kind == GNSS_FORMAT_SOW7 || imu_format == 1) && !c->gnss_path)) {
        fprintf(stderr, "gis run: --gnss-format sow7 and --imu-format kfgins (files in GPS "
                "seconds of week) need --week N, and --week N needs one of them; both need "
                "--gnss\n");
        return 2;
    }
    {
        const char *inputs[3] = {c->in_path, c->gnss_path, c->cfg_path};
        const char *outs[3] = {c->out_path, c->platform_path, c->config_out_path};
        int k;
        for (k = 0; k < 3; ++k) {
            if (outs[k] && out_is_an_input(outs[k], inputs, 3)) {
                fprintf(stderr, "gis run: the output %s is one of the inputs (the same file); "
                        "refusing to overwrite it\n", outs[k]);
                return 2;
            }
        }
    }
    return -1;
}

/* The profile, then --config, then --scheme. -1: go on; otherwise the exit status. */
static int run_configure(run_ctx *c, gis_filter *filter)
{
    gis_config_default(&c->cfg, GIS_SCHEME_DALEMBERT_2D);
    c->tuning.key = FILTER_TUNE_NONE;
    imu_datasheet_clear(&c->tuning.sheet);
    c->tuning.has_lever_arm = 0;
    c->tuning.heading_aid_s = NAN;
    /* the best path is the default: the a posteriori profile whenever the whole line is
     * smoothed, the flight profile (what a flight computer can run) otherwise */
    if (c->profile < 0) {
        c->profile = c->smooth;
    }
    filter_profile_apply(c->gnss_path != NULL, c->profile, &c->cfg, &c->tuning);
    if (c->cfg_path &&
        filter_config_load(c->cfg_path, &c->cfg, &c->tuning, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return 1;
    }
    if (c->scheme_name && filter_scheme_from_name(c->scheme_name, &c->cfg.scheme) != 0) {
        fprintf(stderr, "gis run: unknown scheme '%s' (expected dalembert-2d or radius-3d)\n",
                c->scheme_name);
        return 2;
    }
    if (c->gnss_path && c->cfg.scheme == GIS_SCHEME_DALEMBERT_2D) {
        /* a solution gives positions only: the D'Alembert balance would run on r'' = 0 */
        fprintf(stderr, "gis run: the dalembert-2d scheme (%s) needs the radius's second "
                "derivative rddot, which a GNSS solution does not give; with --gnss use the "
                "radius-3d scheme (the default), or give a gis-stream/1 stream with r, rdot, "
                "rddot and lat\n", c->scheme_name ? "--scheme" : c->cfg_path);
        return c->scheme_name ? 2 : 1;
    }
    if (gis_filter_init(filter, &c->cfg) != GIS_OK) {
        fprintf(stderr, "gis run: configuration out of range\n");
        return 1;
    }
    return -1;
}

/* The stream (or IMU log), its columns, the GNSS solution and the reader thread. */
static int run_open_input(run_ctx *c)
{
    if (stream_open(&c->src, c->in_path, c->kfgins_week, c->gnss_path, &c->gfmt, c->max_sdu, c->err,
                    sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    return 0;
}

/* What --config says of the IMU log over its header: the lever arm, and the IMU's
 * datasheet (--config keys over the log's header lines) into the filter's per-sample σ at
 * the log's sampling interval (filter_config.h), the filter started again with them. 0 ok
 * (nothing given is ok), −1 with the message printed. */
static int run_config_over_log(run_ctx *c, gis_filter *filter)
{
    double h;
    const char *incomplete;
    if (c->tuning.has_lever_arm) {
        if (!c->src.ri.sd) {
            fprintf(stderr, "gis run: %s: [strapdown] lever_arm applies to a strapdown IMU log "
                    "(gis-imu/1 or --imu-format kfgins), and %s is a platform log\n",
                    c->cfg_path, c->in_path);
            return -1;
        }
        strapdown_feed_set_lever(&c->src.sd, c->tuning.lever_arm);
    }
    if (imu_datasheet_from_header(&c->tuning.sheet, &c->src.rd, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    incomplete = imu_datasheet_incomplete(&c->tuning.sheet);
    if (incomplete) {
        fprintf(stderr, "gis run: the IMU's datasheet (%s%s%s's header): %s\n",
                c->cfg_path ? c->cfg_path : "", c->cfg_path ? " over " : "", c->in_path,
                incomplete);
        return -1;
    }
    if (c->src.ri.sd && imu_datasheet_auto_unstated(&c->tuning.sheet)) {
        fprintf(stderr, "gis run: %s states no noise figure for its %s: estimated from the line "
                "(give gyro_arw_deg_per_sqrt_h and accel_vrw_ug_per_sqrt_hz to set them)\n",
                c->in_path,
                imu_datasheet_is_auto(&c->tuning.sheet, FILTER_TUNE_GYRO_ARW)
                    ? (imu_datasheet_is_auto(&c->tuning.sheet, FILTER_TUNE_ACCEL_VRW)
                           ? "gyros and accelerometers" : "gyros")
                    : "accelerometers");
    }
    if (!imu_datasheet_given(&c->tuning.sheet)) {
        return 0;
    }
    if (csv_head_interval(&c->src.rd, c->src.rd.time_col, 100, &h) != 0 || !(h > 0.0)) {
        fprintf(stderr, "gis run: %s: the IMU's sampling interval cannot be read from its first "
                "rows, so its datasheet noise cannot be turned into a per-sample sigma\n",
                c->in_path);
        return -1;
    }
    c->imu_h = h;
    imu_datasheet_apply(&c->tuning.sheet, h, &c->cfg, c->sensor_note, sizeof c->sensor_note);
    if (gis_filter_init(filter, &c->cfg) != GIS_OK) {
        fprintf(stderr, "gis run: the configuration with the datasheet's sigma is out of range "
                "(%s)\n", c->sensor_note);
        return -1;
    }
    if (c->sensor_note[0]) {
        fprintf(stderr, "gis run: sensors from the IMU's datasheet: %s\n", c->sensor_note);
    }
    return 0;
}

/* The strapdown front end's heading aid (docs/design.md §11c) from the final configuration:
 * [strapdown] heading_aid_s, the GNSS velocity's σ the filter uses (its datasheet default
 * included) and the bias of the host's velocity fit per unit of jerk. Before the first
 * sample. 0 ok, −1 with the message printed. */
static int run_heading_aid_setup(run_ctx *c)
{
    if (!isnan(c->tuning.heading_aid_s) && !c->src.ri.sd) {
        fprintf(stderr, "gis run: %s: [strapdown] heading_aid_s applies to a strapdown IMU log "
                "(gis-imu/1 or --imu-format kfgins), and %s is a platform log\n", c->cfg_path,
                c->in_path);
        return -1;
    }
    if (c->src.ri.sd &&
        strapdown_feed_set_heading_aid(&c->src.sd, c->tuning.heading_aid_s,
                                       (double)c->cfg.sensors.gnss_vh_sigma,
                                       c->src.feed_on ? gnss_feed_fit_jerk_s2(c->src.feed.sol) : 0.0) != 0) {
        fprintf(stderr, "gis run: %s: [strapdown] heading_aid_s = %g is refused by the front "
                "end\n", c->cfg_path, c->tuning.heading_aid_s);
        return -1;
    }
    return 0;
}

/* A strapdown log with a lever arm: the fixes moved from the antenna to the IMU with the
 * attitude at each (stream_antenna_pass). After the front end's configuration, before the
 * first row. 0 ok, −1 with the message printed. */
static int run_antenna(run_ctx *c)
{
    if (stream_antenna_pass(&c->src, c->in_path, c->kfgins_week, c->gnss_path, &c->gfmt,
                            c->max_sdu, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    return 0;
}

/* --smooth or an auto key: the whole line into the replay file, which every later pass
 * reads (the tuning passes, the final one, the smoother's re-runs). */
static int run_replay(run_ctx *c)
{
    const int rc = line_replay_build(&c->src.ri, c->out_path, &c->replay, &c->replay_left, c->err,
                                     sizeof c->err);
    stream_stop_reader(&c->src);
    if (rc != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    return 0;
}

/* 1 when the run estimates something by the likelihood: an auto key or noise figure. */
static int run_tunes(const run_ctx *c)
{
    return c->tuning.key != FILTER_TUNE_NONE ||
           imu_datasheet_is_auto(&c->tuning.sheet, FILTER_TUNE_ACCEL_VRW) ||
           imu_datasheet_is_auto(&c->tuning.sheet, FILTER_TUNE_GYRO_ARW);
}

/* One likelihood search over the replay, printed. */
static int run_tune_key(run_ctx *c, gis_filter *filter, filter_tune_key key, tune_result *res)
{
    const double tt = clock_now_s();
    const int rc = line_tune(c->replay, c->replay_left, key, c->imu_h, &c->cfg, filter, res,
                             c->err, sizeof c->err);
    if (rc != 0 || gis_filter_init(filter, &c->cfg) != GIS_OK) {
        fprintf(stderr, "gis run: %s\n", rc != 0 ? c->err : "tuned configuration out of range");
        return -1;
    }
    fprintf(stderr, "gis run: %s = %.3g by the innovation likelihood (%d passes, %.2f s)%s\n",
            filter_tune_name(key), pow(10.0, res->x), res->evals, clock_now_s() - tt,
            res->at_edge ? "; warning: at the end of the search range, the maximum may lie beyond"
                         : "");
    return 0;
}

/* The likelihood searches over the replay: the anomaly's auto key, then the auto noise
 * figures one after the other (accelerometers, which set the vertical channel, then gyros)
 * and the anomaly's key again with them: a coordinate ascent of one round, README "Sensor
 * noise from the line". */
static int run_tune(run_ctx *c, gis_filter *filter)
{
    static const filter_tune_key noise[2] = {FILTER_TUNE_ACCEL_VRW, FILTER_TUNE_GYRO_ARW};
    size_t n = 0;
    int any_noise = 0;
    int k;
    c->noise_tuned[0] = '\0';
    if (c->tuning.key != FILTER_TUNE_NONE && run_tune_key(c, filter, c->tuning.key, &c->tuned) != 0) {
        return -1;
    }
    for (k = 0; k < 2; ++k) {
        tune_result res;
        if (!imu_datasheet_is_auto(&c->tuning.sheet, noise[k])) {
            continue;
        }
        if (run_tune_key(c, filter, noise[k], &res) != 0) {
            return -1;
        }
        any_noise = 1;
        if (n < sizeof c->noise_tuned) {
            n += (size_t)snprintf(c->noise_tuned + n, sizeof c->noise_tuned - n,
                                  "# tuned: %s=%.6g (estimated from the line: maximum of the "
                                  "innovation log-likelihood %.10g, %d forward passes)\n",
                                  filter_tune_name(noise[k]), pow(10.0, res.x), res.value,
                                  res.evals);
        }
    }
    if (any_noise && c->tuning.key != FILTER_TUNE_NONE) {
        return run_tune_key(c, filter, c->tuning.key, &c->tuned);
    }
    return 0;
}

/* --config-out: the configuration the line runs with (tuned by now), as a --config file
 * for the next one, into a temporary beside it that the end of the run commits: a path
 * that cannot be written stops the run before any work. 0, or −1 with the message
 * printed. */
static int run_open_config_out(run_ctx *c)
{
    if (out_open(&c->config_out, c->config_out_path, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    c->config_out_open = 1;
    fprintf(c->config_out.fp, "; %s, gis run: the configuration %s ran with%s, every key "
            "written; the\n; next line's gis run --config (README \"Gravity on board a fixed "
            "time behind\")\n", gis_build_description(), c->in_path,
            run_tunes(c) ? ", its auto keys and noise figures as chosen on it" : "");
    filter_config_write(c->config_out.fp, "", &c->cfg, &c->tuning);
    return 0;
}

static int run_open_output(run_ctx *c)
{
    const estimate_header h = {
        gis_build_description(), c->in_path, c->cfg_path, c->gnss_path, &c->cfg, &c->tuning,
        pow(10.0, c->tuned.x), c->tuned.value, c->tuned.evals, c->profile, c->smooth,
        c->src.sol.kind, c->src.sol.gps_time, c->src.rd.time_base, c->src.rd.week,
        c->sensor_note, c->noise_tuned, c->lag_s, c->lag_spacing_s};
    if (estimate_sink_open(&c->sink, c->out_path, &h, &c->cfg, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s: %s\n", c->out_path, c->err);
        return -1;
    }
    if (c->platform_path) {
        FILE *fp;
        if (out_open(&c->platform, c->platform_path, c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis run: %s\n", c->err);
            return -1;
        }
        c->platform_open = 1;
        fp = c->platform.fp;
        fprintf(fp, "# format=gis-stream/1\n# producer=gis run %s: the platform stream the "
                "filter took from %s%s\n", gis_build_description(), c->in_path,
                c->src.ri.sd ? " (the strapdown front end's analytic platform)" : "");
        if (c->src.rd.time_base[0]) {
            fprintf(fp, "# time=%s", c->src.rd.time_base);
            if (c->src.rd.week >= 0) {
                fprintf(fp, " week=%ld", c->src.rd.week);
            }
            fputc('\n', fp);
        }
        fputs("# units: t s (the input's time base); f1 f2 f3 m/s^2 specific force, platform E N "
              "U;\n#   w1 w2 w3 rad/s absolute platform rate; r m GNSS radius at the IMU (nan: no "
              "GNSS)\nt,f1,f2,f3,w1,w2,w3,r\n", fp);
    }
    c->ws.warnings = 0;
    c->ws.path = c->in_path;
    return c->config_out_path ? run_open_config_out(c) : 0;
}

/* Next record, from the replay file after tuning or from the stream: 1, 0 end, -1 error. */
static int run_next_record(run_ctx *c, epoch_record *rec, long *offset)
{
    if (c->replay) {
        if (c->replay_left == 0) {
            return 0;
        }
        if (replay_read(c->replay, rec) != 0) {
            fprintf(stderr, "gis run: replay file: read failed\n");
            return -1;
        }
        --c->replay_left;
        return 1;
    } else {
        const int got = stream_read_record(&c->src.ri, rec, offset, c->err, sizeof c->err);
        if (got < 0) {
            fprintf(stderr, "gis run: %s\n", c->err);
        }
        return got;
    }
}

/* One row of --platform-out. */
static void platform_row(FILE *fp, const char *t_text, const gis_input *in)
{
    char buf[256];
    int n = snprintf(buf, sizeof buf, "%s", t_text);
    int k;
    for (k = 0; k < 3; ++k) {
        buf[n++] = ',';
        n += out_format_real(buf + n, in->f[k]);
    }
    for (k = 0; k < 3; ++k) {
        buf[n++] = ',';
        n += out_format_real(buf + n, in->w[k]);
    }
    buf[n++] = ',';
    n += out_format_real(buf + n, in->has_gnss ? in->r : NAN);
    buf[n++] = '\n';
    fwrite(buf, 1, (size_t)n, fp);
}

/* The row one epoch gives, in the pass over the line (run_epochs) and when the smoother's
 * merge reads the rows again (run_rows_again): the filter's output when it took the epoch,
 * else the last estimate repeated, flagged skipped (no estimate before the first). */
typedef struct {
    const gis_output *out;
    unsigned flags;
    int valid;
} epoch_row;

static epoch_row row_of_epoch(gis_status st, const gis_output *out, gis_output *last, int *have_last)
{
    epoch_row row;
    if (st == GIS_OK) {
        *last = *out;
        *have_last = 1;
        row.out = out;
        row.flags = out->flags;
        row.valid = 1;
    } else {
        row.out = last;
        row.flags = GIS_FLAG_SKIPPED;
        row.valid = *have_last;
    }
    return row;
}

/* The epochs: filter, warnings, smoother checkpoints, rows. */
static int run_epochs(run_ctx *c, gis_filter *filter)
{
    gis_output last;
    int have_last = 0;
    long offset = 0;
    const int is_tty = isatty(STDERR_FILENO);
    double last_progress = c->t0;
    int got;
    epoch_record rec;
    memset(&last, 0, sizeof last);
    if (line_qc_init(&c->qc, c->qc_target) != 0) {
        fprintf(stderr, "gis run: --qc %g: the target must be a finite sigma in mGal\n", c->qc_target);
        return -1;
    }
    c->qc_t_first = 0.0;
    if (c->smooth) {
        c->filter_start = *filter;
    }
    while ((got = run_next_record(c, &rec, &offset)) > 0) {
        gis_output out;
        gis_lag_output lo;
        epoch_events ev;
        epoch_row row;
        gis_status st;
        char t_text[T_TEXT_MAX];
        stream_time_text(&c->src.ri, &rec, t_text);
        ++c->rows;
        c->no_gnss += !rec.in.has_gnss;
        if (c->src.feed_on) {
            estimate_sink_geo(&c->sink, &c->src.feed, rec.t_rel);
        }
        if (estimate_sink_before_epoch(&c->sink, filter, c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis run: %s: %s\n", c->out_path, c->err);
            return -1;
        }
        if (c->platform_open) {
            platform_row(c->platform.fp, t_text, &rec.in);
        }
        lo.valid = 0;
        st = line_step(filter, estimate_sink_lag(&c->sink), &c->cfg, &rec.in, &out, &lo, &ev);
        if (estimate_sink_lag_epoch(&c->sink, st, rec.in.t, &lo, c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis run: %s\n", c->err);
            return -1;
        }
        if (st == GIS_OK) {
            (void)gis_qc_lag(&c->qc, &lo); /* counts only what is given out at the full lag */
        }
        if (st == GIS_OK && c->src.ri.sd && !c->replay) {
            /* the closed loop of a flight: the filter's position levels the platform */
            strapdown_feed_feedback(c->src.ri.sd, &out);
        }
        if (ev.gnss_dropped) {
            warn(&c->ws, rec.line, "GNSS values out of range or not finite: epoch used without GNSS");
        }
        if (ev.restarted) {
            char msg[160];
            snprintf(msg, sizeof msg, "gap of %.3f s exceeds dt_max = %g s: filter restarted",
                     ev.gap_s, (double)c->cfg.dt_max);
            warn(&c->ws, rec.line, msg);
            ++c->restarts;
        }
        if (st == GIS_OK) {
            c->updated += (out.flags & GIS_FLAG_UPDATED) != 0;
            if (!c->qc.started) {
                c->qc_t_first = rec.t_rel;
            }
            (void)gis_qc_epoch(&c->qc, &out); /* in time order: the reader refuses any other */
            c->gated += (out.flags & GIS_FLAG_GATED) != 0;
        } else {
            if (st != GIS_ERR_NOT_INITIALISED) {
                char msg[160];
                snprintf(msg, sizeof msg, "epoch refused by the filter (%s): IMU value "
                         "not finite or out of range; last estimate repeated",
                         gis_status_name(st));
                warn(&c->ws, rec.line, msg);
            }
            ++c->skipped;
        }
        row = row_of_epoch(st, &out, &last, &have_last);
        estimate_sink_row(&c->sink, row.out, t_text, row.flags, row.valid);
        if (is_tty && (c->rows & 0xFFF) == 0 && clock_now_s() - last_progress > 0.5) {
            if (c->replay) {
                fprintf(stderr, "\rgis run: %ld rows left", c->replay_left);
            } else if (c->src.rd.size_bytes > 0) {
                fprintf(stderr, "\rgis run: %5.1f %% (%ld rows)",
                        100.0 * (double)offset / (double)c->src.rd.size_bytes, c->rows);
            }
            last_progress = clock_now_s();
        }
    }
    if (is_tty) {
        fprintf(stderr, "\r%60s\r", "");
    }
    return got;
}

/* What the strapdown front end's heading aid did (docs/design.md §11c) and the lever arm
 * the fixes were moved by (§11), printed and put before the qc line in the output's header;
 * the qc line alone for a platform log. */
static void run_heading_aid_line(const run_ctx *c, const char *qc_header, char *out, size_t n)
{
    const gis_strapdown *fe;
    const double *l = c->src.sd.lever;
    char aid[300], lever[200];
    if (!c->src.ri.sd) {
        snprintf(out, n, "%s", qc_header);
        return;
    }
    fe = &c->src.ri.sd->fe;
    if (fe->cfg.aid_window_s > 0) {
        snprintf(aid, sizeof aid, "heading aid: %+.3f deg over %ld windows of %g s (the heading "
                 "given at the alignment was the GNSS course), sigma left %.3f deg",
                 (double)fe->aid_applied * GEO_DEG_PER_RAD, fe->aid_used,
                 (double)fe->cfg.aid_window_s, sqrt((double)fe->aid_var) * GEO_DEG_PER_RAD);
    } else {
        snprintf(aid, sizeof aid, "heading aid: off ([strapdown] heading_aid_s = 0)");
    }
    if (c->src.sd.fixes_at_imu) {
        snprintf(lever, sizeof lever, "lever arm: %g, %g, %g m (body axes frd, IMU to antenna) "
                 "taken off each GNSS fix with the attitude there", l[0], l[1], l[2]);
    } else {
        snprintf(lever, sizeof lever, "lever arm: none (the GNSS fixes are taken as the IMU's)");
    }
    fprintf(stderr, "gis run: %s\ngis run: %s\n", lever, aid);
    snprintf(out, n, "# %s\n# %s\n%s", lever, aid, qc_header);
}

/* The final pass's rows again, for the smoother's merge (rts_row_source): the replay from
 * its start through the filter as that pass began, with the same row policy, so the same
 * outputs bit for bit (what the backward pass's re-runs rely on too); each row by
 * row_of_epoch, as run_epochs forms it. */
typedef struct {
    run_ctx *c;
    gis_filter *filter;
    gis_output last;
    int have_last;
    long left;   /* rows still to give; −1 before the first */
} rows_again;

static int run_rows_again(void *ctx, char line[ESTIMATE_ROW_MAX], double *dg_ref, char *err,
                          size_t errlen)
{
    rows_again *ra = ctx;
    run_ctx *c = ra->c;
    epoch_record rec;
    gis_output out;
    gis_lag_output lo;
    epoch_events ev;
    epoch_row row;
    gis_status st;
    row_geo geo;
    char t_text[T_TEXT_MAX];
    if (ra->left < 0) {
        *ra->filter = c->filter_start;
        ra->left = c->rows;
        c->src.feed.cursor = 0; /* gnss_feed_position's, from the line's start again */
        if (replay_seek(c->replay, 0) != 0) {
            snprintf(err, errlen, "replay file: cannot seek to its start");
            return -1;
        }
    }
    if (ra->left == 0) {
        return 0;
    }
    if (replay_read(c->replay, &rec) != 0) {
        snprintf(err, errlen, "replay file: read failed with %ld rows to go", ra->left);
        return -1;
    }
    ra->left -= 1;
    stream_time_text(&c->src.ri, &rec, t_text);
    memset(&geo, 0, sizeof geo);
    if (c->src.feed_on) {
        estimate_geo_at(&c->src.feed, rec.t_rel, &geo);
    }
    *dg_ref = geo.dg_ref_mgal;
    st = line_step(ra->filter, NULL, &c->cfg, &rec.in, &out, &lo, &ev);
    row = row_of_epoch(st, &out, &ra->last, &ra->have_last);
    line[estimate_format_row(line, row.out, t_text, row.flags, row.valid, &geo)] = '\0';
    return 1;
}

/* The smoother's pass, the commit of the output and the one summary line. */
static int run_finish(run_ctx *c, gis_filter *filter)
{
    rows_again again;
    char gnss_part[460] = "";
    char qc_header[1300] = "";
    char extra_header[2000] = "";
    int verdict = 0;
    double dt;
    stream_stop_reader(&c->src);
    if (c->rows == 0 && c->src.ri.sd != NULL) {
        fprintf(stderr, "gis run: %s:%ld: no platform epoch: a strapdown log must outlast the "
                "front end's alignment (%.0f s of samples with the GNSS solution's navigation "
                "from their start)\n", c->in_path, c->src.rd.line,
                (double)c->src.sd.fe.cfg.align_s);
        return -1;
    }
    if (c->rows == 0) {
        fprintf(stderr, "gis run: %s:%ld: no data rows\n", c->in_path, c->src.rd.line);
        return -1;
    }
    if (c->src.feed_on) {
        gnss_feed_finish(&c->src.feed);
        verdict = gnss_feed_verdict(&c->src.feed, c->verdict, sizeof c->verdict);
        if (verdict < 0) {
            fprintf(stderr, "gis run: %s and %s: %s; no output written\n", c->in_path,
                    c->gnss_path, c->verdict);
            return -1;
        }
        if (verdict > 0) {
            fprintf(stderr, "gis run: %s: %s\n", c->gnss_path, c->verdict);
        }
    }
    if (c->platform_open) {
        c->platform_open = 0;
        if (out_commit(&c->platform, c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis run: %s\n", c->err);
            return -1;
        }
    }
    line_qc_fixes(&c->qc, c->src.feed_on ? &c->src.feed.counts : NULL);
    {
        gis_qc_report rep;
        char text[1200];
        (void)gis_qc_report_now(&c->qc, &rep);
        if (line_qc_nis_warning(&rep, (double)c->qc.cfg.window_s, c->qc_t_first, text,
                                sizeof text)) {
            /* the configuration (a stated noise, the solution's σ) is not this line's; on a
             * strapdown log the velocity's also rise with a heading error in turns (the
             * heading is the GNSS course at the end of the alignment: a crab angle is a
             * heading error; docs/results.md §11: 1° gives a velocity NIS of 700 in turns,
             * 0.4 on a straight line) */
            const int heading_hint = c->src.ri.sd != NULL && rep.far[GIS_QC_VELOCITY] > 0;
            fprintf(stderr, "gis run: warning: the innovations contradict the configuration: %s; "
                    "a filter told the truth averages 1 (the stated IMU noise or the solution's "
                    "sigma is not this line's%s; README \"Sensor noise from the line\")\n", text,
                    heading_hint ? "; or, in turns, the strapdown heading is off: it is the GNSS "
                    "course at the end of the alignment, so a crab angle there is a heading error "
                    "until the heading aid has seen a turn"
                                 : "");
            c->ws.warnings += 1;
        }
        if (c->qc_target > 0.0) {
            line_qc_verdict(&c->qc, &rep, c->qc_t_first, c->lag_s, text, sizeof text);
            fprintf(stderr, "gis run: qc: %s\n", text);
            snprintf(qc_header, sizeof qc_header, "# qc: %s\n", text);
        }
    }
    run_heading_aid_line(c, qc_header, extra_header, sizeof extra_header);
    memset(&again, 0, sizeof again);
    again.c = c;
    again.filter = filter;
    again.left = -1;
    if (estimate_sink_commit(&c->sink, c->replay, &c->cfg, run_rows_again, &again, c->out_path,
                             extra_header, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    if (c->config_out_open) {
        c->config_out_open = 0;
        if (out_commit(&c->config_out, c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis run: %s\n", c->err);
            return -1;
        }
    }
    if (c->src.feed_on) {
        gnss_feed_summary(&c->src.feed, verdict > 0, gnss_part, sizeof gnss_part);
    }
    dt = clock_now_s() - c->t0;
    fprintf(stderr,
            "gis run: %ld epochs (%ld without GNSS), %ld updates, %ld gated, %ld skipped, "
            "%ld restarts, %ld warnings%s; %.2f s, %.0f epochs/s -> %s\n",
            c->rows, c->no_gnss, c->updated, c->gated, c->skipped, c->restarts, c->ws.warnings,
            gnss_part, dt, (double)c->rows / (dt > 0 ? dt : 1e-9), c->out_path);
    return 0;
}

int cmd_run(int argc, char **argv)
{
    static run_ctx ctx;
    static gis_filter filter;
    run_ctx *c = &ctx;
    int rc;
    memset(c, 0, sizeof *c);
    c->max_sdu = GNSS_MAX_SDU_M;
    c->profile = -1;
    c->gfmt.kind = GNSS_FORMAT_AUTO;
    c->gfmt.week = -1;
    c->t0 = clock_now_s();
    if ((rc = run_parse_args(c, argc, argv)) >= 0 || (rc = run_configure(c, &filter)) >= 0) {
        return rc;
    }
    rc = run_open_input(c) == 0 && run_config_over_log(c, &filter) == 0 &&
         run_heading_aid_setup(c) == 0 && run_antenna(c) == 0 &&
         ((!c->smooth && !run_tunes(c)) || run_replay(c) == 0) &&
         (!run_tunes(c) || run_tune(c, &filter) == 0) &&
         run_open_output(c) == 0 && run_epochs(c, &filter) == 0 && run_finish(c, &filter) == 0
             ? 0
             : 1;
    run_cleanup(c);
    return rc;
}
