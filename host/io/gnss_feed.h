/* A GNSS solution fed to the IMU epochs of `gis run IMU.csv --gnss SOLUTION`
 * (docs/design.md §7a).
 *
 * Fix times are converted to the IMU file's time base. Each fix goes to the first IMU
 * epoch at or after it (t_k − t_fix < one IMU interval); its radius is carried to t_k with
 * the radial rate of a least-squares line through the fixes within ±1 s, so GNSS epochs
 * need not coincide with IMU epochs (the carried part is a few mm at most). When two fixes
 * fall before the same IMU epoch the later one is used.
 *
 * Quality policy (every fix is counted in one class of gnss_counts):
 *   - Q = 1 (fix) and Q = 6 (PPP): used, σ = max(sdu, GNSS_MIN_SIGMA_M);
 *   - Q = 2 (float): used down-weighted, σ = max(GNSS_FLOAT_FACTOR · sdu, GNSS_FLOAT_MIN_M);
 *   - Q = 3, 4, 5 (SBAS, DGPS, single point): rejected (metre-level errors);
 *   - sdu above max_sdu (0.5 m by default): rejected;
 *   - no sdu (gis-gnss/1 without sd_h, or RTKLIB's 0): σ = default_sigma. */
#ifndef GIS_HOST_GNSS_FEED_H
#define GIS_HOST_GNSS_FEED_H

#include "gis/gis_filter.h"
#include "gnss_read.h"

#define GNSS_MIN_SIGMA_M 0.005   /* m: no solution is better than this over a survey */
#define GNSS_FLOAT_FACTOR 3.0    /* float sdu is optimistic for its biased ambiguities */
#define GNSS_FLOAT_MIN_M 0.10    /* m */
#define GNSS_MAX_SDU_M 0.5       /* m, default rejection threshold */
#define GNSS_DEFAULT_SIGMA_M 0.03 /* m, σ of a fix that gives none (PPK-typical) */
#define GNSS_RATE_WINDOW_S 1.0   /* s, half-width of the radial-rate fit */
#define GNSS_COVER_GAP_S 10.0    /* s: a longer interval between usable fixes is uncovered */
#define GNSS_MIN_COVER 0.5       /* usable fixes must cover this share of the IMU span */
#define GNSS_WARN_USABLE 0.1     /* below this share of usable fixes within the span: warn */

typedef struct {
    long used_fix;      /* Q 1 or 6, used at full weight */
    long used_float;    /* Q 2, used down-weighted */
    long rej_quality;   /* Q 3-5 */
    long rej_sdu;       /* sdu > max_sdu */
    long outside;       /* before the first or after the last IMU epoch: never applied */
    long superseded;    /* another fix fell before the same IMU epoch */
} gnss_counts;

typedef struct {
    const gnss_solution *sol;
    long long offset_sec; /* s added to a fix time to bring it into the IMU time base */
    long long origin_sec; /* s, the run's time origin (whole seconds of the first IMU t) */
    double max_sdu;       /* m */
    double default_sigma; /* m */
    size_t next;          /* first fix not yet consumed */
    double last_t;        /* s, relative time of the previous IMU epoch (−inf at start) */
    gnss_counts counts;
    /* per fix, prepared once the origin is known (gnss_feed_prepare): */
    double *t_fix;        /* s, fix time relative to the origin */
    double *dg_ref;       /* mGal, γ_J2 − γ_WGS84 at the fix (docs/design.md §7a) */
    double *r_fix;        /* m, geocentric radius of the fix */
    double *lat_gc;       /* rad, its geocentric latitude */
    double (*x_fix)[3];   /* m, ECEF position of the fix: the antenna's, less the antenna's
                             offset from the IMU when one is given (the IMU's) */
    const double (*antenna)[3]; /* m, per fix: the antenna's ECEF offset from the IMU
                                   (gnss_feed_set_antenna; NULL: none, the fixes are the
                                   IMU's); owned by the caller */
    double (*imu_geo)[3]; /* rad, rad, m: with antenna, the IMU's geodetic latitude,
                             longitude and height at each fix (gnss_feed_position); else
                             NULL */
    size_t cursor;        /* fix at or before the last gnss_feed_position time */
    size_t nav_cursor;    /* first fix within the window of the last gnss_feed_navigation */
    size_t vh_cursor;     /* the same for the horizontal velocity gnss_feed_attach gives */
    /* what the usable fixes cover, for gnss_feed_verdict: */
    double imu_first_t;   /* s, relative time of the first IMU epoch (NaN before it) */
    double used_first_t;  /* s, relative time of the first usable fix (NaN: none yet) */
    double used_last_t;   /* s, of the last one */
    double uncovered_s;   /* s, sum of the intervals > GNSS_COVER_GAP_S between them */
} gnss_feed;

