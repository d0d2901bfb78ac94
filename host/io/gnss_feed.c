#include "gnss_feed.h"

#include <math.h>
#include <stdio.h>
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
    fd->x_fix = NULL;
    fd->antenna = NULL;
    fd->imu_geo = NULL;
    fd->cursor = 0;
    fd->nav_cursor = 0;
    fd->vh_cursor = 0;
    fd->imu_first_t = NAN;
    fd->used_first_t = NAN;
    fd->used_last_t = NAN;
    fd->uncovered_s = 0.0;
    fd->counts.used_fix = fd->counts.used_float = fd->counts.rej_quality = 0;
    fd->counts.rej_sdu = fd->counts.outside = fd->counts.superseded = 0;
}

static double fix_time(const gnss_feed *fd, size_t j)
{
    const gnss_fix *f = &fd->sol->fix[j];
    return (double)(f->sec + fd->offset_sec - fd->origin_sec) + f->frac;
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
    fd->x_fix = malloc(fd->sol->n * sizeof *fd->x_fix);
    fd->imu_geo = fd->antenna ? malloc(fd->sol->n * sizeof *fd->imu_geo) : NULL;
    if (!fd->t_fix || !fd->dg_ref || !fd->r_fix || !fd->lat_gc || !fd->x_fix ||
        (fd->antenna && !fd->imu_geo)) {
        gnss_feed_free(fd);
        return -1;
    }
    for (j = 0; j < fd->sol->n; ++j) {
        const gnss_fix *f = &fd->sol->fix[j];
        double lat = f->lat, h = f->h;
        fd->t_fix[j] = fix_time(fd, j);
        geo_geodetic_to_ecef(f->lat, f->lon, f->h, fd->x_fix[j]);
        if (fd->antenna) {
            int k;
            for (k = 0; k < 3; ++k) {
                fd->x_fix[j][k] -= fd->antenna[j][k];
            }
            geo_ecef_to_geodetic(fd->x_fix[j], &fd->imu_geo[j][0], &fd->imu_geo[j][1],
                                 &fd->imu_geo[j][2]);
            lat = fd->imu_geo[j][0];
            h = fd->imu_geo[j][2];
        }
        geo_ecef_to_geocentric(fd->x_fix[j], &fd->r_fix[j], &fd->lat_gc[j]);
        fd->dg_ref[j] = 1e5 * (geo_normal_gravity_j2(lat, h) -
                               geo_normal_gravity_ellipsoid(lat, h));
    }
    fd->cursor = 0;
    fd->nav_cursor = 0;
    fd->vh_cursor = 0;
    return 0;
}

void gnss_feed_free(gnss_feed *fd)
{
    free(fd->t_fix);
    free(fd->dg_ref);
    free(fd->r_fix);
    free(fd->lat_gc);
    free(fd->x_fix);
    free(fd->imu_geo);
    fd->t_fix = NULL;
    fd->dg_ref = NULL;
    fd->r_fix = NULL;
    fd->lat_gc = NULL;
    fd->x_fix = NULL;
    fd->imu_geo = NULL;
}

