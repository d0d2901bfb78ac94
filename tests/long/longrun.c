/* The endurance run: the flight library driven from memory (no CSV) for many hours at
 * 100 Hz with 10 Hz GNSS, the paper's sensor errors and a constant 20 mGal anomaly on the
 * analytic paper flight (tests/support/tflight.h), in the precision the library was built
 * with. Every epoch: the status is GIS_OK and the outputs are finite. Every hour: the
 * covariance of the active block is symmetric and positive definite (Cholesky), its
 * largest variance is printed, and so are the hour's RMS g3 error, the σ the filter
 * claims and the process's peak memory.
 *
 *     build/long/longrun-double [HOURS]     (make longrun: 100 hours, both precisions)
 *
 *     build/long/longrun-double HOURS K     (a failure forced at epoch K: the harness check)
 *
 * Invariants, each a FAIL line and exit status 1 when it breaks:
 *   - every epoch: status GIS_OK, g, its σ, q and p finite;
 *   - every hour: the active covariance symmetric positive definite; the hour's RMS g3
 *     error at most RMS_OVER_SIGMA_MAX times the mean σ the filter claims (measured 0.7:
 *     2.19 against 3.06 mGal); the peak memory no more than RSS_GROWTH_KB_MAX above the
 *     first hour's (the library allocates nothing: measured constant over 100 h).
 * The last hour's RMS against the second hour's is printed for the report (docs/results.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>

#include "gis/gis_filter.h"
#include "tcommon.h"
#include "tflight.h"

#define RATE_HZ 100
#define GNSS_EVERY 10
#define ANOMALY 2e-4 /* m/s², 20 mGal */
#define RMS_OVER_SIGMA_MAX 2.0    /* hourly RMS g3 error / mean claimed σ */
#define RSS_GROWTH_KB_MAX 256L    /* kB of peak memory above the first hour's */

static long peak_rss_kb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

/* The largest variance of the active states, and which state it is (gis_state.h). */
static double max_variance(const gis_filter_state *st, int *which)
{
    double m = 0.0;
    int i;
    *which = -1;
    for (i = 0; i < GIS_NX; ++i) {
        if (st->active[i] && (double)st->p.m[i][i] > m) {
            m = (double)st->p.m[i][i];
            *which = i;
        }
    }
    return m;
}

int main(int argc, char **argv)
{
    static gis_filter filter;
    const double hours = argc > 1 ? atof(argv[1]) : 100.0;
    const long n = (long)(hours * 3600.0 * RATE_HZ);
    const long per_hour = 3600L * RATE_HZ;
    const long fail_at = argc > 2 ? atol(argv[2]) : -1;
    long rss_first = -1;
    tflight fl;
    gis_config cfg;
    unsigned long long seed = 20261213ULL;
    double sum2 = 0.0, sum_sig = 0.0, rms_second = NAN, rms_last = NAN;
    long count = 0, k;
    int hour = 0;
    tflight_paper(&fl);
    fl.g3_const = ANOMALY;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    if (gis_filter_init(&filter, &cfg) != GIS_OK) {
        return 2;
    }
    printf("# %s precision, %.0f h at %d Hz, GNSS at %d Hz, paper errors, %.0f mGal anomaly\n",
           sizeof(gis_real) == sizeof(double) ? "double" : "single", hours, RATE_HZ,
           RATE_HZ / GNSS_EVERY, ANOMALY * 1e5);
    printf("hour,rms_g3_mgal,mean_sigma_mgal,max_variance,max_variance_state,sigma_q1_m,peak_rss_kb\n");
    for (k = 0; k < n; ++k) {
        const double t = (double)k / RATE_HZ;
        tflight_state s;
        gis_input in;
        gis_output out;
        int i;
        tflight_eval(&fl, t, &s);
        in.t.sec = k / RATE_HZ;
        in.t.frac = (gis_real)((double)(k % RATE_HZ) / RATE_HZ);
        for (i = 0; i < 3; ++i) {
            const double fs = i < 2 ? cfg.sensors.accel_h_sigma : cfg.sensors.accel_v_sigma;
            in.f[i] = (gis_real)(s.f[i] + fs * tflight_gauss(&seed));
            in.w[i] = (gis_real)(s.w[i] + cfg.sensors.gyro_sigma * tflight_gauss(&seed));
            in.dw[i] = (gis_real)s.dw[i];
        }
        in.has_dw = 1;
        in.has_gnss = k % GNSS_EVERY == 0;
        in.r = (gis_real)(s.r + cfg.sensors.radius_sigma * tflight_gauss(&seed));
        in.rdot = (gis_real)(s.rdot + cfg.sensors.rdot_sigma * tflight_gauss(&seed));
        in.rddot = (gis_real)(s.rddot + cfg.sensors.rddot_sigma * tflight_gauss(&seed));
        in.lat = (gis_real)s.lat;
        in.r_sigma = 0;
        if (k == fail_at) {
            in.f[2] = (gis_real)NAN; /* a forced failure: the epoch is refused */
        }
        if (gis_filter_step(&filter, &in, &out) != GIS_OK || !isfinite(out.g[2]) ||
            !isfinite(out.g_sigma[2]) || !isfinite(out.q[0]) || !isfinite(out.p[0])) {
            printf("FAIL at epoch %ld (t = %.2f s): status or non-finite output\n", k, t);
            return 1;
        }
        if (t >= 600.0) { /* after the start-up transient */
            const double e = (double)out.g[2] - ANOMALY;
            sum2 += e * e;
            sum_sig += (double)out.g_sigma[2];
            ++count;
        }
        if ((k + 1) % per_hour == 0) {
            const double rms = sqrt(sum2 / (double)(count > 0 ? count : 1)) * 1e5;
            ++hour;
            if (!tc_covariance_ok(&filter)) {
                printf("FAIL in hour %d: covariance not symmetric positive definite\n", hour);
                return 1;
            }
            {
                int which;
                gis_filter_state st;
                double mv;
                gis_filter_get_state(&filter, &st);
                mv = max_variance(&st, &which);
                const double sigma = sum_sig / (double)(count > 0 ? count : 1) * 1e5;
                const long rss = peak_rss_kb();
                printf("%d,%.4f,%.4f,%.3e,%d,%.3f,%ld\n", hour, rms, sigma, mv, which,
                       sqrt((double)st.p.m[GIS_DQ1][GIS_DQ1]), rss);
                if (!(rms <= RMS_OVER_SIGMA_MAX * sigma)) {
                    printf("FAIL in hour %d: RMS g3 error %.3f mGal above %.1f times the "
                           "claimed sigma %.3f mGal\n", hour, rms, RMS_OVER_SIGMA_MAX, sigma);
                    return 1;
                }
                rss_first = rss_first < 0 ? rss : rss_first;
                if (rss > rss_first + RSS_GROWTH_KB_MAX) {
                    printf("FAIL in hour %d: peak memory %ld kB, %ld kB above the first "
                           "hour's\n", hour, rss, rss - rss_first);
                    return 1;
                }
            }
            fflush(stdout);
            rms_second = hour == 2 ? rms : rms_second;
            rms_last = rms;
            sum2 = sum_sig = 0.0;
            count = 0;
        }
    }
    printf("# second hour %.4f mGal, last hour %.4f mGal, ratio %.3f (target: within 10 %%)\n",
           rms_second, rms_last, rms_last / rms_second);
    return 0;
}
