#define _POSIX_C_SOURCE 200809L
#include "smoother.h"


#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bias_drift.h"
#include "line_pass.h"

#define NA_MAX GIS_NX

int rts_open(rts_store *rs, const char *near_path, const gis_config *cfg, char *err,
             size_t errlen)
{
    int fd;
    unsigned char active[GIS_NX];
    int i;
    memset(rs, 0, sizeof *rs);
    if (gis_filter_active_states(cfg, active) != GIS_OK) {
        snprintf(err, errlen, "smoother: the configuration names no known scheme");
        return -1;
    }
    for (i = 0; i < GIS_NX; ++i) {
        if (active[i]) {
            rs->idx[rs->na++] = i;
        }
    }
    rs->rec_doubles = (size_t)(2 + 2 * rs->na + rs->na * rs->na + rs->na * (rs->na + 1));
    snprintf(rs->path, sizeof rs->path, "%s.rts.XXXXXX", near_path);
    fd = mkstemp(rs->path);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create the smoother's checkpoint file: %s", rs->path,
                 strerror(errno));
        return -1;
    }
    rs->fp = fdopen(fd, "w+b");
    if (!rs->fp) {
        close(fd);
        unlink(rs->path);
        snprintf(err, errlen, "%s: %s", rs->path, strerror(errno));
        return -1;
    }
    unlink(rs->path); /* removed whatever happens; the open handle keeps it */
    return 0;
}

/* The record of one epoch just stepped, as the backward step reads it (smoother.h). */
static void record(const rts_store *rs, const gis_filter *f, int ok, int segment_start,
                   double t, double *rec)
{
    size_t k = 0;
    int i;
    int j;
    memset(rec, 0, rs->rec_doubles * sizeof(double));
    rec[k++] = ok ? (segment_start ? 2.0 : 1.0) : 0.0;
    rec[k++] = t;
    if (ok) {
        const int n = rs->na;
        gis_filter_model fm;
        gis_filter_state st;
        gis_filter_last_model(f, &fm);
        gis_filter_get_state(f, &st);
        for (i = 0; i < n; ++i) {
            rec[k++] = st.x[rs->idx[i]];
        }
        for (i = 0; i < n; ++i) {
            rec[k++] = rs->idx[i] < 6 ? fm.correction[rs->idx[i]] : 0.0;
        }
        for (i = 0; i < n; ++i) {
            for (j = i; j < n; ++j) {
                rec[k++] = st.p.m[rs->idx[i]][rs->idx[j]];
            }
        }
        for (i = 0; i < n; ++i) {
            for (j = 0; j < n; ++j) {
                rec[k++] = fm.phi.m[rs->idx[i]][rs->idx[j]];
            }
        }
        for (i = 0; i < n; ++i) {
            for (j = i; j < n; ++j) {
                rec[k++] = fm.q.m[rs->idx[i]][rs->idx[j]];
            }
        }
    }
}

int rts_before_epoch(rts_store *rs, const gis_filter *filter)
{
    if (rs->n_records % RTS_SEGMENT == 0) {
        if (fwrite(filter, sizeof *filter, 1, rs->fp) != 1) {
            return -1;
        }
        rs->n_checkpoints += 1;
    }
    rs->n_records += 1;
    return 0;
}

typedef struct {
    double flag;
    double t; /* s, the epoch */
    double x[NA_MAX], c[NA_MAX];
    double p[NA_MAX][NA_MAX], phi[NA_MAX][NA_MAX], q[NA_MAX][NA_MAX];
} rec_view;

static void unpack(const rts_store *rs, const double *r, rec_view *v)
{
    const int n = rs->na;
    size_t k = 0;
    int i;
    int j;
    v->flag = r[k++];
    v->t = r[k++];
    for (i = 0; i < n; ++i) {
        v->x[i] = r[k++];
    }
    for (i = 0; i < n; ++i) {
        v->c[i] = r[k++];
    }
    for (i = 0; i < n; ++i) {
        for (j = i; j < n; ++j) {
            v->p[i][j] = v->p[j][i] = r[k++];
        }
    }
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            v->phi[i][j] = r[k++];
        }
    }
    for (i = 0; i < n; ++i) {
        for (j = i; j < n; ++j) {
            v->q[i][j] = v->q[j][i] = r[k++];
        }
    }
}

