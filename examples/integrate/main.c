/* Integrating the flight library: the call sequence of a flight computer, built out of
 * tree against an installed copy (make install; pkg-config gis or gis-cortex-m7).
 *
 * A level eastward flight at 45° latitude with the Earth's rotation, exact sensors and a
 * constant anomaly of 10 mGal: the filter's g3 must converge to it. The epochs go through
 * the fixed-lag smoother (gis_lag.h), so that g3 120 s behind the aircraft is given out
 * too, one value every 10 s. On the host the program prints both and exits 0 when each is
 * within 0.5 mGal; on a Cortex-M7 the same code links without stdio
 * (GIS_EXAMPLE_NO_STDIO). */
#include <math.h>

#include "gis/gis_field.h"
#include "gis/gis_filter.h"
#include "gis/gis_lag.h"

#ifndef GIS_EXAMPLE_NO_STDIO
#include <stdio.h>
#endif

#define LAT (45.0 * 3.14159265358979323846 / 180.0)
#define R0 (6378137.0 + 1000.0)      /* m, radius of the level flight */
#define SPEED 50.0                   /* m/s east */
#define ANOMALY 1e-4                 /* m/s², 10 mGal */
#define RATE_HZ 10.0

/* Exact inputs of a level flight along the parallel: the platform turns with the
 * transport and Earth rates; the accelerometers feel −G − g + the centripetal terms. */
static void epoch(long k, gis_input *in)
{
    const double w_e = 7.292115e-5;
    const double w2 = w_e * cos(LAT) + SPEED / R0;     /* about North (platform y2) */
    const double w3 = w_e * sin(LAT) + SPEED / R0 * tan(LAT);
    /* gis_real: double, or float in a GIS_SINGLE_PRECISION build (the Cortex-M4F library) */
    const gis_real q[3] = {0.0, 0.0, (gis_real)R0};
    gis_real g[3];
    gis_field_platform(q, (gis_real)sin(LAT), (gis_real)cos(LAT), g, 0);
    in->t.sec = k / (long)RATE_HZ;
    in->t.frac = (gis_real)((double)(k % (long)RATE_HZ) / RATE_HZ);
    in->w[0] = 0.0;
    in->w[1] = w2;
    in->w[2] = w3;
    in->dw[0] = in->dw[1] = in->dw[2] = 0.0;
    in->has_dw = 1;
    /* F = ṗ + ω×p − G_true with p = (ω2 r, 0, 0) constant: ω×p = (0, ω3 ω2 r, −ω2² r) */
    in->f[0] = -g[0];
    in->f[1] = w3 * w2 * R0 - g[1];
    in->f[2] = -w2 * w2 * R0 - (g[2] + ANOMALY);
    in->has_gnss = 1;
    in->r = R0;
    in->rdot = 0.0;
    in->rddot = 0.0;
    in->lat = LAT;
    in->r_sigma = 0.0; /* the configuration's radius_sigma */
}

int main(void)
{
    static gis_filter filter; /* caller-owned: no heap, no globals inside the library */
    static gis_lag lag;       /* the fixed-lag smoother's window, caller-owned too */
    const gis_lag_config lag_cfg = {120.0, 10.0}; /* s: the lag, the snapshots' spacing */
    gis_config cfg;
    gis_output out;
    gis_lag_estimate lagged = {{0, 0.0}, 0.0, 0.0, 0.0};
    long given = 0;
    long k;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    if (gis_filter_init(&filter, &cfg) != GIS_OK || gis_lag_init(&lag, &lag_cfg) != GIS_OK) {
        return 2;
    }
    for (k = 0; k < (long)(1800 * RATE_HZ); ++k) {
        gis_input in;
        gis_lag_output lo;
        gis_status st;
        epoch(k, &in);
        st = gis_lag_step(&lag, &filter, &in, &out, &lo); /* out: the causal estimate */
        if (st != GIS_OK) {
            /* refused epoch: the filter and the lag are unchanged; log st and go on */
            return 3;
        }
        if (lo.valid) {
            lagged = lo.est; /* g3 of epoch lo.est.t, smoothed by the 120 s after it */
            ++given;
        }
    }
#ifndef GIS_EXAMPLE_NO_STDIO
    printf("g3 = %.3f mGal (sigma %.3f mGal), true %.3f mGal\n", out.g[2] * 1e5,
           out.g_sigma[2] * 1e5, ANOMALY * 1e5);
    printf("g3 120 s behind, %ld values: the last %.3f mGal (sigma %.3f mGal, %.3f given f3: "
           "the line's offset apart) at t = %.0f s\n",
           given, lagged.g3 * 1e5, lagged.g3_sigma * 1e5, lagged.g3_sigma_tied * 1e5,
           (double)lagged.t.sec + (double)lagged.t.frac);
#endif
    return fabs(out.g[2] - ANOMALY) < 0.5e-5 && fabs(lagged.g3 - ANOMALY) < 0.5e-5 ? 0 : 1;
}