void gnss_feed_set_antenna(gnss_feed *fd, const double (*antenna)[3])
{
    fd->antenna = antenna;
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

static int navigation_at(gnss_feed *fd, size_t *cursor, double t, int fixed_only, double p[3],
                         double *r, double *lat_gc, double *course);

double gnss_feed_fit_jerk_s2(const gnss_solution *sol)
{
    enum { N_SPACING = 101 };
    double d[N_SPACING];
    double s2 = 0.0, s4 = 0.0, step;
    size_t i, j, m = 0;
    long k;
    for (i = 1; i < sol->n && m < N_SPACING; ++i) {
        const double dt = (double)(sol->fix[i].sec - sol->fix[i - 1].sec) +
                          (sol->fix[i].frac - sol->fix[i - 1].frac);
        if (dt > 0.0) {
            /* insertion into the sorted list of the first intervals */
            for (j = m; j > 0 && d[j - 1] > dt; --j) {
                d[j] = d[j - 1];
            }
            d[j] = dt;
            ++m;
        }
    }
    if (m == 0) {
        return 0.0;
    }
    step = d[m / 2];
    for (k = -(long)(GNSS_RATE_WINDOW_S / step + 1e-9); k <= (long)(GNSS_RATE_WINDOW_S / step + 1e-9); ++k) {
        const double t = (double)k * step;
        s2 += t * t;
        s4 += t * t * t * t;
    }
    return s2 > 0.0 ? s4 / (6.0 * s2) : 0.0;
}

void gnss_feed_attach(gnss_feed *fd, double t, gis_input *in)
{
    const size_t n = fd->sol->n;
    size_t chosen = n;
    in->has_gnss = 0;
    in->has_vh = 0;
    if (isnan(fd->imu_first_t)) {
        /* fixes before the first IMU epoch have no epoch to go to: outside, never applied */
        fd->imu_first_t = t;
        while (fd->next < n && fd->t_fix[fd->next] < t) {
            fd->counts.outside += 1;
            fd->next += 1;
        }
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
            const double tf = fd->t_fix[chosen];
            in->has_gnss = 1;
            in->r = fd->r_fix[chosen] + rdot * (t - tf);
            in->rdot = rdot;
            in->rddot = 0.0;
            in->lat = fd->lat_gc[chosen];
            in->r_sigma = sigma;
            {
                /* the horizontal velocity at t, for the filter's gnss_vh_sigma update */
                double pv[3], rr, lat, course;
                in->has_vh = navigation_at(fd, &fd->vh_cursor, t, 1, pv, &rr, &lat, &course) == 0;
                in->vh[0] = in->has_vh ? pv[0] : 0.0;
                in->vh[1] = in->has_vh ? pv[1] : 0.0;
            }
            if (isnan(fd->used_first_t)) {
                fd->used_first_t = tf;
            } else if (tf - fd->used_last_t > GNSS_COVER_GAP_S) {
                fd->uncovered_s += tf - fd->used_last_t;
            }
            fd->used_last_t = tf;
        }
    }
}

void gnss_feed_finish(gnss_feed *fd)
{
    fd->counts.outside += (long)(fd->sol->n - fd->next);
    fd->next = fd->sol->n;
}

/* A time of the solution's base (GPS seconds for .pos, the IMU base for gis-gnss/1) as
 * text: "GPS week W S s" or "t = S s". */
static void time_text(const gnss_feed *fd, long long sec, double frac, char *out, size_t len)
{
    if (fd->sol->gps_time) {
        const long long week = sec >= 0 ? sec / GEO_GPS_WEEK_S : -1;
        snprintf(out, len, "GPS week %lld %.3f s", week,
                 (double)(sec - week * GEO_GPS_WEEK_S) + frac);
    } else {
        snprintf(out, len, "t = %.3f s", (double)sec + frac);
    }
}

/* "GNSS fixes <first> to <last>; IMU log <first> to <last>", IMU times given in the
 * solution's base (IMU base − offset). */
static void spans_text(const gnss_feed *fd, long long imu_a, double imu_a_frac, long long imu_b,
                       double imu_b_frac, char *msg, size_t len)
{
    char ga[48], gb[48], ia[48], ib[48];
    const gnss_fix *f0 = &fd->sol->fix[0];
    const gnss_fix *f1 = &fd->sol->fix[fd->sol->n - 1];
    time_text(fd, f0->sec, f0->frac, ga, sizeof ga);
    time_text(fd, f1->sec, f1->frac, gb, sizeof gb);
    time_text(fd, imu_a - fd->offset_sec, imu_a_frac, ia, sizeof ia);
    time_text(fd, imu_b - fd->offset_sec, imu_b_frac, ib, sizeof ib);
    snprintf(msg, len, "GNSS fixes from %s to %s; IMU log from %s to %s", ga, gb, ia, ib);
}

int gnss_feed_check_span(const gnss_feed *fd, long long imu_first_sec, double imu_first_frac,
                         long long imu_last_sec, double imu_last_frac, char *msg, size_t len)
{
    const gnss_fix *f0 = &fd->sol->fix[0];
    const gnss_fix *f1 = &fd->sol->fix[fd->sol->n - 1];
    /* in whole seconds first, so that GPS seconds (1.4e9) keep the fraction */
    const double before = (double)(f1->sec - (imu_first_sec - fd->offset_sec)) + f1->frac - imu_first_frac;
    const double after = (double)(f0->sec - (imu_last_sec - fd->offset_sec)) + f0->frac - imu_last_frac;
    char spans[256];
    if (imu_last_sec < imu_first_sec ||
        (imu_last_sec == imu_first_sec && imu_last_frac <= imu_first_frac)) {
        return 0; /* the log's own t goes back: the full read names the line */
    }
    if (before >= 0.0 && after <= 0.0) {
        return 0;
    }
    spans_text(fd, imu_first_sec, imu_first_frac, imu_last_sec, imu_last_frac, spans, sizeof spans);
    snprintf(msg, len, "no fix of the GNSS solution lies within the IMU log's span (%s)%s", spans,
             fd->sol->gps_time ? "; check the week= of the IMU header and that both files are "
                                 "of the same flight" : "");
    return -1;
}