/* Solve A X = B for symmetric positive definite A (n×n), B n×n, by Cholesky. */
static int spd_solve(int n, double a[NA_MAX][NA_MAX], double b[NA_MAX][NA_MAX])
{
    double l[NA_MAX][NA_MAX];
    int i, j, k, c;
    for (i = 0; i < n; ++i) {
        for (j = 0; j <= i; ++j) {
            double s = a[i][j];
            for (k = 0; k < j; ++k) {
                s -= l[i][k] * l[j][k];
            }
            if (i == j) {
                if (!(s > 0.0)) {
                    return -1;
                }
                l[i][i] = sqrt(s);
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    for (c = 0; c < n; ++c) {
        for (i = 0; i < n; ++i) {
            double s = b[i][c];
            for (k = 0; k < i; ++k) {
                s -= l[i][k] * b[k][c];
            }
            b[i][c] = s / l[i][i];
        }
        for (i = n - 1; i >= 0; --i) {
            double s = b[i][c];
            for (k = i + 1; k < n; ++k) {
                s -= l[k][i] * b[k][c];
            }
            b[i][c] = s / l[i][i];
        }
    }
    return 0;
}

/* One backward step of the fixed-interval smoother (Rauch–Tung–Striebel), in place: from
 * the smoothed state xs, ps at the next valid epoch (record next) to this epoch (record
 * cur). C = P_f Φᵀ P_p⁻¹; the closed-loop correction of the next epoch is added back so
 * that the difference is taken in one frame. -1 when P_p is not positive definite. */
static int rts_step(int n, const rec_view *cur, const rec_view *nextp, double xs[NA_MAX],
                    double ps[NA_MAX][NA_MAX])
{
    const rec_view *const nx = nextp;
    int i, j, k;
    double fp[NA_MAX][NA_MAX];   /* Φ P_f */
    double pp[NA_MAX][NA_MAX];   /* P_p = Φ P_f Φᵀ + Q */
    double ct[NA_MAX][NA_MAX];   /* Cᵀ = P_p⁻¹ Φ P_f */
    double d[NA_MAX];
    double dp[NA_MAX][NA_MAX];
    double t1[NA_MAX][NA_MAX];
    double xn[NA_MAX];
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            double s = 0.0;
            for (k = 0; k < n; ++k) {
                s += nx->phi[i][k] * cur->p[k][j];
            }
            fp[i][j] = s;
        }
    }
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            double s = nx->q[i][j];
            for (k = 0; k < n; ++k) {
                s += fp[i][k] * nx->phi[j][k];
            }
            pp[i][j] = s;
            ct[i][j] = fp[i][j];
        }
    }
    for (i = 0; i < n; ++i) {
        for (j = 0; j < i; ++j) {
            const double m = 0.5 * (pp[i][j] + pp[j][i]);
            pp[i][j] = pp[j][i] = m;
        }
    }
    {
        double ppc[NA_MAX][NA_MAX];
        memcpy(ppc, pp, sizeof pp);
        if (spd_solve(n, ppc, ct) != 0) {
            return -1;
        }
    }
    /* innovation of the backward pass in the pre-reset frame of k+1 */
    for (i = 0; i < n; ++i) {
        double s = 0.0;
        for (k = 0; k < n; ++k) {
            s += nx->phi[i][k] * cur->x[k];
        }
        d[i] = xs[i] + nx->c[i] - s;
    }
    for (i = 0; i < n; ++i) {
        double s = cur->x[i];
        for (k = 0; k < n; ++k) {
            s += ct[k][i] * d[k];
        }
        xn[i] = s;
    }
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            dp[i][j] = ps[i][j] - pp[i][j];
        }
    }
    for (i = 0; i < n; ++i) { /* t1 = C dp */
        for (j = 0; j < n; ++j) {
            double s = 0.0;
            for (k = 0; k < n; ++k) {
                s += ct[k][i] * dp[k][j];
            }
            t1[i][j] = s;
        }
    }
    for (i = 0; i < n; ++i) { /* P_s = P_f + t1 Cᵀ */
        for (j = 0; j < n; ++j) {
            double s = cur->p[i][j];
            for (k = 0; k < n; ++k) {
                s += t1[i][k] * ct[k][j];
            }
            ps[i][j] = s;
        }
    }
    for (i = 0; i < n; ++i) {
        xs[i] = xn[i];
        for (j = 0; j < i; ++j) {
            const double m = 0.5 * (ps[i][j] + ps[j][i]);
            ps[i][j] = ps[j][i] = m;
        }
    }
    return 0;
}

/* Segment seg again from its checkpoint: the same steps as the final pass (the same
 * filter code, configuration, inputs and row policy), so the same records bit for bit,
 * into buf. */
static int rerun_segment(const rts_store *rs, long seg, long count, FILE *replay,
                         const gis_config *cfg, gis_filter *f, double *buf)
{
    long r;
    if (fseek(rs->fp, seg * (long)sizeof *f, SEEK_SET) != 0 || fread(f, sizeof *f, 1, rs->fp) != 1 ||
        replay_seek(replay, seg * RTS_SEGMENT) != 0) {
        return -1;
    }
    for (r = 0; r < count; ++r) {
        epoch_record rec;
        gis_output out;
        epoch_events ev;
        gis_status st;
        if (replay_read(replay, &rec) != 0) {
            return -1;
        }
        st = line_step(f, NULL, cfg, &rec.in, &out, NULL, &ev);
        record(rs, f, st == GIS_OK, st == GIS_OK && (out.flags & GIS_FLAG_INIT), rec.t_rel,
               buf + (size_t)r * rs->rec_doubles);
    }
    return 0;
}

