#include "stream_rows.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "geodesy.h"
#include "out_file.h"

const char *const stream_col_names[C_COUNT] = {"t", "f1", "f2", "f3", "w1", "w2", "w3",
                                               "r", "rdot", "rddot", "lat", "dw1", "dw2",
                                               "dw3", "r_sigma"};

/* Next row of the stream as a filter input: 1 row, 0 end, -1 error (message in err). */
/* The reals of a record in the replay's order. */
static void replay_reals(epoch_record *rec, gis_real *r[REPLAY_REALS])
{
    gis_input *in = &rec->in;
    gis_real *const p[REPLAY_REALS] = {&in->t.frac, &in->f[0], &in->f[1], &in->f[2], &in->w[0],
                                       &in->w[1], &in->w[2], &in->dw[0], &in->dw[1], &in->dw[2],
                                       &in->r, &in->rdot, &in->rddot, &in->lat, &in->r_sigma,
                                       &in->vh[0], &in->vh[1]};
    memcpy(r, p, sizeof p);
}

int replay_write(FILE *fp, const epoch_record *rec)
{
    unsigned char buf[REPLAY_RECORD_BYTES];
    epoch_record copy = *rec;
    gis_real *r[REPLAY_REALS];
    const int64_t sec = rec->in.t.sec, line = (int64_t)rec->line;
    size_t k = 0;
    int i;
    replay_reals(&copy, r);
    memcpy(buf + k, &sec, 8);
    k += 8;
    for (i = 0; i < REPLAY_REALS; ++i) {
        memcpy(buf + k, r[i], sizeof(gis_real));
        k += sizeof(gis_real);
    }
    buf[k++] = (unsigned char)((rec->in.has_dw ? 1 : 0) | (rec->in.has_gnss ? 2 : 0) |
                               (rec->in.has_vh ? 4 : 0));
    memcpy(buf + k, &line, 8);
    return fwrite(buf, sizeof buf, 1, fp) == 1 ? 0 : -1;
}

int replay_read(FILE *fp, epoch_record *rec)
{
    unsigned char buf[REPLAY_RECORD_BYTES];
    gis_real *r[REPLAY_REALS];
    int64_t sec, line;
    size_t k = 0;
    int i;
    if (fread(buf, sizeof buf, 1, fp) != 1) {
        return -1;
    }
    memset(rec, 0, sizeof *rec);
    replay_reals(rec, r);
    memcpy(&sec, buf + k, 8);
    k += 8;
    for (i = 0; i < REPLAY_REALS; ++i) {
        memcpy(r[i], buf + k, sizeof(gis_real));
        k += sizeof(gis_real);
    }
    rec->in.has_dw = (buf[k] & 1) != 0;
    rec->in.has_gnss = (buf[k] & 2) != 0;
    rec->in.has_vh = (buf[k] & 4) != 0;
    k += 1;
    memcpy(&line, buf + k, 8);
    rec->in.t.sec = sec;
    rec->line = (long)line;
    rec->t_rel = (double)rec->in.t.sec + rec->in.t.frac;
    return 0;
}

int replay_seek(FILE *fp, long index)
{
    return fseek(fp, index * (long)REPLAY_RECORD_BYTES, SEEK_SET) == 0 ? 0 : -1;
}

void stream_time_text(const run_input *ri, const epoch_record *rec, char text[T_TEXT_MAX])
{
    out_format_time(text, rec->in.t.sec + ri->origin, rec->in.t.frac);
}

/* The next row and its time (origin, checks): 1 row, 0 end, −1 error. */
static int next_timed_row(run_input *ri, const csv_row **row_out, gis_time *t, double *t_rel,
                          char *err, size_t errlen)
{
    const csv_row *row = NULL;
    const int *col = ri->col;
    int got = csv_prefetch_next(ri->pf, &row, err, errlen);
    const double *vals;
    if (got <= 0) {
        return got;
    }
    vals = row->v;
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
    t->sec = row->time_sec - ri->origin;
    t->frac = row->time_frac;
    *t_rel = (double)t->sec + t->frac;
    if (!(*t_rel > ri->t_prev) && ri->week_seconds &&
        ri->t_prev - *t_rel > 0.5 * (double)GEO_GPS_WEEK_S) {
        snprintf(err, errlen, "%s:%ld:%ld: column 't': t goes back by %.3f s: a GPS week "
                 "rollover inside a time=gps-week-seconds log is not supported; write t as "
                 "seconds from the start of the header's week (continuing past 604800) or as "
                 "time=gps-seconds", ri->path, row->line, row->track_pos,
                 ri->t_prev - *t_rel);
        return -1;
    }
    if (!(*t_rel > ri->t_prev)) {
        snprintf(err, errlen, "%s:%ld:%ld: column 't': t is not strictly increasing", ri->path,
                 row->line, row->track_pos);
        return -1;
    }
    ri->t_prev = *t_rel;
    *row_out = row;
    return 1;
}

