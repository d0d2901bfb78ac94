/* GNSS solutions for `gis run IMU.csv --gnss SOLUTION` (docs/design.md §7a):
 *
 *   - RTKLIB position files (.pos): '%' header lines, time in GPST as
 *     "YYYY/MM/DD HH:MM:SS.SSS" or "WEEK TOW", latitude(deg) longitude(deg) geodetic WGS84,
 *     height(m) ellipsoidal, then Q ns sdn sde sdu sdne sdeu sdun age ratio (any subset
 *     after height, found by name in the column header line);
 *   - gis-gnss/1 CSV: t (s, in the IMU file's time base), lat, lon (deg, geodetic WGS84),
 *     h (m, ellipsoidal), optionally sd_h (m).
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
    const char *kind; /* "RTKLIB .pos" or "gis-gnss/1" */
} gnss_solution;

/* Read path into sol (zeroed first). 0 ok; -1 with a message naming file:line in err. */
int gnss_load(const char *path, gnss_solution *sol, char *err, size_t errlen);

void gnss_free(gnss_solution *sol);

#endif
