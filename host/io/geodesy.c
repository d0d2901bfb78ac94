#include "geodesy.h"

#include <math.h>

#include "gis/gis_field.h"

static double e2(void)
{
    return GEO_WGS84_F * (2.0 - GEO_WGS84_F);
}

void geo_geodetic_to_ecef(double lat, double lon, double h, double xyz[3])
{
    const double s = sin(lat);
    const double c = cos(lat);
    const double n = GEO_WGS84_A / sqrt(1.0 - e2() * s * s); /* prime-vertical radius */
    xyz[0] = (n + h) * c * cos(lon);
    xyz[1] = (n + h) * c * sin(lon);
    xyz[2] = (n * (1.0 - e2()) + h) * s;
}

void geo_enu_to_ecef(double lat_gc, double lon, const double enu[3], double xyz[3])
{
    const double sp = sin(lat_gc), cp = cos(lat_gc), sl = sin(lon), cl = cos(lon);
    xyz[0] = -sl * enu[0] - sp * cl * enu[1] + cp * cl * enu[2];
    xyz[1] = cl * enu[0] - sp * sl * enu[1] + cp * sl * enu[2];
    xyz[2] = cp * enu[1] + sp * enu[2];
}

void geo_ecef_to_geodetic(const double xyz[3], double *lat, double *lon, double *h)
{
    const double p = hypot(xyz[0], xyz[1]);
    double phi = atan2(xyz[2], p * (1.0 - e2()));
    double height = 0.0;
    int k;
    for (k = 0; k < 10; ++k) {
        const double s = sin(phi);
        const double n = GEO_WGS84_A / sqrt(1.0 - e2() * s * s);
        const double next = atan2(xyz[2] + e2() * n * s, p);
        height = p > 1.0 ? p / cos(next) - n : fabs(xyz[2]) - n * (1.0 - e2());
        if (fabs(next - phi) < 1e-12) {
            phi = next;
            break;
        }
        phi = next;
    }
    {
        /* the height from the converged latitude, in the form that is exact near the poles */
        const double s = sin(phi);
        const double c = cos(phi);
        const double n = GEO_WGS84_A / sqrt(1.0 - e2() * s * s);
        height = p * c + xyz[2] * s - GEO_WGS84_A * GEO_WGS84_A / n;
    }
    *lat = phi;
    *lon = atan2(xyz[1], xyz[0]);
    *h = height;
}

void geo_ecef_to_geocentric(const double xyz[3], double *radius, double *lat_gc)
{
    *radius = sqrt(xyz[0] * xyz[0] + xyz[1] * xyz[1] + xyz[2] * xyz[2]);
    *lat_gc = atan2(xyz[2], hypot(xyz[0], xyz[1]));
}

/* Heiskanen & Moritz (1967) §2.7–2.9 in ellipsoidal-harmonic coordinates (u, β), the
 * closed form for any height: γ_u and γ_β from the normal potential and the rotation. */
double geo_normal_gravity_ellipsoid(double lat, double h)
{
    const double a = GEO_WGS84_A;
    const double b = a * (1.0 - GEO_WGS84_F);
    const double big_e = sqrt(a * a - b * b); /* linear eccentricity */
    const double w2 = GEO_WGS84_OMEGA * GEO_WGS84_OMEGA;
    double xyz[3];
    double rho, z, d, u2, u, beta, sb, cb, q0, q, qp, w, gu, gb;
    geo_geodetic_to_ecef(lat, 0.0, h, xyz);
    rho = xyz[0];
    z = xyz[2];
    d = rho * rho + z * z - big_e * big_e;
    u2 = 0.5 * d * (1.0 + sqrt(1.0 + 4.0 * big_e * big_e * z * z / (d * d)));
    u = sqrt(u2);
    beta = atan2(z * sqrt(u2 + big_e * big_e), u * rho);
    sb = sin(beta);
    cb = cos(beta);
    q0 = 0.5 * ((1.0 + 3.0 * b * b / (big_e * big_e)) * atan(big_e / b) - 3.0 * b / big_e);
    q = 0.5 * ((1.0 + 3.0 * u2 / (big_e * big_e)) * atan(big_e / u) - 3.0 * u / big_e);
    qp = 3.0 * (1.0 + u2 / (big_e * big_e)) * (1.0 - u / big_e * atan(big_e / u)) - 1.0;
    w = sqrt((u2 + big_e * big_e * sb * sb) / (u2 + big_e * big_e));
    gu = -(GEO_WGS84_GM / (u2 + big_e * big_e) +
           w2 * a * a * big_e / (u2 + big_e * big_e) * (qp / q0) * (0.5 * sb * sb - 1.0 / 6.0) -
           w2 * u * cb * cb) / w;
    gb = (-w2 * a * a / sqrt(u2 + big_e * big_e) * (q / q0) + w2 * sqrt(u2 + big_e * big_e)) *
         sb * cb / w;
    return sqrt(gu * gu + gb * gb);
}

