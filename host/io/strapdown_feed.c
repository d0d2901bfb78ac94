#include "strapdown_feed.h"

#include "geodesy.h"
#include "quat.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static const char *const inc_names[SD_NCOL] = {"dthx", "dthy", "dthz", "dvx", "dvy", "dvz"};
static const char *const rate_names[SD_NCOL] = {"wx", "wy", "wz", "ax", "ay", "az"};

int strapdown_feed_detect(const csv_reader *rd)
{
    return strcmp(rd->format, "gis-imu/1") == 0 || csv_column(rd, "dthx") >= 0 ||
           csv_column(rd, "wx") >= 0;
}

int strapdown_feed_open(strapdown_feed *sf, const csv_reader *rd, const char *path, char *err,
                        size_t errlen)
{
    const gis_strapdown_config cfg = gis_strapdown_default_config();
    char text[512];
    int i;
    memset(sf, 0, sizeof *sf);
    sf->path = path;
    sf->rates = csv_column(rd, "dthx") < 0 && csv_column(rd, "wx") >= 0;
    for (i = 0; i < SD_NCOL; ++i) {
        const char *name = sf->rates ? rate_names[i] : inc_names[i];
        sf->col[i] = csv_column(rd, name);
        if (sf->col[i] < 0) {
            snprintf(err, errlen, "%s:%ld: a gis-imu/1 log needs the columns t, dthx, dthy, dthz, "
                     "dvx, dvy, dvz (increments: rad, m/s) or t, wx, wy, wz, ax, ay, az (rates: "
                     "rad/s, m/s^2); the column '%s' is missing", path, rd->line, name);
            return -1;
        }
    }
    if (!csv_meta(rd, "axes", text, sizeof text)) {
        snprintf(err, errlen, "%s: a gis-imu/1 log must say its body axes in a header line "
                 "'# axes=frd' (x forward, y right, z down) or '# axes=flu' (x forward, y "
                 "left, z up)", path);
        return -1;
    }
    if (strcmp(text, "frd") != 0 && strcmp(text, "flu") != 0) {
        snprintf(err, errlen, "%s: axes=%s: expected frd (x forward, y right, z down) or flu "
                 "(x forward, y left, z up)", path, text);
        return -1;
    }
    sf->flu = strcmp(text, "flu") == 0;
    if (csv_meta(rd, "lever_arm", text, sizeof text)) {
        double lever[3];
        if (strapdown_parse_lever(text, lever) != 0) {
            snprintf(err, errlen, "%s: lever_arm=%s: expected three numbers x,y,z (m, body "
                     "axes, IMU to antenna), each within 100 m", path, text);
            return -1;
        }
        strapdown_feed_set_lever(sf, lever);
    }
    if (gis_strapdown_init(&sf->fe, &cfg) != GIS_OK) {
        snprintf(err, errlen, "the strapdown front end's default configuration is refused");
        return -1;
    }
    return 0;
}