int gnss_feed_verdict(const gnss_feed *fd, char *msg, size_t len)
{
    const gnss_counts *c = &fd->counts;
    const long used = c->used_fix + c->used_float;
    const long inside = (long)fd->sol->n - c->outside;
    const double imu_span = fd->last_t - fd->imu_first_t;
    char spans[256];
    long long a_sec = 0, b_sec = 0;
    double a_frac = 0.0, b_frac = 0.0;
    if (!isnan(fd->imu_first_t)) {
        /* the IMU span back in the IMU base: origin + relative time */
        a_sec = fd->origin_sec + (long long)floor(fd->imu_first_t);
        a_frac = fd->imu_first_t - floor(fd->imu_first_t);
        b_sec = fd->origin_sec + (long long)floor(fd->last_t);
        b_frac = fd->last_t - floor(fd->last_t);
    }
    spans_text(fd, a_sec, a_frac, b_sec, b_frac, spans, sizeof spans);
    if (inside == 0) {
        snprintf(msg, len, "no fix of the GNSS solution lies within the IMU log's span (%s)%s",
                 spans, fd->sol->gps_time ? "; check the week= of the IMU header and that both "
                                            "files are of the same flight" : "");
        return -1;
    }
    if (used == 0) {
        snprintf(msg, len, "no usable GNSS fix: of %zu fixes, %ld are within the IMU span and "
                 "none is usable (%ld rejected for quality Q 3-5: SBAS, DGPS or single point; "
                 "%ld rejected for sdu > %g m; %ld superseded; %ld outside the span). The filter "
                 "needs centimetre heights: a fixed or float RTK/PPK or a PPP solution",
                 fd->sol->n, inside, c->rej_quality, c->rej_sdu, fd->max_sdu, c->superseded,
                 c->outside);
        return -1;
    }
    {
        const double covered = fd->used_last_t - fd->used_first_t - fd->uncovered_s;
        if (imu_span > 0.0 && covered < GNSS_MIN_COVER * imu_span) {
            snprintf(msg, len, "the usable GNSS fixes cover %.1f s of the IMU log's %.1f s "
                     "(less than %.0f %%; gaps over %g s between usable fixes count as "
                     "uncovered): %s", covered, imu_span, 100.0 * GNSS_MIN_COVER,
                     GNSS_COVER_GAP_S, spans);
            return -1;
        }
    }
    if ((double)used < GNSS_WARN_USABLE * (double)inside) {
        snprintf(msg, len, "warning: only %ld of the %ld GNSS fixes within the IMU span are "
                 "usable (%.1f %%)", used, inside, 100.0 * (double)used / (double)inside);
        return 1;
    }
    return 0;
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
    if (fd->imu_geo) {
        const double *ga = fd->imu_geo[lo], *gb = fd->imu_geo[lo + 1 < n ? lo + 1 : lo];
        *lat = ga[0] + u * (gb[0] - ga[0]);
        *lon = ga[1] + u * (gb[1] - ga[1]);
        *h = ga[2] + u * (gb[2] - ga[2]);
    } else {
        *lat = a->lat + u * (b->lat - a->lat);
        *lon = a->lon + u * (b->lon - a->lon);
        *h = a->h + u * (b->h - a->h);
    }
    *dg_ref = fd->dg_ref[lo] + u * (fd->dg_ref[lo + 1 < n ? lo + 1 : lo] - fd->dg_ref[lo]);
    return 0;
}

void gnss_feed_summary(const gnss_feed *fd, int few, char *buf, size_t len)
{
    const gnss_counts *n = &fd->counts;
    snprintf(buf, len,
             "; GNSS %zu fixes: %ld fix/PPP used, %ld float down-weighted, %ld rejected "
             "(Q 3-5), %ld rejected (sdu > %g m), %ld outside the IMU span, %ld superseded%s",
             fd->sol->n, n->used_fix, n->used_float, n->rej_quality, n->rej_sdu, fd->max_sdu,
             n->outside, n->superseded, few ? " (warning: few usable fixes)" : "");
}

/* gnss_feed_navigation over the fixes from *cursor on (each caller keeps its own, since each
 * asks for its own increasing times). */
