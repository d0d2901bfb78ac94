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

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "csv_prefetch.h"
#include "csv_read.h"
#include "filter_config.h"
#include "geodesy.h"
#include "gis/gis_filter.h"
#include "gnss_feed.h"
#include "gnss_read.h"
#include "out_file.h"
#include "smoother.h"
#include "tune.h"

#define MAX_WARNINGS_SHOWN 20

enum { C_T, C_F1, C_F2, C_F3, C_W1, C_W2, C_W3, C_R, C_RDOT, C_RDDOT, C_LAT, C_DW1, C_DW2,
       C_DW3, C_RSIG, C_COUNT };
static const char *const col_names[C_COUNT] = {"t", "f1", "f2", "f3", "w1", "w2", "w3",
                                               "r", "rdot", "rddot", "lat", "dw1", "dw2",
                                               "dw3", "r_sigma"};
#define N_REQUIRED C_DW1   /* a stream with GNSS columns: t .. lat */
#define N_REQUIRED_IMU C_R /* an IMU log for --gnss: t, f, w */
#define T_TEXT_MAX 40

static const char *const out_header =
    "# format=gis-estimate/1\n"
    "# producer=gis run (flight library, causal Kalman filter)\n"
    "# sign: g = G_true - G_normal (gravitational anomaly, platform axes E N U); the geodetic\n"
    "#   gravity disturbance is about -g3. Only g3 - f3 is observed: a constant offset\n"
    "#   between g3 and f3 is not observable without an external tie.\n"
    "# columns:\n"
    "#   t                 s      epoch time, as written in the input (its time base)\n"
    "#   g3, g3_sigma      m/s^2  vertical anomaly estimate and its standard deviation\n"
    "#   f3, f3_sigma      m/s^2  vertical accelerometer error estimate and sigma\n"
    "#   g1, g2            m/s^2  horizontal anomaly estimates (0 when frozen, the default)\n"
    "#   q1, q2            m      corrected INS horizontal position: offset of the\n"
    "#                            platform's y3 axis from the radius (ideal: 0)\n"
    "#   q1_sigma..q3_sigma m     sigma of the position errors (0: state inhibited)\n"
    "#   p1_sigma..p3_sigma m/s   sigma of the specific-momentum errors\n"
    "#   tilt1, tilt2      rad    platform tilts q1/r, q2/r\n"
    "#   innovation        m/s^2 (dalembert-2d) or m (radius-3d); 0 without GNSS\n"
    "#   innovation_sigma  same unit, sqrt of the innovation variance\n"
    "#   nis               1      normalised innovation squared, -1 when no update\n"
    "#   flags             bits   1 GNSS, 2 updated, 4 gated, 8 refused, 16 forced,\n"
    "#                            32 (re)initialised, 64 epoch skipped (input refused)\n"
    "t,g3,g3_sigma,f3,f3_sigma,g1,g2,q1,q2,q1_sigma,q2_sigma,q3_sigma,p1_sigma,p2_sigma,"
    "p3_sigma,tilt1,tilt2,innovation,innovation_sigma,nis,flags\n";

/* Columns added with --gnss (docs/design.md §7a). */
static const char *const gnss_header =
    "#   lat_gd, lon       deg    geodetic WGS84 latitude and longitude (GNSS, interpolated)\n"
    "#   h                 m      ellipsoidal height (GNSS, interpolated)\n"
    "#   dg_ref            mGal   normal gravity of the library's field (GM + J2 + rotation)\n"
    "#                            minus WGS84 normal gravity (level ellipsoid), at lat_gd, h\n"
    "#   dg, dg_sigma      mGal   gravity disturbance dg = dg_ref - 1e5 g3: positive where\n"
    "#                            gravity is stronger, relative to WGS84 normal gravity at the\n"
    "#                            point's ellipsoidal height (the convention of boule)\n";
static const char *const gnss_columns = ",lat_gd,lon,h,dg_ref,dg,dg_sigma";

static void usage_run(void)
{
    fprintf(stderr,
            "usage: gis run STREAM.csv -o EST.csv [--config FILTER.ini] "
            "[--scheme dalembert-2d|radius-3d] [--smooth]\n"
            "       gis run IMU.csv --gnss SOLUTION.pos|GNSS.csv -o EST.csv [--config FILTER.ini] "
            "[--smooth] [--gnss-max-sdu M] [--gnss-format sow7 --week N]\n"
            "  --profile flight|postprocess  starting configuration before --config (default:\n"
            "                                postprocess with --smooth, flight without)\n");
}