double geo_normal_gravity_j2(double lat, double h)
{
    double xyz[3];
    double r, lat_gc, g_up, g_north, c_up, c_north;
    geo_geodetic_to_ecef(lat, 0.0, h, xyz);
    geo_ecef_to_geocentric(xyz, &r, &lat_gc);
    gis_field_spherical(r, sin(lat_gc), cos(lat_gc), &g_up, &g_north);
    /* centrifugal ω² ρ away from the axis, in the geocentric Up/North axes */
    c_up = GEO_WGS84_OMEGA * GEO_WGS84_OMEGA * r * cos(lat_gc) * cos(lat_gc);
    c_north = -GEO_WGS84_OMEGA * GEO_WGS84_OMEGA * r * cos(lat_gc) * sin(lat_gc);
    return hypot(g_up + c_up, g_north + c_north);
}

/* Days from 1970-01-01 of a proleptic Gregorian date (the civil-from-days inverse). */
static long long days_from_civil(long long y, int m, int d)
{
    const long long yy = y - (m <= 2);
    const long long era = (yy >= 0 ? yy : yy - 399) / 400;
    const long long yoe = yy - era * 400;
    const long long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    const long long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + doe - 719468;
}

#define GPS_EPOCH_DAYS 3657LL /* 1980-01-06 counted from 1970-01-01 */

int geo_gpst_from_calendar(int year, int month, int day, int hour, int minute, double second,
                           long long *sec, double *frac)
{
    static const int mdays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    long long days;
    double whole;
    if (month < 1 || month > 12 || day < 1 || day > mdays[month - 1] || hour < 0 || hour > 23 ||
        minute < 0 || minute > 59 || !(second >= 0.0) || !(second < 61.0)) {
        return -1;
    }
    days = days_from_civil(year, month, day) - GPS_EPOCH_DAYS;
    if (days < 0) {
        return -1;
    }
    whole = floor(second);
    *sec = days * 86400LL + hour * 3600LL + minute * 60LL + (long long)whole;
    *frac = second - whole;
    return 0;
}

void geo_calendar_from_gpst(long long sec, double frac, int *year, int *month, int *day,
                            int *hour, int *minute, double *second)
{
    const long long z0 = sec / 86400LL + GPS_EPOCH_DAYS + 719468;
    const long long sod = sec % 86400LL;
    const long long era = (z0 >= 0 ? z0 : z0 - 146096) / 146097;
    const long long doe = z0 - era * 146097;
    const long long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    const long long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    const long long mp = (5 * doy + 2) / 153;
    const long long d = doy - (153 * mp + 2) / 5 + 1;
    const long long m = mp + (mp < 10 ? 3 : -9);
    *year = (int)(yoe + era * 400 + (m <= 2));
    *month = (int)m;
    *day = (int)d;
    *hour = (int)(sod / 3600);
    *minute = (int)((sod % 3600) / 60);
    *second = (double)(sod % 60) + frac;
}