/* A strapdown log: rows through the front end until it gives an epoch out. */
static int strapdown_record(run_input *ri, epoch_record *rec, long *offset, char *err,
                            size_t errlen)
{
    for (;;) {
        const csv_row *row = NULL;
        gis_time t;
        double t_rel;
        int ready = 0;
        const int got = next_timed_row(ri, &row, &t, &t_rel, err, errlen);
        if (got <= 0) {
            return got;
        }
        if (strapdown_feed_row(ri->sd, ri->gnss, row->v, t_rel, t, row->line, &rec->in,
                               &rec->line, &ready, err, errlen) != 0) {
            return -1;
        }
        if (ready) {
            rec->t_rel = (double)rec->in.t.sec + rec->in.t.frac;
            *offset = row->offset;
            return 1;
        }
    }
}

int stream_read_record(run_input *ri, epoch_record *rec, long *offset, char *err, size_t errlen)
{
    const csv_row *row = NULL;
    const double *vals;
    const unsigned char *empty;
    const int *col = ri->col;
    gis_input *in = &rec->in;
    int k;
    int got;
    if (ri->sd) {
        return strapdown_record(ri, rec, offset, err, errlen);
    }
    got = next_timed_row(ri, &row, &in->t, &rec->t_rel, err, errlen);
    if (got <= 0) {
        return got;
    }
    vals = row->v;
    empty = row->empty;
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


/* --gnss: the solution and the offset from its times to the IMU file's time base. */
static int open_gnss(stream_source *c, const char *in_path, const char *gnss_path,
                     const gnss_format *gfmt, double max_sdu, char *err, size_t errlen)
{
    long long offset_sec = 0;
    if (gnss_load(gnss_path, gfmt, &c->sol, err, errlen) != 0) {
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
            snprintf(err, errlen, "%s: %s; the GNSS solution %s is in GPST, so the IMU "
                     "file needs a header comment '# time=gps-week-seconds week=NNNN' or "
                     "'# time=gps-seconds' (since 1980-01-06 00:00:00 GPST)", in_path,
                    tb[0] == '\0' ? "no time base is given"
                    : strcmp(tb, "gps-week-seconds") == 0 ? "time=gps-week-seconds without a valid week="
                    : "unknown time base", gnss_path);
            return -1;
        }
    }
    gnss_feed_init(&c->feed, &c->sol, offset_sec, 0, max_sdu);
    c->feed_on = 1;
    {
        /* refused at once when the two files do not overlap (a wrong week=, another
         * flight's solution), rather than after a whole line without GNSS */
        long long a_sec, b_sec;
        double a_frac, b_frac;
        char why[900];
        if (csv_time_span(&c->rd, c->col[C_T], &a_sec, &a_frac, &b_sec, &b_frac) == 0 &&
            gnss_feed_check_span(&c->feed, a_sec, a_frac, b_sec, b_frac, why, sizeof why) != 0) {
            snprintf(err, errlen, "%s and %s: %s", in_path, gnss_path, why);
            return -1;
        }
    }
    c->ri.gnss = &c->feed;
    return 0;
}