/* Prepare a feed; offset_sec as above, origin_sec the run's time origin. */
void gnss_feed_init(gnss_feed *fd, const gnss_solution *sol, long long offset_sec,
                    long long origin_sec, double max_sdu);

/* Set the run's time origin and tabulate the fixes' relative times and dg_ref (2 µs a
 * fix); 0 ok, -1 out of memory. */
int gnss_feed_prepare(gnss_feed *fd, long long origin_sec);

void gnss_feed_free(gnss_feed *fd);

/* Before gnss_feed_prepare: the antenna's ECEF offset from the IMU (m) at each fix of the
 * solution, in its order (strapdown_feed's antenna pass, docs/design.md §11), taken off every
 * fix so that the radius, the radial rate and the velocity fits are the IMU's. The array
 * must outlive the feed. */
void gnss_feed_set_antenna(gnss_feed *fd, const double (*antenna)[3]);

/* Attach to the IMU epoch at relative time t (s since origin) the fix that belongs to it,
 * if any: sets in->has_gnss, r, rdot, rddot (0: not used by radius-3d), lat, r_sigma. */
void gnss_feed_attach(gnss_feed *fd, double t, gis_input *in);

/* Fixes after the last IMU epoch are counted as outside. */
void gnss_feed_finish(gnss_feed *fd);

/* Before the run: the IMU log's first and last t (its own time base, whole seconds and
 * fraction). -1 when no fix of the solution lies within that span (msg gives both spans,
 * in GPS week and seconds for a GPST solution), else 0. */
int gnss_feed_check_span(const gnss_feed *fd, long long imu_first_sec, double imu_first_frac,
                         long long imu_last_sec, double imu_last_frac, char *msg, size_t len);

/* After the last epoch (and gnss_feed_finish): -1 refuse, when no fix was usable (msg has
 * the count of every class) or the usable fixes cover less than GNSS_MIN_COVER of the IMU
 * span (msg has both spans); 1 go on with the warning in msg, when fewer than
 * GNSS_WARN_USABLE of the fixes within the span were usable; 0 go on. */
int gnss_feed_verdict(const gnss_feed *fd, char *msg, size_t len);

/* Geodetic position and dg_ref (mGal) at relative time t, linear between the fixes around
 * it (clamped at the ends); t must not decrease between calls. 0 ok, -1 without fixes. */
int gnss_feed_position(gnss_feed *fd, double t, double *lat, double *lon, double *h,
                       double *dg_ref);

/* The navigation solution at relative time t from the fixes within ±GNSS_RATE_WINDOW_S
 * of it that the quality policy would use (docs/design.md §11): a least-squares quadratic
 * in time through their Earth-fixed positions (a line when fewer than four) gives the
 * position and the velocity at t; p (m/s) is
 * the inertial velocity in the geocentric East-North-Up axes (East includes the Earth's
 * turn Ω r cos φ), r (m) and lat_gc (rad) the geocentric radius and latitude, course (rad)
 * the azimuth of the horizontal velocity from North, clockwise. t must not decrease between
 * calls. 0 ok; −1 when fewer than two such fixes lie within the window (nothing written). */
int gnss_feed_navigation(gnss_feed *fd, double t, double p[3], double *r, double *lat_gc,
                         double *course);

/* s²: the bias of gnss_feed_navigation's velocity per unit of jerk (m/s per m/s³), for
 * fixes evenly spaced at the solution's median interval: the centre slope of a symmetric
 * fit to positions x = j t³/6 is j Σt⁴ / (6 Σt²) over the fixes within ±GNSS_RATE_WINDOW_S
 * (0.119 s² at 5 Hz, 0.167 at 1 Hz; T²/10 for a dense window). 0 without two fixes. */
double gnss_feed_fit_jerk_s2(const gnss_solution *sol);

/* The summary of the fixes for gis run's last line: "; GNSS N fixes: ... used, ...
 * rejected ..." with each class's count (few: append the warning of gnss_feed_verdict). */
void gnss_feed_summary(const gnss_feed *fd, int few, char *buf, size_t len);

#endif