static double vec_norm(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* rad: the angle between the specific force's directions at the start and the end of the
 * check window, in body axes. */
static double measured_turn(const strapdown_feed *sf)
{
    const double *a = sf->check_f_first;
    const double *b = sf->check_f_last;
    const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                         a[0] * b[1] - a[1] * b[0]};
    return atan2(vec_norm(c), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/* A gyro log in degrees turns the body 57 times more than the accelerometers see: the
 * specific force, fixed in a level frame to within the aircraft's accelerations, turns in
 * body axes by the body's tilt change (the component of the gyros' turn across it). With
 * the window's summed Δθ (a small turn: the window is one second), the gyros' tilt change
 * is |Δθ × f|/|f|; refused when it exceeds 0.05 rad (3°) and the specific force turned by
 * less than a fifth of it. A rad log in a 1 s roll-in of a coordinated turn (f stays on the
 * body's z) could mimic this; logs that start in a turn are refused with this message and
 * must be cut to start in level flight. */
static int gyro_turn_disowned(const strapdown_feed *sf)
{
    const double *th = sf->check_dth_sum;
    const double *f = sf->check_f_first;
    const double c[3] = {th[1] * f[2] - th[2] * f[1], th[2] * f[0] - th[0] * f[2],
                         th[0] * f[1] - th[1] * f[0]};
    const double fn = vec_norm(f);
    const double tilt = fn > 0.0 ? vec_norm(c) / fn : 0.0;
    return tilt > 0.05 && measured_turn(sf) < 0.2 * tilt;
}

/* At rest (the specific force turns by less than 1e-4 rad in the window) a gyro log in
 * degrees reads the Earth's rate times 57.3: 4.18e-3 rad/s, refused within ±30% (a tactical
 * gyro's noise over 1 s is 3e-5 rad/s). */
static int earth_rate_in_degrees(const strapdown_feed *sf)
{
    const double earth_deg = GEO_WGS84_OMEGA * GEO_DEG_PER_RAD;
    const double w = vec_norm(sf->check_dth_sum) / sf->check_t;
    return measured_turn(sf) < 1e-4 && fabs(w - earth_deg) < 0.3 * earth_deg;
}

int strapdown_parse_lever(const char *text, double lever[3])
{
    const char *end = text;
    int i;
    for (i = 0; i < 3; ++i) {
        char *next;
        lever[i] = strtod(end, &next);
        if (next == end || !isfinite(lever[i]) || fabs(lever[i]) > 100.0) {
            return -1;
        }
        end = next;
        while (*end == ' ' || *end == ',' || *end == '\t') {
            ++end;
        }
    }
    return *end == '\0' || *end == '\n' || *end == '\r' || *end == ';' ? 0 : -1;
}

int strapdown_feed_set_heading_aid(strapdown_feed *sf, double window_s, double vel_sigma,
                                   double fit_s2)
{
    gis_strapdown_config cfg = sf->fe.cfg;
    cfg.aid_fit_s2 = (gis_real)fit_s2;
    if (!isnan(window_s)) {
        cfg.aid_window_s = (gis_real)window_s;
    }
    if (vel_sigma > 0.0) {
        cfg.aid_vel_sigma = (gis_real)vel_sigma;
    }
    return gis_strapdown_init(&sf->fe, &cfg) == GIS_OK ? 0 : -1;
}

void strapdown_feed_set_lever(strapdown_feed *sf, const double lever[3])
{
    sf->lever[0] = lever[0];
    sf->lever[1] = sf->flu ? -lever[1] : lever[1];
    sf->lever[2] = sf->flu ? -lever[2] : lever[2];
}

int strapdown_feed_has_lever(const strapdown_feed *sf)
{
    return sf->lever[0] != 0.0 || sf->lever[1] != 0.0 || sf->lever[2] != 0.0;
}

void strapdown_feed_record_antenna(strapdown_feed *sf, double (*ant)[3])
{
    sf->ant = ant;
    sf->ant_next = 0;
    sf->ant_have_prev = 0;
    sf->ant_q[0] = 1.0;
    sf->ant_q[1] = sf->ant_q[2] = sf->ant_q[3] = 0.0;
    sf->ant_pend = NULL;
    sf->ant_pend_cap = 0;
}

/* The antenna's ECEF offset at fix j from the lever arm lp (m, E N U there). */
static void antenna_at_fix(strapdown_feed *sf, const gnss_feed *gnss, size_t j,
                           const double lp[3])
{
    geo_enu_to_ecef(gnss->lat_gc[j], gnss->sol->fix[j].lon, lp, sf->ant[j]);
}

/* The first aligned epoch, attitude q_e (body→platform): the fixes of the alignment window
 * with q_e ⊗ ant_q⁻¹ ⊗ ant_q(fix), the body's attitude there in the platform's axes at the
 * window's end. */
static void antenna_window(strapdown_feed *sf, const gnss_feed *gnss, const double q_e[4])
{
    const double back[4] = {sf->ant_q[0], -sf->ant_q[1], -sf->ant_q[2], -sf->ant_q[3]};
    double q_eb[4];
    size_t j;
    quat_mul(q_e, back, q_eb);
    for (j = 0; j < sf->ant_next; ++j) {
        double q_j[4], lp[3];
        quat_mul(q_eb, sf->ant_pend[j], q_j);
        quat_rotate(q_j, sf->lever, lp);
        antenna_at_fix(sf, gnss, j, lp);
    }
}

/* The fixes up to the epoch at t (s) given out just now, with the lever arm at the epochs on
 * either side of each (the one before and this one). */
static void record_antenna(strapdown_feed *sf, const gnss_feed *gnss, double t)
{
    const gis_real lever[3] = {sf->lever[0], sf->lever[1], sf->lever[2]};
    gis_real lpr[3], qr[4];
    double lp[3];
    int k;
    if (gis_strapdown_lever(&sf->fe, lever, lpr) != GIS_OK ||
        gis_strapdown_attitude(&sf->fe, qr) != GIS_OK) {
        return;
    }
    for (k = 0; k < 3; ++k) {
        lp[k] = (double)lpr[k];
    }
    if (!sf->ant_have_prev) {
        const double q_e[4] = {qr[0], qr[1], qr[2], qr[3]};
        antenna_window(sf, gnss, q_e);
    }
    while (sf->ant_next < gnss->sol->n && gnss->t_fix[sf->ant_next] <= t) {
        const double tf = gnss->t_fix[sf->ant_next];
        double at[3];
        double u = 1.0;
        if (sf->ant_have_prev && t > sf->ant_t_prev && tf > sf->ant_t_prev) {
            u = (tf - sf->ant_t_prev) / (t - sf->ant_t_prev);
        }
        for (k = 0; k < 3; ++k) {
            at[k] = sf->ant_have_prev ? sf->ant_prev[k] + u * (lp[k] - sf->ant_prev[k]) : lp[k];
        }
        antenna_at_fix(sf, gnss, sf->ant_next, at);
        sf->ant_next += 1;
    }
    for (k = 0; k < 3; ++k) {
        sf->ant_prev[k] = lp[k];
    }
    sf->ant_t_prev = t;
    sf->ant_have_prev = 1;
}

/* The recording's share of a row (after the front end's step; the epoch of the last row,
 * sf->prev_t, was given out when ready): before the first aligned epoch the fixes up to it
 * keep the body's rotation there (ant_q); then each epoch records the fixes up to it. The
 * row's increment then carries ant_q to its own epoch. 0 ok, −1 out of memory. */
static int antenna_row(strapdown_feed *sf, const gnss_feed *gnss, const gis_imu_increment *inc,
                       int ready)
{
    double dq[4], q[4], n;
    double th[3];
    int k;
    if (!sf->have_prev || !gnss->t_fix) {
        return 0; /* the first row's epoch is the rotation's origin */
    }
    if (ready) {
        record_antenna(sf, gnss, sf->prev_t);
    } else if (!sf->ant_have_prev) {
        while (sf->ant_next < gnss->sol->n && gnss->t_fix[sf->ant_next] <= sf->prev_t) {
            if (sf->ant_next >= sf->ant_pend_cap) {
                const size_t cap = sf->ant_pend_cap ? 2 * sf->ant_pend_cap : 1024;
                double (*grown)[4] = realloc(sf->ant_pend, cap * sizeof *grown);
                if (!grown) {
                    return -1;
                }
                sf->ant_pend = grown;
                sf->ant_pend_cap = cap;
            }
            for (k = 0; k < 4; ++k) {
                sf->ant_pend[sf->ant_next][k] = sf->ant_q[k];
            }
            sf->ant_next += 1;
        }
    }
    for (k = 0; k < 3; ++k) {
        th[k] = (double)inc->dtheta[k];
    }
    quat_from_rotvec(th, dq);
    quat_mul(sf->ant_q, dq, q);
    n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (k = 0; k < 4; ++k) {
        sf->ant_q[k] = q[k] / n;
    }
    return 0;
}

int strapdown_feed_antenna_finish(strapdown_feed *sf, const gnss_feed *gnss)
{
    free(sf->ant_pend);
    sf->ant_pend = NULL;
    sf->ant_pend_cap = 0;
    if (!sf->ant_have_prev) {
        return -1;
    }
    for (; sf->ant_next < gnss->sol->n; sf->ant_next += 1) {
        antenna_at_fix(sf, gnss, sf->ant_next, sf->ant_prev);
    }
    return 0;
}

/* The checks of the first SD_CHECK_S of rows (strapdown_feed.h). 0 ok, −1 with the cause. */
static int unit_checks(const strapdown_feed *sf, char *err, size_t errlen)
{
    const double f[3] = {sf->check_dv[0] / sf->check_t, sf->check_dv[1] / sf->check_t,
                         sf->check_dv[2] / sf->check_t};
    const double fn = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    const double wn = sf->check_dth / sf->check_t;
    const double h = sf->check_t / (double)sf->check_rows;
    const char *what = sf->rates ? "rates" : "increments";
    if (sf->rates && fabs(fn / h - GEO_STD_GRAVITY) < 0.2 * GEO_STD_GRAVITY) {
        snprintf(err, errlen, "%s: the specific force averages %.4g m/s^2 over the first %.1f s, "
                 "g times the sample interval: the columns wx..az hold increments; name them "
                 "dthx, dthy, dthz, dvx, dvy, dvz", sf->path, fn, sf->check_t);
        return -1;
    }
    if (!sf->rates && fabs(fn * h - GEO_STD_GRAVITY) < 0.2 * GEO_STD_GRAVITY) {
        snprintf(err, errlen, "%s: the velocity increments average %.4g m/s per sample over the "
                 "first %.1f s, about g: the columns dthx..dvz hold rates (rad/s, m/s^2); name "
                 "them wx, wy, wz, ax, ay, az", sf->path, fn * h, sf->check_t);
        return -1;
    }
    if (fabs(fn - 1.0) < 0.2) {
        snprintf(err, errlen, "%s: the specific force averages %.4g over the first %.1f s: the "
                 "accelerometer %s are in g, not m/s^2 (or m/s); convert them (1 g = 9.80665 "
                 "m/s^2)", sf->path, fn, sf->check_t, what);
        return -1;
    }
    if (fn < 7.0 || fn > 12.5) {
        snprintf(err, errlen, "%s: the specific force averages %.4g m/s^2 over the first %.1f s, "
                 "far from the 9.8 m/s^2 of an IMU at rest or in level flight: check the units "
                 "of the accelerometer %s (m/s or m/s^2, not g or ft)", sf->path, fn,
                 sf->check_t, what);
        return -1;
    }
    if (f[2] > 0.5 * fn) {
        snprintf(err, errlen, "%s: the specific force points along +z (%.4g of %.4g m/s^2) over "
                 "the first %.1f s: in %s axes it points along -z (up); the file's axes are "
                 "%s, or its z axis has the wrong sign", sf->path, f[2], fn, sf->check_t,
                 sf->flu ? "flu (turned to frd)" : "frd", sf->flu ? "frd (say # axes=frd)" :
                 "flu (say # axes=flu)");
        return -1;
    }
    if (gyro_turn_disowned(sf)) {
        snprintf(err, errlen, "%s: over the first %.1f s the gyros turn the body by %.3g rad, "
                 "yet the specific force turns in body axes by %.3g rad only: the gyro %s are "
                 "in degrees, not radians (1 deg = 0.0174533 rad)", sf->path, sf->check_t,
                 vec_norm(sf->check_dth_sum), measured_turn(sf), what);
        return -1;
    }
    if (earth_rate_in_degrees(sf)) {
        snprintf(err, errlen, "%s: the IMU is at rest over the first %.1f s, and its gyros "
                 "read %.4g rad/s, the Earth's rate (7.292e-5 rad/s) in degrees per second: "
                 "the gyro %s are in degrees, not radians (1 deg = 0.0174533 rad)", sf->path,
                 sf->check_t, vec_norm(sf->check_dth_sum) / sf->check_t, what);
        return -1;
    }
    if (wn > 1.0) {
        snprintf(err, errlen, "%s: the angular rate averages %.4g rad/s over the first %.1f s, "
                 "more than an aircraft or ship turns: the gyro %s are in degrees, not "
                 "radians (1 deg = 0.0174533 rad)", sf->path, wn, sf->check_t, what);
        return -1;
    }
    return 0;
}

int strapdown_feed_row(strapdown_feed *sf, gnss_feed *gnss, const double *vals, double t_rel,
                       gis_time t, long line, gis_input *in, long *out_line, int *ready,
                       char *err, size_t errlen)
{
    double row[SD_NCOL];
    double course;
    gis_imu_increment inc;
    gis_status st;
    int i;
    *ready = 0;
    for (i = 0; i < SD_NCOL; ++i) {
        row[i] = vals[sf->col[i]];
        if (!isfinite(row[i])) {
            snprintf(err, errlen, "%s:%ld: column '%s': not a finite number (a strapdown log "
                     "cannot skip a sample: each increment carries the attitude)", sf->path,
                     line, sf->rates ? rate_names[i] : inc_names[i]);
            return -1;
        }
    }
    if (sf->flu) {
        row[1] = -row[1];
        row[2] = -row[2];
        row[4] = -row[4];
        row[5] = -row[5];
    }
    inc.t = t;
    for (i = 0; i < 3; ++i) {
        if (sf->rates) {
            const double h = sf->have_prev ? t_rel - sf->prev_t : 0.0;
            inc.dtheta[i] = sf->have_prev ? 0.5 * (sf->prev_row[i] + row[i]) * h : 0.0;
            inc.dv[i] = sf->have_prev ? 0.5 * (sf->prev_row[3 + i] + row[3 + i]) * h : 0.0;
        } else {
            inc.dtheta[i] = row[i];
            inc.dv[i] = row[3 + i];
        }
    }
    if (!sf->checked && sf->have_prev) {
        const double h = t_rel - sf->prev_t;
        sf->check_t += h;
        sf->check_rows += 1;
        for (i = 0; i < 3; ++i) {
            const double dv = sf->rates ? row[3 + i] * h : row[3 + i];
            sf->check_dv[i] += dv;
            sf->check_dth_sum[i] += sf->rates ? row[i] * h : row[i];
            if (sf->check_t <= SD_TILT_S) {
                sf->check_f_first[i] += dv;
            }
            if (sf->check_t > SD_CHECK_S - SD_TILT_S) {
                sf->check_f_last[i] += dv;
            }
        }
        sf->check_dth += sqrt(row[0] * row[0] + row[1] * row[1] + row[2] * row[2]) *
                         (sf->rates ? h : 1.0);
        if (sf->check_t >= SD_CHECK_S) {
            if (unit_checks(sf, err, errlen) != 0) {
                return -1;
            }
            sf->checked = 1;
        }
    }
    if (gnss_feed_navigation(gnss, t_rel, sf->nav.p, &sf->nav.r, &sf->nav.lat, &course) == 0) {
        sf->nav.heading = course;
        sf->have_nav = 1;
    }
    if (sf->have_nav) {
        st = gis_strapdown_step(&sf->fe, &inc, &sf->nav, in, ready);
        if (st != GIS_OK) {
            snprintf(err, errlen, "%s:%ld: the strapdown front end refused the sample: %s", sf->path,
                     line, gis_status_name(st));
            return -1;
        }
    }
    if (*ready) {
        const gis_real lever[3] = {sf->lever[0], sf->lever[1], sf->lever[2]};
        gis_real up = 0.0;
        gnss_feed_attach(gnss, sf->prev_t, in);
        if (in->has_gnss && !sf->fixes_at_imu &&
            gis_strapdown_lever_up(&sf->fe, lever, &up) == GIS_OK) {
            in->r -= up; /* the antenna's radius to the IMU's */
        }
        st = gis_strapdown_heading_aid(&sf->fe, in, NULL);
        if (st != GIS_OK) {
            snprintf(err, errlen, "%s:%ld: the strapdown front end's heading aid refused the "
                     "epoch: %s", sf->path, sf->prev_line, gis_status_name(st));
            return -1;
        }
        *out_line = sf->prev_line;
    }
    if (sf->ant && antenna_row(sf, gnss, &inc, *ready) != 0) {
        snprintf(err, errlen, "out of memory for the attitude at the alignment window's fixes");
        return -1;
    }
    for (i = 0; i < SD_NCOL; ++i) {
        sf->prev_row[i] = row[i];
    }
    sf->prev_t = t_rel;
    sf->prev_line = line;
    sf->have_prev = 1;
    return 0;
}

void strapdown_feed_feedback(strapdown_feed *sf, const gis_output *out)
{
    sf->nav.q[0] = out->q[0];
    sf->nav.q[1] = out->q[1];
    sf->nav.has_tilt = 1;
}
