/* A strapdown IMU log (gis-imu/1) turned into the flight filter's platform inputs by the
 * flight library's front end (gis_strapdown.h; docs/design.md §11), with the GNSS solution
 * as the navigation solution that turns the level frame.
 *
 * gis-imu/1: the time base header of an IMU log (docs/design.md §7a), '# axes=frd' (x
 * forward, y right, z down) or '# axes=flu' (x forward, y left, z up), and the columns
 * either dthx, dthy, dthz (rad), dvx, dvy, dvz (m/s), increments over the interval ending at
 * t, or wx, wy, wz (rad/s), ax, ay, az (m/s²), rates at t (turned into increments by the
 * trapezoid rule); an optional '# lever_arm=x,y,z' (m, the log's body axes, IMU to the GNSS
 * antenna).
 *
 * Before anything else the first second of rows is checked against what an IMU in level
 * flight or at rest must show: a mean specific force of about 9.8 m/s² pointing up, and
 * angular rates far under 1 rad/s; g instead of m/s², degrees instead of radians,
 * rates labelled as increments (or the reverse) and a z axis of the wrong sign are refused
 * with the likely cause named. */
#ifndef GIS_HOST_STRAPDOWN_FEED_H
#define GIS_HOST_STRAPDOWN_FEED_H

#include <stddef.h>

#include "csv_read.h"
#include "gis/gis_strapdown.h"
#include "gnss_feed.h"

/* Seconds of rows the unit and frame checks look at. */
#define SD_CHECK_S 1.0
/* Seconds at each end of that window over which the specific force's direction is taken,
 * to compare its turn with the gyros' (the degrees check). */
#define SD_TILT_S 0.1

enum { SD_DTHX, SD_DTHY, SD_DTHZ, SD_DVX, SD_DVY, SD_DVZ, SD_NCOL };

typedef struct {
    gis_strapdown fe;
    int col[SD_NCOL];     /* columns of the six values */
    int rates;            /* 1: the log holds rates */
    int flu;              /* 1: axes flu (turned into frd here) */
    double lever[3];      /* m, frd */
    double prev_row[SD_NCOL]; /* the last row's values (frd), for the trapezoid of rates */
    double prev_t;        /* s, its relative time */
    long prev_line;       /* its line: the record given out is that epoch's */
    int have_prev;
    gis_strapdown_nav nav;
    int have_nav;
    /* the unit checks over the first SD_CHECK_S */
    double check_dv[3];   /* m/s, Δv summed (frd) */
    double check_dth;     /* rad, |Δθ| summed */
    double check_dth_sum[3]; /* rad, Δθ summed as a vector (frd) */
    double check_f_first[3]; /* m/s, Δv summed over the first SD_TILT_S (frd) */
    double check_f_last[3];  /* m/s, Δv summed over the last SD_TILT_S of the window (frd) */
    double check_t;       /* s, time summed */
    long check_rows;
    int checked;
    const char *path;
    /* the antenna pass (strapdown_feed_record_antenna) */
    double (*ant)[3];     /* m, per fix of the GNSS feed: the antenna's ECEF offset from the
                             IMU; NULL when not recording */
    size_t ant_next;      /* the first fix not yet given its offset */
    double ant_t_prev;    /* s, relative time of the last epoch given out */
    double ant_prev[3];   /* m, the lever arm in platform axes E N U there */
    int ant_have_prev;    /* 1 once an aligned epoch was given out */
    double ant_q[4];      /* the body's rotation from its axes at the last row's epoch to
                             those at the first row (the gyros' increments, host-integrated):
                             carries the attitude back over the alignment window */
    double (*ant_pend)[4]; /* ant_q at each fix before the first aligned epoch */
    size_t ant_pend_cap;  /* rows allocated in ant_pend */
    int fixes_at_imu;     /* 1: the feed's fixes are the IMU's (gnss_feed_set_antenna), so
                             the radius takes no lever arm at the epoch */
} strapdown_feed;

/* Recognise a strapdown log by its format line or its columns; 1 it is one, 0 not. */
int strapdown_feed_detect(const csv_reader *rd);

/* Columns, axes, lever arm and the front end's configuration. 0 ok; −1 with the message in
 * err (a missing column or an axes value other than frd or flu). */
int strapdown_feed_open(strapdown_feed *sf, const csv_reader *rd, const char *path, char *err,
                        size_t errlen);

/* One row (its values by column, its relative time t_rel and gis_time t, its line) through
 * the front end, with the navigation solution of the GNSS feed at that time. *ready = 1
 * when in holds the platform input of the previous row's epoch (with its GNSS attached and
 * the lever arm applied to r) and *line that row's line. 0 ok; −1 with the message in err
 * (the unit checks, or an increment the front end refuses). */
int strapdown_feed_row(strapdown_feed *sf, gnss_feed *gnss, const double *vals, double t_rel,
                       gis_time t, long line, gis_input *in, long *out_line, int *ready,
                       char *err, size_t errlen);

/* A lever arm's text "x, y, z" (m; commas or blanks between) into lever: 0 ok, −1 when it
 * is not three finite numbers, each within 100 m. */
int strapdown_parse_lever(const char *text, double lever[3]);

/* The lever arm (m, in the log's axes, IMU to antenna), replacing the header's. */
void strapdown_feed_set_lever(strapdown_feed *sf, const double lever[3]);

/* The heading aid's window (s; NAN keeps the front end's default, 0 turns it off), the σ
 * of the GNSS horizontal velocity it compares (m/s; ≤ 0 keeps the default) and that
 * velocity's bias per unit of jerk (s², gnss_feed_fit_jerk_s2), before the first sample.
 * 0 ok; −1 when the front end refuses them. */
int strapdown_feed_set_heading_aid(strapdown_feed *sf, double window_s, double vel_sigma,
                                   double fit_s2);

/* 1 when the lever arm is not zero. */
int strapdown_feed_has_lever(const strapdown_feed *sf);

/* Record, from the first row on, the antenna's ECEF offset from the IMU (m) at each fix of
 * the GNSS feed into ant (one row of three per fix, in the solution's order): the lever arm
 * turned to platform axes with the attitude of the epochs on either side of the fix (linear
 * between them), then to ECEF at the fix (geo_enu_to_ecef). A fix within the alignment
 * window, before any attitude is known, takes the attitude at the window's end carried back
 * to the fix's epoch by the gyros' increments (the platform frame's own turn over the window,
 * 4e-3 rad in 60 s, is neglected: 6 mm on 1.5 m of lever arm at the window's start). */
void strapdown_feed_record_antenna(strapdown_feed *sf, double (*ant)[3]);

/* After the last row: the fixes after the last epoch take its attitude; the recording's
 * memory is released. 0 ok; −1 when no epoch was aligned (no attitude to turn the lever arm
 * with). */
int strapdown_feed_antenna_finish(strapdown_feed *sf, const gnss_feed *gnss);

/* The closed loop: the filter's output levels the platform from the next sample on (its
 * horizontal position q1, q2 is the estimated tilt times r; gis_strapdown_nav). */
void strapdown_feed_feedback(strapdown_feed *sf, const gis_output *out);

#endif
