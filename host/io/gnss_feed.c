#include "gnss_feed.h"

#include <math.h>
#include <stdlib.h>

#include "geodesy.h"

void gnss_feed_init(gnss_feed *fd, const gnss_solution *sol, long long offset_sec,
                    long long origin_sec, double max_sdu)
{
    fd->sol = sol;
    fd->offset_sec = offset_sec;
    fd->origin_sec = origin_sec;
    fd->max_sdu = max_sdu;
    fd->default_sigma = GNSS_DEFAULT_SIGMA_M;
    fd->next = 0;
    fd->last_t = -INFINITY;
    fd->t_fix = NULL;
    fd->dg_ref = NULL;
    fd->r_fix = NULL;
    fd->lat_gc = NULL;
    fd->cursor = 0;
    fd->counts.used_fix = fd->counts.used_float = fd->counts.rej_quality = 0;
    fd->counts.rej_sdu = fd->counts.outside = fd->counts.superseded = 0;
}

static double fix_time(const gnss_feed *fd, size_t j)
{
    const gnss_fix *f = &fd->sol->fix[j];
    return (double)(f->sec + fd->offset_sec - fd->origin_sec) + f->frac;
}

static void fix_geocentric(const gnss_fix *f, double *r, double *lat_gc)
{
    double xyz[3];
    geo_geodetic_to_ecef(f->lat, f->lon, f->h, xyz);
    geo_ecef_to_geocentric(xyz, r, lat_gc);
}

int gnss_feed_prepare(gnss_feed *fd, long long origin_sec)
{
    size_t j;
    fd->origin_sec = origin_sec;
    gnss_feed_free(fd);
    fd->t_fix = malloc(fd->sol->n * sizeof *fd->t_fix);
    fd->dg_ref = malloc(fd->sol->n * sizeof *fd->dg_ref);
    fd->r_fix = malloc(fd->sol->n * sizeof *fd->r_fix);
    fd->lat_gc = malloc(fd->sol->n * sizeof *fd->lat_gc);
    if (!fd->t_fix || !fd->dg_ref || !fd->r_fix || !fd->lat_gc) {
        gnss_feed_free(fd);
        return -1;
    }
    for (j = 0; j < fd->sol->n; ++j) {
        const gnss_fix *f = &fd->sol->fix[j];
        fd->t_fix[j] = fix_time(fd, j);
        fix_geocentric(f, &fd->r_fix[j], &fd->lat_gc[j]);
        fd->dg_ref[j] = 1e5 * (geo_normal_gravity_j2(f->lat, f->h) -
                               geo_normal_gravity_ellipsoid(f->lat, f->h));
    }
    fd->cursor = 0;
    return 0;
}

void gnss_feed_free(gnss_feed *fd)
{
    free(fd->t_fix);
    free(fd->dg_ref);
    free(fd->r_fix);
    free(fd->lat_gc);
    fd->t_fix = NULL;
    fd->dg_ref = NULL;
    fd->r_fix = NULL;
    fd->lat_gc = NULL;
}

/* Radial rate (m/s) at fix j: least-squares line through the fixes within ±window. */
static double radial_rate(const gnss_feed *fd, size_t j)
{
    const size_t n = fd->sol->n;
    const double tj = fd->t_fix[j];
    const double rj = fd->r_fix[j];
    double sw = 0.0, st = 0.0, sr = 0.0, stt = 0.0, str = 0.0;
    size_t lo = j;
    size_t i;
    while (lo > 0 && tj - fd->t_fix[lo - 1] <= GNSS_RATE_WINDOW_S) {
        --lo;
    }
    for (i = lo; i < n && fd->t_fix[i] - tj <= GNSS_RATE_WINDOW_S; ++i) {
        const double dt = fd->t_fix[i] - tj;
        const double dr = fd->r_fix[i] - rj;
        sw += 1.0;
        st += dt;
        sr += dr;
        stt += dt * dt;
        str += dt * dr;
    }
    {
        const double den = sw * stt - st * st;
        return den > 0.0 ? (sw * str - st * sr) / den : 0.0;
    }
}

/* σ of a fix by the quality policy (gnss_feed.h); ≤ 0 means rejected, and counts it. */
static double fix_sigma(gnss_feed *fd, const gnss_fix *f)
{
    const double sdu = isnan(f->sdu) ? fd->default_sigma : f->sdu;
    if (f->q >= GNSS_Q_SBAS && f->q <= GNSS_Q_SINGLE) {
        fd->counts.rej_quality += 1;
        return -1.0;
    }
    if (sdu > fd->max_sdu) {
        fd->counts.rej_sdu += 1;
        return -1.0;
    }
    if (f->q == GNSS_Q_FLOAT) {
        const double s = GNSS_FLOAT_FACTOR * sdu;
        fd->counts.used_float += 1;
        return s > GNSS_FLOAT_MIN_M ? s : GNSS_FLOAT_MIN_M;
    }
    fd->counts.used_fix += 1;
    return sdu > GNSS_MIN_SIGMA_M ? sdu : GNSS_MIN_SIGMA_M;
}

void gnss_feed_attach(gnss_feed *fd, double t, gis_input *in)
{
    const size_t n = fd->sol->n;
    size_t chosen = n;
    in->has_gnss = 0;
    /* fixes before the first IMU epoch have no epoch to go to */
    while (fd->next < n && fd->t_fix[fd->next] <= fd->last_t) {
        fd->counts.outside += 1;
        fd->next += 1;
    }
    while (fd->next < n && fd->t_fix[fd->next] <= t) {
        if (chosen < n) {
            fd->counts.superseded += 1;
        }
        chosen = fd->next;
        fd->next += 1;
    }
    fd->last_t = t;
    if (chosen < n) {
        const gnss_fix *f = &fd->sol->fix[chosen];
        const double sigma = fix_sigma(fd, f);
        if (sigma > 0.0) {
            const double rdot = radial_rate(fd, chosen);
            in->has_gnss = 1;
            in->r = fd->r_fix[chosen] + rdot * (t - fd->t_fix[chosen]);
            in->rdot = rdot;
            in->rddot = 0.0;
            in->lat = fd->lat_gc[chosen];
            in->r_sigma = sigma;
        }
    }
}

void gnss_feed_finish(gnss_feed *fd)
{
    fd->counts.outside += (long)(fd->sol->n - fd->next);
    fd->next = fd->sol->n;
}

int gnss_feed_position(gnss_feed *fd, double t, double *lat, double *lon, double *h,
                       double *dg_ref)
{
    const size_t n = fd->sol->n;
    size_t lo;
    double u = 0.0;
    const gnss_fix *a;
    const gnss_fix *b;
    if (n == 0 || !fd->t_fix) {
        return -1;
    }
    while (fd->cursor + 1 < n && fd->t_fix[fd->cursor + 1] <= t) {
        fd->cursor += 1; /* the last fix at or before t (0 when t is before all) */
    }
    lo = fd->cursor;
    a = &fd->sol->fix[lo];
    b = lo + 1 < n ? &fd->sol->fix[lo + 1] : a;
    if (lo + 1 < n && fd->t_fix[lo + 1] > fd->t_fix[lo]) {
        u = (t - fd->t_fix[lo]) / (fd->t_fix[lo + 1] - fd->t_fix[lo]);
        u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    }
    *lat = a->lat + u * (b->lat - a->lat);
    *lon = a->lon + u * (b->lon - a->lon);
    *h = a->h + u * (b->h - a->h);
    *dg_ref = fd->dg_ref[lo] + u * (fd->dg_ref[lo + 1 < n ? lo + 1 : lo] - fd->dg_ref[lo]);
    return 0;
}