static int navigation_at(gnss_feed *fd, size_t *cursor, double t, int fixed_only, double p[3],
                         double *r, double *lat_gc, double *course)
{
    const size_t n = fd->sol->n;
    /* sums of dt^j (j = 0..4) and of dt^j x (j = 0..2), dt = t_fix − t */
    double s[5] = {0, 0, 0, 0, 0}, sx[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    double x0[3] = {0, 0, 0}, x[3], v[3], e[3], nn[3], u[3], rr, lat, lon;
    int have_ref = 0;
    size_t i;
    int j, k;
    if (n == 0 || !fd->t_fix) {
        return -1;
    }
    while (*cursor < n && fd->t_fix[*cursor] < t - GNSS_RATE_WINDOW_S) {
        *cursor += 1;
    }
    for (i = *cursor; i < n && fd->t_fix[i] <= t + GNSS_RATE_WINDOW_S; ++i) {
        const gnss_fix *f = &fd->sol->fix[i];
        const double sdu = isnan(f->sdu) ? fd->default_sigma : f->sdu;
        const double dt = fd->t_fix[i] - t;
        const double *xyz = fd->x_fix[i];
        double pw = 1.0;
        if ((f->q >= GNSS_Q_SBAS && f->q <= GNSS_Q_SINGLE) || sdu > fd->max_sdu) {
            continue;
        }
        if (fixed_only && f->q == GNSS_Q_FLOAT) {
            return -1; /* a float solution's offsets would pass for velocity */
        }
        if (!have_ref) {
            /* positions relative to the first, so that the sums keep millimetres */
            for (k = 0; k < 3; ++k) {
                x0[k] = xyz[k];
            }
            have_ref = 1;
        }
        for (j = 0; j < 5; ++j) {
            if (j < 3) {
                for (k = 0; k < 3; ++k) {
                    sx[j][k] += pw * (xyz[k] - x0[k]);
                }
            }
            s[j] += pw;
            pw *= dt;
        }
    }
    if (s[0] >= 4.0) {
        /* x(t + dt) = x + v dt + ½ a dt²: the slope at t is unbiased under a constant
         * acceleration wherever t falls between the fixes (a line's slope is not: in a turn at
         * 3 m/s² it errs by a × the window's asymmetry, 0.3 m/s at 5 Hz). Normal equations by
         * Cramer's rule on the symmetric 3 × 3 moment matrix. */
        const double m00 = s[0], m01 = s[1], m02 = s[2], m11 = s[2], m12 = s[3], m22 = s[4];
        const double c00 = m11 * m22 - m12 * m12, c01 = m02 * m12 - m01 * m22;
        const double c02 = m01 * m12 - m02 * m11;
        const double c11 = m00 * m22 - m02 * m02, c12 = m01 * m02 - m00 * m12;
        const double det = m00 * c00 + m01 * c01 + m02 * c02;
        if (!(det > 0.0)) {
            return -1;
        }
        for (k = 0; k < 3; ++k) {
            x[k] = x0[k] + (c00 * sx[0][k] + c01 * sx[1][k] + c02 * sx[2][k]) / det;
            v[k] = (c01 * sx[0][k] + c11 * sx[1][k] + c12 * sx[2][k]) / det;
        }
    } else {
        /* two or three fixes (a gap's edge): the least-squares line */
        const double den = s[0] * s[2] - s[1] * s[1];
        if (s[0] < 2.0 || !(den > 0.0)) {
            return -1;
        }
        for (k = 0; k < 3; ++k) {
            v[k] = (s[0] * sx[1][k] - s[1] * sx[0][k]) / den;
            x[k] = x0[k] + (sx[0][k] - v[k] * s[1]) / s[0]; /* the line's value at t */
        }
    }
    rr = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    lat = asin(x[2] / rr);
    lon = atan2(x[1], x[0]);
    e[0] = -sin(lon);
    e[1] = cos(lon);
    e[2] = 0.0;
    nn[0] = -sin(lat) * cos(lon);
    nn[1] = -sin(lat) * sin(lon);
    nn[2] = cos(lat);
    for (k = 0; k < 3; ++k) {
        u[k] = x[k] / rr;
    }
    p[0] = e[0] * v[0] + e[1] * v[1] + GEO_WGS84_OMEGA * rr * cos(lat);
    p[1] = nn[0] * v[0] + nn[1] * v[1] + nn[2] * v[2];
    p[2] = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    *r = rr;
    *lat_gc = lat;
    *course = atan2(p[0] - GEO_WGS84_OMEGA * rr * cos(lat), p[1]);
    return 0;
}

int gnss_feed_navigation(gnss_feed *fd, double t, double p[3], double *r, double *lat_gc,
                         double *course)
{
    return navigation_at(fd, &fd->nav_cursor, t, 0, p, r, lat_gc, course);
}
