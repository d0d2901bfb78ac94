/* Geodesy for real GNSS input and for gravity in the field's convention (docs/design.md
 * §7a): WGS84 geodetic ↔ Earth-fixed Cartesian (ECEF), the geocentric radius and latitude
 * the flight library takes, GPS time, and the two normal gravities that connect the
 * library's anomaly g3 with the gravity disturbance geodesists use.
 *
 * SI units and radians unless a name says _deg. */
#ifndef GIS_HOST_GEODESY_H
#define GIS_HOST_GEODESY_H

#define GEO_WGS84_A 6378137.0              /* m, semi-major axis */
#define GEO_WGS84_F (1.0 / 298.257223563)  /* flattening */
#define GEO_WGS84_GM 3.986004418e14        /* m³/s² */
#define GEO_WGS84_OMEGA 7.292115e-5        /* rad/s */
#define GEO_DEG_PER_RAD (180.0 / 3.14159265358979323846)
#define GEO_STD_GRAVITY 9.80665            /* m/s², the g of datasheets (1 g, 1e6 µg) */
#define GEO_GPS_WEEK_S 604800LL            /* s in a GPS week */

/* Geodetic latitude, longitude (rad) and ellipsoidal height (m) → ECEF (m). */
void geo_geodetic_to_ecef(double lat, double lon, double h, double xyz[3]);

/* ECEF (m) → geodetic latitude, longitude (rad), ellipsoidal height (m); iterated to
 * 1e-12 rad (below 0.1 mm), at most 10 iterations. */
void geo_ecef_to_geodetic(const double xyz[3], double *lat, double *lon, double *h);

/* A vector in the local axes East, North, Up of geocentric latitude lat_gc and longitude
 * lon (rad; Up along the geocentric radius, as the flight library's platform axes) → ECEF
 * axes: e = (−sin λ, cos λ, 0), n = (−sin φ cos λ, −sin φ sin λ, cos φ),
 * u = (cos φ cos λ, cos φ sin λ, sin φ). */
void geo_enu_to_ecef(double lat_gc, double lon, const double enu[3], double xyz[3]);

/* ECEF → the library's GNSS inputs: geocentric radius (m) and geocentric latitude (rad). */
void geo_ecef_to_geocentric(const double xyz[3], double *radius, double *lat_gc);

/* Normal gravity of the WGS84 level ellipsoid (|∇(U + centrifugal)|, m/s², positive) at
 * geodetic latitude lat (rad) and ellipsoidal height h (m): the closed form in
 * ellipsoidal-harmonic coordinates (Heiskanen & Moritz §2.7–2.9), for points on or above
 * the ellipsoid. This is the reference of the gravity disturbance dg. */
double geo_normal_gravity_ellipsoid(double lat, double h);

/* Magnitude of the flight library's normal field (GM + J2, gis_field.h) plus the
 * centrifugal acceleration of the Earth's rotation at the same point, m/s². The library's
 * g3 is relative to that field; dg = (this − geo_normal_gravity_ellipsoid) − g3. */
double geo_normal_gravity_j2(double lat, double h);

/* GPS time: seconds since 1980-01-06 00:00:00 GPST of a calendar date and time of day in
 * GPST (no leap seconds in GPST). Whole seconds in *sec, the fraction in *frac. 0 ok,
 * -1 if the date is before 1980-01-06 or not a date. */
int geo_gpst_from_calendar(int year, int month, int day, int hour, int minute, double second,
                           long long *sec, double *frac);

/* The calendar date and time of a GPS time (inverse of the above). */
void geo_calendar_from_gpst(long long sec, double frac, int *year, int *month, int *day,
                            int *hour, int *minute, double *second);

#endif