/* The stream (or IMU log), its columns, the GNSS solution and the reader thread. */
int stream_open(stream_source *c, const char *in_path, long kfgins_week, const char *gnss_path,
                const gnss_format *gfmt, double max_sdu, char *err, size_t errlen)
{
    int i;
    memset(c, 0, sizeof *c);
    if ((kfgins_week >= 0 ? csv_open_kfgins(&c->rd, in_path, kfgins_week, err, errlen)
                          : csv_open(&c->rd, in_path, err, errlen)) != 0) {
        csv_close(&c->rd);
        return -1;
    }
    c->rd_open = 1;
    if (c->rd.format[0] && strcmp(c->rd.format, "gis-stream/1") != 0 &&
        strcmp(c->rd.format, "gis-imu/1") != 0) {
        snprintf(err, errlen, "%s: format is '%s', expected gis-stream/1 (a platform stream or "
                 "IMU log) or gis-imu/1 (a strapdown IMU log)", in_path, c->rd.format);
        return -1;
    }
    if (strapdown_feed_detect(&c->rd)) {
        if (!gnss_path) {
            snprintf(err, errlen, "%s is a strapdown IMU log (gis-imu/1): it needs a GNSS "
                     "solution, --gnss SOLUTION, to turn its level frame", in_path);
            return -1;
        }
        if (strapdown_feed_open(&c->sd, &c->rd, in_path, err, errlen) != 0) {
            return -1;
        }
        c->ri.sd = &c->sd;
    }
    for (i = 0; i < C_COUNT; ++i) {
        c->col[i] = csv_column(&c->rd, stream_col_names[i]);
        if (i < (c->ri.sd ? 1 : gnss_path ? N_REQUIRED_IMU : N_REQUIRED) && c->col[i] < 0) {
            snprintf(err, errlen, "%s:%ld: header lacks the required column '%s'", in_path,
                     c->rd.line, stream_col_names[i]);
            return -1;
        }
        if (gnss_path && i >= C_R && i <= C_LAT && c->col[i] >= 0) {
            snprintf(err, errlen, "%s:%ld: the stream has the GNSS column '%s' and --gnss gives "
                     "a solution: use one GNSS source", in_path, c->rd.line, stream_col_names[i]);
            return -1;
        }
    }
    c->rd.time_col = c->col[C_T];
    c->ri.col = c->col;
    c->ri.path = in_path;
    c->ri.t_prev = -INFINITY;
    c->ri.week_seconds = strcmp(c->rd.time_base, "gps-week-seconds") == 0;
    if (gnss_path && open_gnss(c, in_path, gnss_path, gfmt, max_sdu, err, errlen) != 0) {
        return -1;
    }
    c->pf = csv_prefetch_start(&c->rd, c->col[C_T]);
    c->ri.pf = c->pf;
    if (!c->pf) {
        snprintf(err, errlen, "cannot start the reader thread");
        return -1;
    }
    return 0;
}

int stream_antenna_pass(stream_source *s, const char *in_path, long kfgins_week,
                        const char *gnss_path, const gnss_format *gfmt, double max_sdu,
                        char *err, size_t errlen)
{
    stream_source *pre;
    epoch_record rec;
    long offset = 0, records = 0;
    const int is_tty = isatty(STDERR_FILENO);
    int got, rc = -1;
    if (!s->ri.sd || !s->feed_on || !strapdown_feed_has_lever(&s->sd)) {
        return 0;
    }
    pre = malloc(sizeof *pre);
    s->antenna = calloc(s->sol.n > 0 ? s->sol.n : 1, sizeof *s->antenna);
    if (!pre || !s->antenna) {
        free(pre);
        snprintf(err, errlen, "out of memory for the antenna's offsets at %zu fixes", s->sol.n);
        return -1;
    }
    if (stream_open(pre, in_path, kfgins_week, gnss_path, gfmt, max_sdu, err, errlen) != 0) {
        stream_close(pre);
        free(pre);
        return -1;
    }
    pre->sd = s->sd; /* s's configuration, before its first row */
    strapdown_feed_record_antenna(&pre->sd, s->antenna);
    memset(&rec, 0, sizeof rec);
    while ((got = stream_read_record(&pre->ri, &rec, &offset, err, errlen)) > 0) {
        if (is_tty && (++records & 0xFFFF) == 0 && pre->rd.size_bytes > 0) {
            fprintf(stderr, "\rgis run: the antenna's lever arm, %5.1f %%",
                    100.0 * (double)offset / (double)pre->rd.size_bytes);
        }
    }
    if (is_tty && records > 0xFFFF) {
        fprintf(stderr, "\r%60s\r", "");
    }
    if (strapdown_feed_antenna_finish(&pre->sd, &pre->feed) != 0 && got == 0) {
        rc = 0; /* no aligned epoch: the line itself gives none, and its run says why */
    } else if (got == 0) {
        gnss_feed_set_antenna(&s->feed, (const double (*)[3])s->antenna);
        s->sd.fixes_at_imu = 1;
        rc = 0;
    }
    stream_close(pre);
    free(pre);
    return rc;
}

void stream_stop_reader(stream_source *c)
{
    csv_prefetch_stop(c->pf);
    c->pf = NULL;
    c->ri.pf = NULL;
}

void stream_close(stream_source *c)
{
    stream_stop_reader(c);
    if (c->feed_on) {
        gnss_feed_free(&c->feed);
        c->feed_on = 0;
    }
    gnss_free(&c->sol);
    free(c->antenna);
    c->antenna = NULL;
    if (c->rd_open) {
        csv_close(&c->rd);
        c->rd_open = 0;
    }
}
