/* libFuzzer target: the flight library's API under arbitrary inputs.
 *
 * The bytes become a configuration choice and a sequence of gis_input values whose fields
 * are drawn from typical values, extremes, NaN, ±Inf and denormals, with random time
 * steps and random has_gnss / has_dw. After every call the invariants are checked:
 *   - a known status is returned;
 *   - after GIS_OK the covariance of the active states is symmetric with a non-negative
 *     diagonal and every active state is finite;
 *   - after a refusal the filter object is bitwise unchanged (GIS_ERR_NUMERIC excepted:
 *     the filter then restarts, as documented);
 *   - when the epochs go through the fixed-lag smoother (gis_lag_step, chosen by the
 *     first byte), the same of the gis_lag, and every estimate it gives out is finite
 *     with a σ ≥ 0, its window within the bound;
 *   - every accepted epoch goes to the in-flight quality control (gis_qc_epoch, and
 *     gis_qc_lag with the smoother): it accepts it, or refuses an epoch before its last one
 *     (a filter restarted by the fuzzer may go back) and is then unchanged; its report's
 *     fractions lie in [0, 1], its times and counts are not negative.
 * A violated invariant aborts, which libFuzzer reports as a crash. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_bytes.h"
#include "gis/gis_filter.h"
#include "gis/gis_lag.h"
#include "gis/gis_qc.h"

static void check_ok(const gis_filter *f)
{
    gis_filter_state st;
    int i;
    int j;
    gis_filter_get_state(f, &st);
    for (i = 0; i < GIS_NX; ++i) {
        if (!st.active[i]) {
            continue;
        }
        if (!isfinite(st.x[i]) || !(st.p.m[i][i] >= 0.0)) {
            abort();
        }
        for (j = 0; j < GIS_NX; ++j) {
            if (st.active[j] && st.p.m[i][j] != st.p.m[j][i]) {
                abort();
            }
        }
    }
}

static void check_qc(gis_qc *qc, const gis_output *out, const gis_lag_output *lo)
{
    static gis_qc qc_before;
    gis_qc_report r;
    gis_status st;
    memcpy(&qc_before, qc, sizeof *qc);
    st = gis_qc_epoch(qc, out);
    if (st == GIS_ERR_TIME) {
        if (memcmp(&qc_before, qc, sizeof *qc) != 0) {
            abort(); /* a refused epoch changed the quality control */
        }
    } else if (st != GIS_OK) {
        abort();
    }
    if (lo != NULL && gis_qc_lag(qc, lo) != GIS_OK) {
        abort(); /* the smoother gives out finite σ only (checked above) */
    }
    if (gis_qc_report_now(qc, &r) != GIS_OK || !(r.gated_fraction >= 0.0 && r.gated_fraction <= 1.0) ||
        !(r.float_fraction >= 0.0 && r.float_fraction <= 1.0) || !(r.longest_outage_s >= 0.0) ||
        !(r.duration_s >= 0.0) || r.gated > r.tried || r.tried < 0) {
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static gis_filter filter;
    static gis_filter before;
    static gis_lag lag;
    static gis_lag lag_before;
    static gis_qc qc;
    gis_qc_config qc_cfg;
    const gis_lag_config lag_cfg = {30.0, 5.0};
    bytes b;
    gis_config cfg;
    unsigned setup;
    int lagged;
    int64_t sec = 1418601600;
    double frac = 0.0;
    int epochs = 0;
    b.p = data;
    b.n = size;
    setup = take(&b);
    lagged = (setup & 2) != 0;
    gis_config_default(&cfg, setup & 1 ? GIS_SCHEME_RADIUS_3D : GIS_SCHEME_DALEMBERT_2D);
    if (take(&b) & 1) {
        cfg.sensors.radius_gm_sigma = 0.03;
    }
    gis_qc_default_config(&qc_cfg);
    if (gis_filter_init(&filter, &cfg) != GIS_OK || gis_lag_init(&lag, &lag_cfg) != GIS_OK ||
        gis_qc_init(&qc, &qc_cfg) != GIS_OK) {
        abort();
    }
    while (b.n > 0 && epochs < 4000) {
        gis_input in;
        gis_output out;
        gis_lag_output lo;
        gis_status st;
        const unsigned mode = take(&b);
        const double dt = mode & 0x80 ? pick(&b, 0.1) : 0.1;
        double t = frac + (isfinite(dt) && fabs(dt) < 1e6 ? dt : 0.1);
        sec += (int64_t)floor(t);
        frac = t - floor(t);
        in.t.sec = sec;
        in.t.frac = mode & 0x40 ? pick(&b, frac) : frac;
        in.f[0] = pick(&b, 1e-3);
        in.f[1] = pick(&b, 0.037);
        in.f[2] = pick(&b, 9.76);
        in.w[0] = pick(&b, 1e-9);
        in.w[1] = pick(&b, 5.9e-5);
        in.w[2] = pick(&b, 5.9e-5);
        in.has_dw = (mode & 1) != 0;
        in.dw[0] = in.dw[1] = in.dw[2] = in.has_dw ? pick(&b, 1e-9) : 0.0;
        in.has_gnss = (mode & 2) != 0 || epochs == 0;
        in.r = pick(&b, 6.3793e6);
        in.rdot = pick(&b, 0.5);
        in.rddot = pick(&b, 0.05);
        in.lat = pick(&b, 0.785);
        in.r_sigma = mode & 4 ? pick(&b, 0.03) : 0.0;
        memcpy(&before, &filter, sizeof filter);
        memcpy(&lag_before, &lag, sizeof lag);
        if (lagged) {
            st = gis_lag_step(&lag, &filter, &in, &out, &lo);
            if (st == GIS_OK && ((lo.valid && (!isfinite(lo.est.g3) || !(lo.est.g3_sigma >= 0.0) ||
                                               !(lo.est.g3_sigma_tied >= 0.0) ||
                                               lo.est.g3_sigma_tied > lo.est.g3_sigma)) ||
                                 lo.window > GIS_LAG_MAX_SNAPSHOTS)) {
                abort(); /* an estimate given out must be a number with a σ, and its σ given
                            f3 a number no larger */
            }
            if (st != GIS_OK && st != GIS_ERR_NUMERIC && memcmp(&lag_before, &lag, sizeof lag) != 0) {
                abort(); /* a refused epoch changed the smoother */
            }
        } else {
            st = gis_filter_step(&filter, &in, &out);
        }
        if ((int)st < (int)GIS_OK || (int)st > (int)GIS_ERR_NUMERIC) {
            abort();
        }
        if (st == GIS_OK) {
            check_ok(&filter);
            if (!isfinite(out.g[2]) || !isfinite(out.g_sigma[2]) || !(out.g_sigma[2] >= 0.0)) {
                abort(); /* an accepted epoch must give a finite g3 and σ */
            }
            check_qc(&qc, &out, lagged ? &lo : NULL);
        } else if (st != GIS_ERR_NUMERIC && memcmp(&before, &filter, sizeof filter) != 0) {
            abort(); /* a refused epoch changed the filter */
        }
        if (st == GIS_ERR_TIME) {
            gis_filter_init(&filter, &cfg); /* as gis run does after a long gap */
        }
        ++epochs;
    }
    return 0;
}
