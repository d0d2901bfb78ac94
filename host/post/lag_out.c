#define _POSIX_C_SOURCE 200809L
#include "lag_out.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

/* One estimate as kept until the merge. */
typedef struct {
    long row;      /* 0-based data row it refers to */
    double g3;     /* m/s² */
    double sigma;  /* m/s² */
    double sigma_tied; /* m/s², given the line's offset (the filter's f3) */
    double age;    /* s, how long after its epoch it was given out */
    double dg_ref; /* mGal, the row's (NaN without --gnss) */
} lag_record;

double lag_default_spacing(double lag_s)
{
    /* gis_lag_init: ceil(lag / spacing) + 1 snapshots at most */
    const double least = lag_s / (double)(GIS_LAG_MAX_SNAPSHOTS - 1);
    return least > 10.0 ? least : 10.0;
}

int lag_track_open(lag_track *lt, double lag_s, double spacing_s, char *err, size_t errlen)
{
    gis_lag_config lc;
    memset(lt, 0, sizeof *lt);
    lc.lag_s = lag_s;
    lc.spacing_s = spacing_s;
    if (gis_lag_init(&lt->lag, &lc) != GIS_OK) {
        snprintf(err, errlen, "--lag %g s with a snapshot every %g s needs %.0f snapshots; the "
                 "flight library holds %d (GIS_LAG_MAX_SNAPSHOTS): give --lag-spacing of at "
                 "least %g s", lag_s, spacing_s, ceil(lag_s / spacing_s) + 1.0,
                 GIS_LAG_MAX_SNAPSHOTS, lag_s / (double)(GIS_LAG_MAX_SNAPSHOTS - 1));
        return -1;
    }
    lt->lag_s = lag_s;
    lt->spacing_s = spacing_s;
    if (!(lt->side = tmpfile())) {
        snprintf(err, errlen, "cannot create a temporary file for the lagged estimates");
        return -1;
    }
    return 0;
}

static int put(lag_track *lt, long row, const gis_lag_estimate *e, double age, double dg_ref,
               char *err, size_t errlen)
{
    const lag_record r = {row, (double)e->g3, (double)e->g3_sigma, (double)e->g3_sigma_tied,
                          age, dg_ref};
    if (fwrite(&r, sizeof r, 1, lt->side) != 1) {
        snprintf(err, errlen, "cannot write the lagged estimates' temporary file");
        return -1;
    }
    return 0;
}

/* The oldest pending snapshot given out as e at age (s). */
static int give(lag_track *lt, const gis_lag_estimate *e, double age, char *err, size_t errlen)
{
    int k;
    if (lt->n_pend == 0) {
        snprintf(err, errlen, "fixed-lag smoother: an estimate without a snapshot (internal)");
        return -1;
    }
    if (put(lt, lt->pend_row[0], e, age, lt->pend_ref[0], err, errlen) != 0) {
        return -1;
    }
    for (k = 1; k < lt->n_pend; ++k) {
        lt->pend_row[k - 1] = lt->pend_row[k];
        lt->pend_ref[k - 1] = lt->pend_ref[k];
    }
    lt->n_pend -= 1;
    return 0;
}

int lag_track_epoch(lag_track *lt, gis_status st, long row, gis_time t, double dg_ref_mgal,
                    const gis_lag_output *lo, char *err, size_t errlen)
{
    if (st == GIS_ERR_NUMERIC) {
        lt->n_pend = 0; /* the library emptied its window */
        return 0;
    }
    if (st != GIS_OK) {
        return 0;
    }
    if (lo->valid) {
        const double age = (double)gis_time_diff(t, lo->est.t);
        if (give(lt, &lo->est, age, err, errlen) != 0) {
            return -1;
        }
        if (lo->closed || age < lt->lag_s - 1e-6) {
            lt->given_early += 1;
        } else {
            lt->given += 1;
        }
    }
    if (lo->window > lt->n_pend) {
        /* a snapshot was taken at this epoch */
        if (lt->n_pend >= GIS_LAG_MAX_SNAPSHOTS) {
            snprintf(err, errlen, "fixed-lag smoother: more snapshots than it holds (internal)");
            return -1;
        }
        lt->pend_row[lt->n_pend] = row;
        lt->pend_ref[lt->n_pend] = dg_ref_mgal;
        lt->n_pend += 1;
    }
    return 0;
}

int lag_track_finish(lag_track *lt, gis_time t_end, char *err, size_t errlen)
{
    const int n = gis_lag_count(&lt->lag);
    int i;
    for (i = 0; i < n; ++i) {
        gis_lag_estimate e;
        if (gis_lag_window(&lt->lag, i, &e) != GIS_OK ||
            give(lt, &e, (double)gis_time_diff(t_end, e.t), err, errlen) != 0) {
            return -1;
        }
        lt->given_early += 1;
    }
    return 0;
}

int lag_merge(out_file *of, lag_track *lt, int with_dg, const char *out_path, char *err,
              size_t errlen)
{
    out_file merged;
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    long row = 0;
    lag_record next;
    int have_next;
    rewind(lt->side);
    have_next = fread(&next, sizeof next, 1, lt->side) == 1;
    if (out_rewrite_begin(of, &merged, out_path, err, errlen) != 0) {
        return -1;
    }
    while ((len = getline(&line, &cap, of->fp)) > 0) {
        double v[7] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN};
        char buf[200];
        int n = 0;
        int k;
        if (have_next && next.row < row) {
            snprintf(err, errlen, "lagged estimates out of row order at row %ld (internal)", row + 1);
            free(line);
            out_abort(&merged);
            return -1;
        }
        if (have_next && next.row == row) {
            v[0] = next.g3;
            v[1] = next.sigma;
            v[2] = next.age;
            v[3] = next.sigma_tied;
            v[4] = next.dg_ref - 1e5 * next.g3;
            v[5] = 1e5 * next.sigma;
            v[6] = 1e5 * next.sigma_tied;
            have_next = fread(&next, sizeof next, 1, lt->side) == 1;
        }
        if (line[len - 1] == '\n') {
            line[--len] = '\0';
        }
        for (k = 0; k < (with_dg ? 7 : 4); ++k) {
            buf[n++] = ',';
            n += out_format_real(buf + n, v[k]);
        }
        buf[n++] = '\n';
        fputs(line, merged.fp);
        fwrite(buf, 1, (size_t)n, merged.fp);
        ++row;
    }
    free(line);
    if (have_next) {
        snprintf(err, errlen, "lagged estimate for row %ld, beyond the %ld rows (internal)",
                 next.row + 1, row);
        out_abort(&merged);
        return -1;
    }
    out_abort(of); /* the forward temporary */
    *of = merged;
    return 0;
}

void lag_track_close(lag_track *lt)
{
    if (lt->side) {
        fclose(lt->side);
        lt->side = NULL;
    }
}