/* The first and the last epoch of the replay (s): the line's span. 0, or −1 unreadable. */
static int line_span(const rts_store *rs, FILE *replay, double *t_first, double *t_last)
{
    epoch_record a, b;
    if (replay_seek(replay, 0L) != 0 || replay_read(replay, &a) != 0 ||
        replay_seek(replay, rs->n_records - 1) != 0 || replay_read(replay, &b) != 0) {
        return -1;
    }
    *t_first = a.t_rel;
    *t_last = b.t_rel;
    return 0;
}

/* Every failing exit of rts_backward frees the same three buffers (its message is in err). */
static int backward_fail(double *buf, double *res, gis_filter *f)
{
    free(buf);
    free(res);
    free(f);
    return -1;
}

int rts_backward(rts_store *rs, FILE *replay, const gis_config *cfg, FILE *out, char *err,
                 size_t errlen)
{
    const int n = rs->na;
    double *buf = malloc((size_t)RTS_SEGMENT * rs->rec_doubles * sizeof(double));
    double *res = malloc((size_t)RTS_SEGMENT * RTS_VALUES * sizeof(double));
    gis_filter *f = malloc(sizeof *f);
    int g3 = -1;
    int f3 = -1;
    rec_view next;      /* record k+1 (valid) */
    int have_next = 0;
    double xs[NA_MAX];  /* smoothed state at the next valid epoch */
    double ps[NA_MAX][NA_MAX];
    long seg;
    int i, j;
    double t_first = 0.0, t_last = 0.0; /* s, the line's span, for the bias's wander */
    if (!buf || !res || !f) {
        snprintf(err, errlen, "out of memory");
        return backward_fail(buf, res, f);
    }
    for (i = 0; i < n; ++i) {
        if (rs->idx[i] == GIS_G3) {
            g3 = i;
        }
        if (rs->idx[i] == GIS_F3) {
            f3 = i;
        }
    }
    if (g3 < 0 || f3 < 0) {
        snprintf(err, errlen, "smoother: g3 or f3 inactive");
        return backward_fail(buf, res, f);
    }
    if (fflush(rs->fp) != 0) {
        snprintf(err, errlen, "smoother checkpoint file: write failed");
        return backward_fail(buf, res, f);
    }
    if (rs->n_records > 0 && line_span(rs, replay, &t_first, &t_last) != 0) {
        snprintf(err, errlen, "smoother: the replay's first or last epoch cannot be read");
        return backward_fail(buf, res, f);
    }
    for (seg = rs->n_checkpoints - 1; seg >= 0; --seg) {
        const long block_start = seg * RTS_SEGMENT;
        const long left = rs->n_records - block_start;
        const long count = left > RTS_SEGMENT ? RTS_SEGMENT : left;
        long r;
        if (rerun_segment(rs, seg, count, replay, cfg, f, buf) != 0) {
            snprintf(err, errlen, "smoother: re-reading segment %ld (checkpoint or replay) failed",
                     seg + 1);
            return backward_fail(buf, res, f);
        }
        for (r = count - 1; r >= 0; --r) {
            rec_view cur;
            unpack(rs, buf + (size_t)r * rs->rec_doubles, &cur);
            double *v = res + RTS_VALUES * r;
            if (cur.flag == 0.0) {
                v[0] = v[1] = v[2] = NAN; /* filled from the previous epoch in the merge */
                continue;
            }
            if (!have_next) {
                for (i = 0; i < n; ++i) {
                    xs[i] = cur.x[i];
                    for (j = 0; j < n; ++j) {
                        ps[i][j] = cur.p[i][j];
                    }
                }
            } else if (rts_step(n, &cur, &next, xs, ps) != 0) {
                snprintf(err, errlen,
                         "smoother: predicted covariance not positive definite at epoch %ld",
                         block_start + r + 1);
                return backward_fail(buf, res, f);
            }
            v[0] = xs[g3];
            v[1] = sqrt(ps[g3][g3] > 0.0 ? ps[g3][g3] : 0.0);
            {
                /* f3's variance is positive (f3_sigma0 > 0, the filter's updates keep it
                 * so); the difference of two near variances clamped at 0 as σ is */
                const double tied = ps[g3][g3] - ps[g3][f3] * ps[g3][f3] / ps[f3][f3];
                v[2] = sqrt((tied > 0.0 ? tied : 0.0) +
                            bias_drift_about_mean_var(rs->drift_sigma, rs->drift_tau_s, cur.t,
                                                      t_first, t_last));
            }
            /* a segment start has no predecessor in this segment */
            have_next = cur.flag != 2.0;
            next = cur;
        }
        if (fseek(out, (long)(block_start * RTS_VALUES * (long)sizeof(double)), SEEK_SET) != 0 ||
            fwrite(res, RTS_VALUES * sizeof(double), (size_t)count, out) != (size_t)count) {
            snprintf(err, errlen, "smoother output: write failed");
            return backward_fail(buf, res, f);
        }
    }
    free(buf);
    free(res);
    free(f);
    return 0;
}

void rts_close(rts_store *rs)
{
    if (rs->fp) {
        fclose(rs->fp);
        rs->fp = NULL;
    }
}