/* Geodetic position and dg_ref of an output row (--gnss). */
typedef struct {
    int on;
    double lat_deg, lon_deg, h, dg_ref_mgal;
} row_geo;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void write_row(FILE *fp, const gis_output *o, const char *t_text, unsigned flags,
                      int valid, const row_geo *geo)
{
    char line[1024];
    char *p = line;
    const double vals[] = {o->g[2], o->g_sigma[2], o->f3, o->f3_sigma, o->g[0], o->g[1],
                           o->q[0], o->q[1], o->q_sigma[0], o->q_sigma[1], o->q_sigma[2],
                           o->p_sigma[0], o->p_sigma[1], o->p_sigma[2], o->tilt[0],
                           o->tilt[1], o->innovation, o->innovation_sigma, o->nis};
    size_t i;
    {
        const size_t n = strlen(t_text);
        memcpy(p, t_text, n);
        p += n;
    }
    for (i = 0; i < sizeof vals / sizeof vals[0]; ++i) {
        *p++ = ',';
        p += out_format_real(p, valid ? vals[i] : NAN);
    }
    *p++ = ',';
    p += out_format_count(p, flags);
    if (geo->on) {
        const double gv[6] = {geo->lat_deg, geo->lon_deg, geo->h, geo->dg_ref_mgal,
                              valid ? geo->dg_ref_mgal - 1e5 * o->g[2] : NAN,
                              valid ? 1e5 * o->g_sigma[2] : NAN};
        for (i = 0; i < 6; ++i) {
            *p++ = ',';
            p += out_format_real(p, gv[i]);
        }
    }
    *p++ = '\n';
    fwrite(line, 1, (size_t)(p - line), fp);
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

/* --smooth: run the backward pass, then rewrite the forward rows with the smoothed
 * columns appended (and, with --gnss, dg_rts from the per-row dg_ref in geo_side). of is
 * replaced by a new temporary holding the merged file. */
static int merge_smoothed(out_file *of, rts_store *rts, FILE *geo_side, const char *out_path,
                          char *err, size_t errlen)
{
    FILE *sm = tmpfile();
    out_file merged;
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    double prev[2] = {NAN, NAN};
    long row = 0;
    int in_data = 0;
    double t0 = now_s();
    if (!sm) {
        snprintf(err, errlen, "cannot create a temporary file for the smoother");
        return -1;
    }
    if (rts_backward(rts, sm, err, errlen) != 0) {
        fclose(sm);
        return -1;
    }
    /* the forward temporary was written through a FILE* opened "w": close and reread it */
    if (fclose(of->fp) != 0) {
        of->fp = NULL;
        fclose(sm);
        snprintf(err, errlen, "%.900s: write failed", of->tmp_path);
        return -1;
    }
    of->fp = fopen(of->tmp_path, "r");
    if (!of->fp || out_open(&merged, out_path, err, errlen) != 0) {
        fclose(sm);
        if (!of->fp) {
            snprintf(err, errlen, "%.900s: cannot reread the forward pass", of->tmp_path);
        }
        return -1;
    }
    rewind(sm);
    if (geo_side) {
        rewind(geo_side);
    }
    while ((len = getline(&line, &cap, of->fp)) > 0) {
        if (!in_data) {
            fputs(line, merged.fp);
            if (line[0] != '#') {
                in_data = 1; /* that was the header */
            }
            continue;
        }
        {
            double v[2];
            char a[40], b[40];
            if (fread(v, sizeof(double), 2, sm) != 2) {
                snprintf(err, errlen, "smoother: fewer results than rows at row %ld", row + 1);
                free(line);
                fclose(sm);
                out_abort(&merged);
                return -1;
            }
            if (isnan(v[0])) {
                v[0] = prev[0]; /* a skipped epoch repeats the last value */
                v[1] = prev[1];
            }
            prev[0] = v[0];
            prev[1] = v[1];
            if (line[len - 1] == '\n') {
                line[--len] = '\0';
            }
            out_format_real(a, v[0]);
            out_format_real(b, v[1]);
            fprintf(merged.fp, "%s,%s,%s", line, a, b);
            if (geo_side) {
                double ref;
                if (fread(&ref, sizeof ref, 1, geo_side) != 1) {
                    snprintf(err, errlen, "dg_ref side file: fewer values than rows at row %ld",
                             row + 1);
                    free(line);
                    fclose(sm);
                    out_abort(&merged);
                    return -1;
                }
                out_format_real(a, ref - 1e5 * v[0]);
                out_format_real(b, 1e5 * v[1]);
                fprintf(merged.fp, ",%s,%s", a, b);
            }
            fputc('\n', merged.fp);
            ++row;
        }
    }
    free(line);
    fclose(sm);
    out_abort(of); /* the forward temporary */
    *of = merged;
    fprintf(stderr, "gis run: smoother %ld epochs, %.0f bytes/epoch spilled, %.2f s\n", row,
            (double)(rts->rec_doubles * sizeof(double)), now_s() - t0);
    return 0;
}

/* One parsed stream row, as the filter takes it; also the record of the replay file that
 * tuning passes read (README "Tuning the anomaly model"). */
typedef struct {
    gis_input in;                 /* in.t: whole seconds since the run's time origin (see
                                     run_input) and the fraction */
    double t_rel;                 /* s, the same as one number, for the host's own use */
    long line;                    /* of the row in the stream file, for warnings */
    char t_text[T_TEXT_MAX];      /* t as written in the file, for the output */
} epoch_record;

/* Where rows come from: the stream, its columns, and the time origin. The library gets
 * t − origin, origin being the whole seconds of the first row's t, split from the text
 * (csv_split_time): GPS seconds (1.4e9 s) would otherwise lose digits in a double. */
typedef struct {
    csv_prefetch *pf;
    const int *col;
    const char *path;
    double t_prev;       /* s since origin */
    long long origin;    /* s */
    int have_origin;
    gnss_feed *gnss;     /* --gnss: fixes attached to the epochs, else NULL */
    int week_seconds;    /* the log's t is GPS seconds of week (time=gps-week-seconds) */
} run_input;

/* Next row of the stream as a filter input: 1 row, 0 end, -1 error (message in err). */
static int read_record(run_input *ri, epoch_record *rec, long *offset, char *err, size_t errlen)
{
    const csv_row *row = NULL;
    const double *vals;
    const unsigned char *empty;
    const int *col = ri->col;
    gis_input *in = &rec->in;
    int k;
    int got = csv_prefetch_next(ri->pf, &row, err, errlen);
    if (got <= 0) {
        return got;
    }
    vals = row->v;
    empty = row->empty;
    if (!isfinite(vals[col[C_T]])) {
        snprintf(err, errlen, "%s:%ld:%ld: column 't': t is missing or not finite", ri->path,
                 row->line, row->track_pos);
        return -1;
    }
    if (!ri->have_origin) {
        ri->origin = row->time_sec;
        ri->have_origin = 1;
        if (ri->gnss && gnss_feed_prepare(ri->gnss, ri->origin) != 0) {
            snprintf(err, errlen, "out of memory for the GNSS solution's %zu fixes",
                     ri->gnss->sol->n);
            return -1;
        }
    }
    in->t.sec = row->time_sec - ri->origin;
    in->t.frac = row->time_frac;
    rec->t_rel = (double)in->t.sec + in->t.frac;
    if (!(rec->t_rel > ri->t_prev) && ri->week_seconds &&
        ri->t_prev - rec->t_rel > 0.5 * (double)GEO_GPS_WEEK_S) {
        snprintf(err, errlen, "%s:%ld:%ld: column 't': t goes back by %.3f s: a GPS week "
                 "rollover inside a time=gps-week-seconds log is not supported; write t as "
                 "seconds from the start of the header's week (continuing past 604800) or as "
                 "time=gps-seconds", ri->path, row->line, row->track_pos,
                 ri->t_prev - rec->t_rel);
        return -1;
    }
    if (!(rec->t_rel > ri->t_prev)) {
        snprintf(err, errlen, "%s:%ld:%ld: column 't': t is not strictly increasing", ri->path,
                 row->line, row->track_pos);
        return -1;
    }
    ri->t_prev = rec->t_rel;
    out_format_time(rec->t_text, row->time_sec, row->time_frac);
    for (k = 0; k < 3; ++k) {
        in->f[k] = vals[col[C_F1 + k]];
        in->w[k] = vals[col[C_W1 + k]];
    }
    in->has_dw = col[C_DW1] >= 0 && col[C_DW2] >= 0 && col[C_DW3] >= 0;
    for (k = 0; k < 3 && in->has_dw; ++k) {
        in->dw[k] = vals[col[C_DW1 + k]];
        if (empty[col[C_DW1 + k]] || isnan(in->dw[k])) {
            in->has_dw = 0; /* no ω̇ on this row: formed from ω */
        }
    }
    if (!in->has_dw) {
        in->dw[0] = in->dw[1] = in->dw[2] = 0.0;
    }
    if (ri->gnss) {
        gnss_feed_attach(ri->gnss, rec->t_rel, in);
    } else {
        in->r = vals[col[C_R]];
        in->rdot = vals[col[C_RDOT]];
        in->rddot = vals[col[C_RDDOT]];
        in->lat = vals[col[C_LAT]] * (3.14159265358979323846 / 180.0);
        in->has_gnss = !isnan(in->r) && !isnan(in->rdot) && !isnan(in->rddot) && !isnan(in->lat);
        in->r_sigma = col[C_RSIG] >= 0 && !isnan(vals[col[C_RSIG]]) ? vals[col[C_RSIG]] : 0.0;
    }
    rec->line = row->line;
    *offset = row->offset;
    return 1;
}

/* What step_epoch did besides the filter step, for the caller's warnings. */
typedef struct {
    int gnss_dropped; /* GNSS values were refused: the epoch was used without GNSS */
    int restarted;    /* a gap longer than dt_max restarted the filter */
    double gap_s;     /* s, that gap */
} epoch_events;

/* The row policy of the file comment, the same in every pass: GNSS out of range → the
 * epoch without GNSS; a gap beyond dt_max → restart. in->has_gnss may be cleared. */
static gis_status step_epoch(gis_filter *filter, const gis_config *cfg, gis_input *in,
                             gis_output *out, epoch_events *ev)
{
    gis_status st = gis_filter_step(filter, in, out);
    ev->gnss_dropped = 0;
    ev->restarted = 0;
    ev->gap_s = 0.0;
    if ((st == GIS_ERR_RANGE || st == GIS_ERR_NONFINITE) && in->has_gnss) {
        in->has_gnss = 0;
        if (gis_filter_step(filter, in, out) == GIS_OK) {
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
        st = gis_filter_step(filter, in, out);
    }
    return st;
}

/* A tuning pass: the whole line from the replay file with the auto key at 10^x. */
typedef struct {
    FILE *replay;
    long records;
    gis_config cfg;
    filter_tune_key key;
    gis_filter *filter;
    int pass;
    int is_tty;
    long used; /* epochs that entered the likelihood in the last pass */
} tune_pass;

static double tune_objective_pass(void *user, double x)
{
    tune_pass *tp = (tune_pass *)user;
    gis_config cfg = tp->cfg;
    epoch_record rec;
    double ll = 0.0;
    long n;
    filter_tune_apply(tp->key, pow(10.0, x), &cfg);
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
        if (fread(&rec, sizeof rec, 1, tp->replay) != 1) {
            return NAN;
        }
        if (step_epoch(tp->filter, &cfg, &rec.in, &out, &ev) != GIS_OK) {
            continue;
        }
        if ((out.flags & (GIS_FLAG_UPDATED | GIS_FLAG_GATED)) && out.innovation_sigma > 0.0) {
            ll += tune_epoch_loglik(out.innovation, out.innovation_sigma,
                                    (out.flags & GIS_FLAG_GATED) != 0, (double)cfg.gate_sigma);
            tp->used += 1;
        }
    }
    return tp->used > 0 ? ll : NAN; /* no measurement: nothing to choose by */
}

/* Parse the whole stream into a replay file (unlinked at once), then maximise the
 * innovation likelihood over the auto key and set it in cfg. 0 ok, -1 with message. */
static int tune_config(run_input *ri, const char *out_path, filter_tune_key key,
                       gis_config *cfg, gis_filter *filter, FILE **replay_out, long *records,
                       tune_result *res, char *err, size_t errlen)
{
    const char *in_path = ri->path;
    char path[1100];
    int fd;
    FILE *fp;
    tune_pass tp;
    epoch_record rec;
    double lo, hi;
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
    while ((got = read_record(ri, &rec, &offset, err, errlen)) > 0) {
        if (fwrite(&rec, sizeof rec, 1, fp) != 1) {
            snprintf(err, errlen, "%.900s: cannot write the replay file", path);
            return -1;
        }
        *records += 1;
    }
    if (got < 0) {
        return -1;
    }
    if (*records == 0) {
        snprintf(err, errlen, "%s: no data rows", in_path);
        return -1;
    }
    tp.replay = fp;
    tp.records = *records;
    tp.cfg = *cfg;
    tp.key = key;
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
    filter_tune_apply(key, pow(10.0, res->x), cfg);
    return fseek(fp, 0L, SEEK_SET) == 0 ? 0 : -1;
}

/* Everything one run holds. run_cleanup releases whatever is open: the one cleanup path
 * of the command. */
typedef struct {
    /* options */
    const char *in_path, *out_path, *cfg_path, *scheme_name, *gnss_path;
    double max_sdu;  /* m */
    int smooth;
    int profile;     /* -1: by --smooth; 0 flight; 1 postprocess */
    /* configuration */
    gis_config cfg;
    filter_tuning tuning;
    tune_result tuned;
    /* input */
    csv_reader rd;
    int rd_open;
    int col[C_COUNT];
    csv_prefetch *pf;
    run_input ri;
    gnss_format gfmt; /* --gnss-format, --week */
    gnss_solution sol;
    gnss_feed feed;
    int feed_on;
    FILE *replay;    /* tuning: the parsed stream, replayed by the final pass */
    long replay_left;
    /* output */
    out_file of;
    int of_open;
    rts_store rts;
    int rts_open;
    FILE *geo_side;  /* --gnss --smooth: dg_ref per row for dg_rts */
    row_geo geo;
    warn_state ws;
    long rows, updated, gated, skipped, no_gnss, restarts;
    double t0;
    char err[1024];
    char verdict[1024];  /* --gnss: the solution's verdict after the line (gnss_feed_verdict) */
} run_ctx;

static void run_cleanup(run_ctx *c)
{
    csv_prefetch_stop(c->pf);
    c->pf = NULL;
    if (c->replay) {
        fclose(c->replay);
        c->replay = NULL;
    }
    if (c->geo_side) {
        fclose(c->geo_side);
        c->geo_side = NULL;
    }
    if (c->feed_on) {
        gnss_feed_free(&c->feed);
        c->feed_on = 0;
    }
    gnss_free(&c->sol);
    if (c->of_open) {
        out_abort(&c->of);
        c->of_open = 0;
    }
    if (c->rts_open) {
        rts_close(&c->rts);
        c->rts_open = 0;
    }
    if (c->rd_open) {
        csv_close(&c->rd);
        c->rd_open = 0;
    }
}

/* -1: go on; otherwise the exit status. */
static int run_parse_args(run_ctx *c, int argc, char **argv)
{
    int i;
    for (i = 0; i < argc; ++i) {
        const char *a = argv[i];
        const int has_value = i + 1 < argc;
        if (strcmp(a, "-o") == 0 && has_value) {
            c->out_path = argv[++i];
        } else if (strcmp(a, "--config") == 0 && has_value) {
            c->cfg_path = argv[++i];
        } else if (strcmp(a, "--scheme") == 0 && has_value) {
            c->scheme_name = argv[++i];
        } else if (strcmp(a, "--smooth") == 0) {
            c->smooth = 1;
        } else if (strcmp(a, "--profile") == 0 && has_value) {
            const char *v = argv[++i];
            if (strcmp(v, "flight") != 0 && strcmp(v, "postprocess") != 0) {
                fprintf(stderr, "gis run: --profile takes flight or postprocess\n");
                return 2;
            }
            c->profile = v[0] == 'p';
        } else if (strcmp(a, "--gnss") == 0 && has_value) {
            c->gnss_path = argv[++i];
        } else if (strcmp(a, "--gnss-format") == 0 && has_value) {
            const char *v = argv[++i];
            if (strcmp(v, "sow7") != 0 && strcmp(v, "auto") != 0) {
                fprintf(stderr, "gis run: --gnss-format takes auto (RTKLIB .pos or gis-gnss/1, "
                        "by content) or sow7\n");
                return 2;
            }
            c->gfmt.kind = v[0] == 's' ? GNSS_FORMAT_SOW7 : GNSS_FORMAT_AUTO;
        } else if (strcmp(a, "--week") == 0 && has_value) {
            char *end;
            c->gfmt.week = strtol(argv[++i], &end, 10);
            if (*end != '\0' || end == argv[i] || c->gfmt.week < 0 || c->gfmt.week > 100000) {
                fprintf(stderr, "gis run: --week needs a GPS week number (0-100000)\n");
                return 2;
            }
        } else if (strcmp(a, "--gnss-max-sdu") == 0 && has_value) {
            char *end;
            c->max_sdu = strtod(argv[++i], &end);
            if (*end != '\0' || !(c->max_sdu > 0.0) || !isfinite(c->max_sdu)) {
                fprintf(stderr, "gis run: --gnss-max-sdu needs a positive number of metres\n");
                return 2;
            }
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage_run();
            return 0;
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "gis run: unknown or incomplete option '%s'\n", a);
            usage_run();
            return 2;
        } else if (!c->in_path) {
            c->in_path = a;
        } else {
            fprintf(stderr, "gis run: unexpected argument '%s'\n", a);
            usage_run();
            return 2;
        }
    }
    if (!c->in_path || !c->out_path) {
        usage_run();
        return 2;
    }
    if ((c->gfmt.kind == GNSS_FORMAT_SOW7) != (c->gfmt.week >= 0) ||
        (c->gfmt.kind == GNSS_FORMAT_SOW7 && !c->gnss_path)) {
        fprintf(stderr, "gis run: --gnss-format sow7 and --week N go together, with --gnss\n");
        return 2;
    }
    {
        const char *inputs[3] = {c->in_path, c->gnss_path, c->cfg_path};
        if (out_is_an_input(c->out_path, inputs, 3)) {
            fprintf(stderr, "gis run: the output %s is one of the inputs (the same file); "
                    "refusing to overwrite it\n", c->out_path);
            return 2;
        }
    }
    return -1;
}

