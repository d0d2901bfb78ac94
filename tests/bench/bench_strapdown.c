/* Per-sample cost of the strapdown front end (gis_strapdown_step, and on each epoch given
 * out the heading aid gis_strapdown_heading_aid with a 5 Hz GNSS velocity), for
 * `make bench`: a 100 Hz IMU in level flight at 65° N, 55 m/s, rolling 1° at 7 s and
 * pitching 0.5° at 11 s, aligned by a 60 s window and then run for the rest of N samples;
 * prints the ns per sample of the aligned part.
 *   bench_strapdown N [--callgrind]   (--callgrind: no timing, for valgrind's count) */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gis/gis_strapdown.h"

#define PI 3.14159265358979323846

/* kept out of line so that callgrind attributes the per-sample call alone */
static gis_status one_sample(gis_strapdown *fe, const gis_imu_increment *inc,
                             const gis_strapdown_nav *nav, gis_input *out, int *ready, long k)
{
    gis_status st = gis_strapdown_step(fe, inc, nav, out, ready);
    if (st == GIS_OK && *ready) {
        out->has_gnss = k % 20 == 0;
        out->has_vh = out->has_gnss;
        out->r = nav->r;
        out->lat = nav->lat;
        out->vh[0] = nav->p[0];
        out->vh[1] = nav->p[1];
        st = gis_strapdown_heading_aid(fe, out, NULL);
    }
    return st;
}

int main(int argc, char **argv)
{
    const double h = 0.01;
    const long n = argc > 1 ? atol(argv[1]) : 0;
    const int timing = !(argc > 2 && strcmp(argv[2], "--callgrind") == 0);
    static gis_strapdown fe;
    gis_strapdown_config cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav;
    gis_imu_increment inc;
    gis_input out;
    struct timespec t0, t1;
    double sum = 0.0;
    long k, outputs = 0;
    if (n < 7000) {
        fprintf(stderr, "usage: bench_strapdown N [--callgrind]  (N >= 7000 samples at 100 Hz)\n");
        return 2;
    }
    memset(&nav, 0, sizeof nav);
    nav.r = 6.3616e6;
    nav.lat = 65.0 * PI / 180.0;
    nav.p[0] = 7.292115e-5 * nav.r * cos(nav.lat) - 55.0 * sin(200.0 * PI / 180.0);
    nav.p[1] = -55.0 * cos(200.0 * PI / 180.0);
    nav.heading = 200.0 * PI / 180.0;
    if (gis_strapdown_init(&fe, &cfg) != GIS_OK) {
        return 1;
    }
    t0.tv_sec = 0;
    t0.tv_nsec = 0;
    for (k = 0; k < n; ++k) {
        const double t = (double)k * h;
        const double wr = 2.0 * PI / 7.0, wp = 2.0 * PI / 11.0;
        const double roll = 1.0 * PI / 180.0 * sin(wr * t);
        const double pitch = 0.5 * PI / 180.0 * sin(wp * t);
        int ready = 0;
        inc.t.sec = (int64_t)floor(t);
        inc.t.frac = t - floor(t);
        /* the turbulence's body rates integrated over the sample (small angles), the
         * specific force of level flight seen through the tilt */
        inc.dtheta[0] = 1.0 * PI / 180.0 * (sin(wr * t) - sin(wr * (t - h)));
        inc.dtheta[1] = 0.5 * PI / 180.0 * (sin(wp * t) - sin(wp * (t - h)));
        inc.dtheta[2] = 7.292115e-5 * sin(nav.lat) * h;
        inc.dv[0] = 9.81 * sin(pitch) * h;
        inc.dv[1] = -9.81 * sin(roll) * h;
        inc.dv[2] = -9.81 * cos(roll) * cos(pitch) * h;
        if (k == 6100 && timing) {
            clock_gettime(CLOCK_MONOTONIC, &t0);
        }
        if (one_sample(&fe, &inc, &nav, &out, &ready, k) != GIS_OK) {
            fprintf(stderr, "bench_strapdown: sample %ld refused\n", k);
            return 1;
        }
        if (ready) {
            sum += out.f[2];
            ++outputs;
        }
    }
    if (timing) {
        clock_gettime(CLOCK_MONOTONIC, &t1);
        printf("%.1f ns per sample over %ld aligned samples (checksum %.6f, %ld outputs)\n",
               ((double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec)) /
                   (double)(n - 6100), n - 6100, sum / (double)outputs, outputs);
    } else {
        printf("%ld samples, %ld outputs (checksum %.6f)\n", n, outputs, sum / (double)outputs);
    }
    return 0;
}
