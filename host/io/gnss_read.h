/* GNSS solutions for `gis run IMU.csv --gnss SOLUTION` (docs/design.md §7a):
 *
 *   - RTKLIB position files (.pos): '%' header lines, time in GPST as
 *     "YYYY/MM/DD HH:MM:SS.SSS" or "WEEK TOW", latitude(deg) longitude(deg) geodetic WGS84,
 *     height(m) ellipsoidal, then Q ns sdn sde sdu sdne sdeu sdun age ratio (any subset
 *     after height, found by name in the column header line);
 *   - gis-gnss/1 CSV: t (s, in the IMU file's time base), lat, lon (deg, geodetic WGS84),
 *     h (m, ellipsoidal), optionally sd_h (m);
 *   - on request only (no header to recognise it by), a seven-column text: GPS seconds of
 *     week, lat, lon (deg), h (m), sdN, sdE, sdU (m).
 * RTKLIB's output with the field separator ',' is read as its blank-separated form.
 *
 * Columns come from the headers, never by guessing. A file in another time system (UTC,
 * JST), with heights above the geoid, or with ECEF/ENU/degree-minute-second positions is
 * refused with a message that names it. The whole solution is held in memory (48 bytes a
 * fix: 35 MB for 10 hours at 20 Hz). */
#ifndef GIS_HOST_GNSS_READ_H
#define GIS_HOST_GNSS_READ_H

#include <stddef.h>

/* RTKLIB solution quality Q. */
enum { GNSS_Q_FIX = 1, GNSS_Q_FLOAT = 2, GNSS_Q_SBAS = 3, GNSS_Q_DGPS = 4, GNSS_Q_SINGLE = 5,
       GNSS_Q_PPP = 6 };

typedef struct {
    long long sec; /* s, whole seconds of the fix time: GPS seconds since 1980-01-06
                      (.pos) or the IMU file's time base (gis-gnss/1) */
    double frac;   /* s, fraction of a second, [0, 1) */
    double lat;    /* rad, geodetic WGS84 */
    double lon;    /* rad */
    double h;      /* m, ellipsoidal height */
    double sdu;    /* m, σ of the height (RTKLIB sdu, gis-gnss/1 sd_h); NaN if not given */
    int q;         /* quality (GNSS_Q_*), GNSS_Q_FIX for gis-gnss/1 */
    long line;     /* line of the file, for messages */
} gnss_fix;

typedef struct {
    gnss_fix *fix;
    size_t n;
    size_t cap;
    int gps_time;     /* 1: fix times are GPS seconds since 1980 (.pos); 0: IMU time base */
    const char *kind; /* "RTKLIB .pos", "gis-gnss/1" or "sow7 text" */
} gnss_solution;

/* How to read a solution: by its content (RTKLIB .pos or gis-gnss/1), or as a seven-column
 * seconds-of-week text of the given GPS week (--gnss-format sow7 --week N), whose heights
 * are taken as ellipsoidal and whose sdU is the height's σ. */
typedef enum { GNSS_FORMAT_AUTO = 0, GNSS_FORMAT_SOW7 = 1 } gnss_format_kind;
typedef struct {
    gnss_format_kind kind;
    long week; /* GPS week of a sow7 file */
} gnss_format;

/* Read path into sol (zeroed first); format NULL is GNSS_FORMAT_AUTO. A file of no known
 * form is refused with the list of the accepted ones. 0 ok; -1 with a message naming
 * file:line:column in err. */
int gnss_load(const char *path, const gnss_format *format, gnss_solution *sol, char *err,
              size_t errlen);

void gnss_free(gnss_solution *sol);

#endif