/* The profile, then --config, then --scheme. -1: go on; otherwise the exit status. */
static int run_configure(run_ctx *c, gis_filter *filter)
{
    gis_config_default(&c->cfg, GIS_SCHEME_DALEMBERT_2D);
    c->tuning.key = FILTER_TUNE_NONE;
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

/* --gnss: the solution and the offset from its times to the IMU file's time base. */
static int run_open_gnss(run_ctx *c)
{
    long long offset_sec = 0;
    if (gnss_load(c->gnss_path, &c->gfmt, &c->sol, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    if (c->sol.gps_time) {
        /* .pos times are GPS seconds: the IMU file must say in which base its t is */
        const char *tb = c->rd.time_base;
        if (strcmp(tb, "gps-seconds") == 0) {
            offset_sec = 0;
        } else if (strcmp(tb, "gps-week-seconds") == 0 && c->rd.week >= 0) {
            offset_sec = -(long long)c->rd.week * GEO_GPS_WEEK_S;
        } else {
            fprintf(stderr, "gis run: %s: %s; the GNSS solution %s is in GPST, so the IMU "
                    "file needs a header comment '# time=gps-week-seconds week=NNNN' or "
                    "'# time=gps-seconds' (since 1980-01-06 00:00:00 GPST)\n", c->in_path,
                    tb[0] == '\0' ? "no time base is given"
                    : strcmp(tb, "gps-week-seconds") == 0 ? "time=gps-week-seconds without a valid week="
                    : "unknown time base", c->gnss_path);
            return -1;
        }
    }
    gnss_feed_init(&c->feed, &c->sol, offset_sec, 0, c->max_sdu);
    {
        /* refused at once when the two files do not overlap (a wrong week=, another
         * flight's solution), rather than after a whole line without GNSS */
        long long a_sec, b_sec;
        double a_frac, b_frac;
        if (csv_time_span(&c->rd, c->col[C_T], &a_sec, &a_frac, &b_sec, &b_frac) == 0 &&
            gnss_feed_check_span(&c->feed, a_sec, a_frac, b_sec, b_frac, c->err,
                                 sizeof c->err) != 0) {
            fprintf(stderr, "gis run: %s and %s: %s\n", c->in_path, c->gnss_path, c->err);
            return -1;
        }
    }
    c->feed_on = 1;
    c->ri.gnss = &c->feed;
    c->geo.on = 1;
    return 0;
}

/* The stream (or IMU log), its columns, the GNSS solution and the reader thread. */
static int run_open_input(run_ctx *c)
{
    int i;
    if (csv_open(&c->rd, c->in_path, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        csv_close(&c->rd);
        return -1;
    }
    c->rd_open = 1;
    if (c->rd.format[0] && strcmp(c->rd.format, "gis-stream/1") != 0) {
        fprintf(stderr, "gis run: %s: format is '%s', expected gis-stream/1\n", c->in_path,
                c->rd.format);
        return -1;
    }
    for (i = 0; i < C_COUNT; ++i) {
        c->col[i] = csv_column(&c->rd, col_names[i]);
        if (i < (c->gnss_path ? N_REQUIRED_IMU : N_REQUIRED) && c->col[i] < 0) {
            fprintf(stderr, "gis run: %s:%ld: header lacks the required column '%s'\n",
                    c->in_path, c->rd.line, col_names[i]);
            return -1;
        }
        if (c->gnss_path && i >= C_R && i <= C_LAT && c->col[i] >= 0) {
            fprintf(stderr, "gis run: %s:%ld: the stream has the GNSS column '%s' and --gnss "
                    "gives a solution: use one GNSS source\n", c->in_path, c->rd.line,
                    col_names[i]);
            return -1;
        }
    }
    c->rd.time_col = c->col[C_T];
    c->ri.col = c->col;
    c->ri.path = c->in_path;
    c->ri.t_prev = -INFINITY;
    c->ri.week_seconds = strcmp(c->rd.time_base, "gps-week-seconds") == 0;
    if (c->gnss_path && run_open_gnss(c) != 0) {
        return -1;
    }
    c->pf = csv_prefetch_start(&c->rd, c->col[C_T]);
    c->ri.pf = c->pf;
    if (!c->pf) {
        fprintf(stderr, "gis run: cannot start the reader thread\n");
        return -1;
    }
    return 0;
}

/* An auto key: the whole line into the replay file, the likelihood search, the value. */
static int run_tune(run_ctx *c, gis_filter *filter)
{
    const double tt = now_s();
    const int rc = tune_config(&c->ri, c->out_path, c->tuning.key, &c->cfg, filter, &c->replay,
                               &c->replay_left, &c->tuned, c->err, sizeof c->err);
    csv_prefetch_stop(c->pf);
    c->pf = NULL;
    c->ri.pf = NULL;
    if (rc != 0 || gis_filter_init(filter, &c->cfg) != GIS_OK) {
        fprintf(stderr, "gis run: %s\n", rc != 0 ? c->err : "tuned configuration out of range");
        return -1;
    }
    fprintf(stderr, "gis run: %s = %.3g by the innovation likelihood (%d passes, %.2f s)%s\n",
            filter_tune_name(c->tuning.key), pow(10.0, c->tuned.x), c->tuned.evals,
            now_s() - tt,
            c->tuned.at_edge ? "; warning: at the end of the search range, the maximum may lie beyond"
                             : "");
    return 0;
}

/* The header: the build, the configuration, the column notes and names. */
static void run_write_header(run_ctx *c)
{
    FILE *fp = c->of.fp;
    const int gnss = c->gnss_path != NULL;
    const char *names = strrchr(out_header, '\n');
    fprintf(fp, "# %s\n# source=%s\n# scheme=%s\n# profile=%s%s\n", gis_build_description(),
            c->in_path, filter_scheme_name(c->cfg.scheme),
            c->profile ? "postprocess" : "flight", c->cfg_path ? ", then the keys of --config" : "");
    if (c->cfg_path) {
        fprintf(fp, "# config_file=%s\n", c->cfg_path);
    }
    filter_config_write(fp, &c->cfg, &c->tuning);
    if (c->tuning.key != FILTER_TUNE_NONE) {
        fprintf(fp, "# tuned: %s=%.6g (maximum of the innovation log-likelihood %.10g, "
                "%d forward passes)\n", filter_tune_name(c->tuning.key), pow(10.0, c->tuned.x),
                c->tuned.value, c->tuned.evals);
    }
    if (gnss) {
        fprintf(fp, "# gnss=%s (%s; %s)\n# time=%s", c->gnss_path, c->sol.kind,
                c->sol.gps_time ? "GPST" : "t in the IMU time base",
                c->rd.time_base[0] ? c->rd.time_base : "unspecified");
        if (c->rd.week >= 0) {
            fprintf(fp, " week=%ld", c->rd.week);
        }
        fputc('\n', fp);
    }
    /* comments, the --gnss and --smooth column notes, then the column line */
    while (names > out_header && names[-1] != '\n') {
        --names;
    }
    fwrite(out_header, 1, (size_t)(names - out_header), fp);
    if (gnss) {
        fputs(gnss_header, fp);
    }
    if (c->smooth) {
        fputs("#   g3_rts, g3_rts_sigma m/s^2 fixed-interval Rauch-Tung-Striebel smoothed g3\n", fp);
        if (gnss) {
            fputs("#   dg_rts, dg_rts_sigma mGal the same as a gravity disturbance\n", fp);
        }
    }
    fwrite(names, 1, strlen(names) - 1, fp);
    if (gnss) {
        fputs(gnss_columns, fp);
    }
    if (c->smooth) {
        fputs(gnss ? ",g3_rts,g3_rts_sigma,dg_rts,dg_rts_sigma" : ",g3_rts,g3_rts_sigma", fp);
    }
    fputc('\n', fp);
}

static int run_open_output(run_ctx *c)
{
    if (out_open(&c->of, c->out_path, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    c->of_open = 1;
    run_write_header(c);
    if (c->smooth) {
        if (rts_open(&c->rts, c->out_path, &c->cfg, c->err, sizeof c->err) != 0) {
            fprintf(stderr, "gis run: %s\n", c->err);
            return -1;
        }
        c->rts_open = 1;
        if (c->gnss_path && !(c->geo_side = tmpfile())) {
            fprintf(stderr, "gis run: cannot create a temporary file for dg_ref\n");
            return -1;
        }
    }
    c->ws.warnings = 0;
    c->ws.path = c->in_path;
    return 0;
}

/* Next record, from the replay file after tuning or from the stream: 1, 0 end, -1 error. */
static int run_next_record(run_ctx *c, epoch_record *rec, long *offset)
{
    if (c->replay) {
        if (c->replay_left == 0) {
            return 0;
        }
        if (fread(rec, sizeof *rec, 1, c->replay) != 1) {
            fprintf(stderr, "gis run: replay file: read failed\n");
            return -1;
        }
        --c->replay_left;
        return 1;
    } else {
        const int got = read_record(&c->ri, rec, offset, c->err, sizeof c->err);
        if (got < 0) {
            fprintf(stderr, "gis run: %s\n", c->err);
        }
        return got;
    }
}

/* --gnss: the row's geodetic position and dg_ref (and dg_ref to the smoother's side file). */
static int run_row_geo(run_ctx *c, const epoch_record *rec)
{
    double la, lo;
    gnss_feed_position(&c->feed, rec->t_rel, &la, &lo, &c->geo.h, &c->geo.dg_ref_mgal);
    c->geo.lat_deg = la * (180.0 / 3.14159265358979323846);
    c->geo.lon_deg = lo * (180.0 / 3.14159265358979323846);
    if (c->geo_side && fwrite(&c->geo.dg_ref_mgal, sizeof(double), 1, c->geo_side) != 1) {
        fprintf(stderr, "gis run: cannot write the dg_ref side file\n");
        return -1;
    }
    return 0;
}

/* The epochs: filter, warnings, smoother spill, rows. */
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
    while ((got = run_next_record(c, &rec, &offset)) > 0) {
        gis_output out;
        epoch_events ev;
        gis_status st;
        ++c->rows;
        c->no_gnss += !rec.in.has_gnss;
        if (c->geo.on && run_row_geo(c, &rec) != 0) {
            return -1;
        }
        st = step_epoch(filter, &c->cfg, &rec.in, &out, &ev);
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
        if (c->smooth && rts_push(&c->rts, filter, st == GIS_OK,
                                  st == GIS_OK && (out.flags & GIS_FLAG_INIT)) != 0) {
            fprintf(stderr, "gis run: %s: cannot write the smoother's spill file\n", c->out_path);
            return -1;
        }
        if (st == GIS_OK) {
            last = out;
            have_last = 1;
            c->updated += (out.flags & GIS_FLAG_UPDATED) != 0;
            c->gated += (out.flags & GIS_FLAG_GATED) != 0;
            write_row(c->of.fp, &out, rec.t_text, out.flags, 1, &c->geo);
        } else {
            if (st != GIS_ERR_NOT_INITIALISED) {
                char msg[160];
                snprintf(msg, sizeof msg, "epoch refused by the filter (%s): IMU value "
                         "not finite or out of range; last estimate repeated",
                         gis_status_name(st));
                warn(&c->ws, rec.line, msg);
            }
            ++c->skipped;
            write_row(c->of.fp, &last, rec.t_text, GIS_FLAG_SKIPPED, have_last, &c->geo);
        }
        if (is_tty && (c->rows & 0xFFF) == 0 && now_s() - last_progress > 0.5) {
            if (c->replay) {
                fprintf(stderr, "\rgis run: %ld rows left", c->replay_left);
            } else if (c->rd.size_bytes > 0) {
                fprintf(stderr, "\rgis run: %5.1f %% (%ld rows)",
                        100.0 * (double)offset / (double)c->rd.size_bytes, c->rows);
            }
            last_progress = now_s();
        }
    }
    if (is_tty) {
        fprintf(stderr, "\r%60s\r", "");
    }
    return got;
}

/* The smoother's pass, the commit of the output and the one summary line. */
static int run_finish(run_ctx *c)
{
    char gnss_part[460] = "";
    int verdict = 0;
    double dt;
    csv_prefetch_stop(c->pf);
    c->pf = NULL;
    if (c->rows == 0) {
        fprintf(stderr, "gis run: %s:%ld: no data rows\n", c->in_path, c->rd.line);
        return -1;
    }
    if (c->feed_on) {
        gnss_feed_finish(&c->feed);
        verdict = gnss_feed_verdict(&c->feed, c->verdict, sizeof c->verdict);
        if (verdict < 0) {
            fprintf(stderr, "gis run: %s and %s: %s; no output written\n", c->in_path,
                    c->gnss_path, c->verdict);
            return -1;
        }
        if (verdict > 0) {
            fprintf(stderr, "gis run: %s: %s\n", c->gnss_path, c->verdict);
        }
    }
    if (c->smooth && merge_smoothed(&c->of, &c->rts, c->geo_side, c->out_path, c->err,
                                    sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    c->of_open = 0; /* out_commit consumes it, whatever it returns */
    if (out_commit(&c->of, c->err, sizeof c->err) != 0) {
        fprintf(stderr, "gis run: %s\n", c->err);
        return -1;
    }
    if (c->feed_on) {
        const gnss_counts *n = &c->feed.counts;
        snprintf(gnss_part, sizeof gnss_part,
                 "; GNSS %zu fixes: %ld fix/PPP used, %ld float down-weighted, %ld rejected "
                 "(Q 3-5), %ld rejected (sdu > %g m), %ld outside the IMU span, %ld superseded%s",
                 c->sol.n, n->used_fix, n->used_float, n->rej_quality, n->rej_sdu, c->max_sdu,
                 n->outside, n->superseded, verdict > 0 ? " (warning: few usable fixes)" : "");
    }
    dt = now_s() - c->t0;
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
    c->t0 = now_s();
    if ((rc = run_parse_args(c, argc, argv)) >= 0 || (rc = run_configure(c, &filter)) >= 0) {
        return rc;
    }
    rc = run_open_input(c) == 0 &&
         (c->tuning.key == FILTER_TUNE_NONE || run_tune(c, &filter) == 0) &&
         run_open_output(c) == 0 && run_epochs(c, &filter) == 0 && run_finish(c) == 0
             ? 0
             : 1;
    run_cleanup(c);
    return rc;
}
