#include "gnss_stream.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "truth_sim.h"

int scn_in_gap(const scenario *s, double t)
{
    int k;
    for (k = 0; k < s->n_gaps; ++k) {
        if (t >= s->gaps[k][0] && t < s->gaps[k][1]) {
            return 1;
        }
    }
    return 0;
}

static int chain_weights(gnss_chain *gc, double rate)
{
    /* normal equations of [1 τ τ²] over τ_j = j/rate, j = −m..m; by symmetry the odd
     * moments vanish: r = (S4 Σy − S2 Σyτ²)/(S0 S4 − S2²), ṙ = Σyτ/S2,
     * r̈ = 2 (S0 Σyτ² − S2 Σy)/(S0 S4 − S2²) */
    const int m = gc->half;
    double s0 = 0, s2 = 0, s4 = 0, det;
    int j;
    for (j = -m; j <= m; ++j) {
        const double tau = j / rate;
        s0 += 1.0;
        s2 += tau * tau;
        s4 += tau * tau * tau * tau;
    }
    det = s0 * s4 - s2 * s2;
    if (m < 2 || !(det > 0.0)) {
        return -1;
    }
    for (j = -m; j <= m; ++j) {
        const double tau = j / rate;
        gc->w[0][j + m] = (s4 - s2 * tau * tau) / det;
        gc->w[1][j + m] = tau / s2;
        gc->w[2][j + m] = 2.0 * (s0 * tau * tau - s2) / det;
    }
    return 0;
}

int gnss_chain_prepare(gnss_chain *gc, const scenario *scn, long n, int noise, char *err,
                       size_t errlen)
{
    truth_sim *ts;
    truth_epoch te;
    sim_rng rng;
    double raw_gm = 0.0;
    const double a = exp(-1.0 / (scn->raw_rate * scn->raw_gm_tau));
    long k;
    sim_rng_seed(&rng, scn->seed, 12);
    gc->step = (long)floor(scn->imu_rate / scn->raw_rate + 0.5);
    gc->n_raw = (n + gc->step - 1) / gc->step;
    gc->half = (int)floor(0.5 * scn->window * scn->raw_rate);
    if (gc->half > 20 * 20 || chain_weights(gc, scn->raw_rate) != 0) {
        snprintf(err, errlen, "[gnss] window %g s gives an unusable smoothing window at %g Hz",
                 scn->window, scn->raw_rate);
        return -1;
    }
    gc->raw = malloc((size_t)gc->n_raw * sizeof *gc->raw);
    ts = gc->raw ? truth_sim_new(scn, err, errlen) : NULL;
    if (!gc->raw || !ts) {
        if (!gc->raw) {
            snprintf(err, errlen, "out of memory");
        }
        return -1;
    }
    for (k = 0; k < gc->n_raw; ++k) {
        const double t = (double)(k * gc->step) / scn->imu_rate;
        if (truth_sim_at(ts, t, &te, err, errlen) != 0) {
            truth_sim_free(ts);
            return -1;
        }
        raw_gm = k == 0 ? scn->raw_gm_sigma * sim_rng_gauss(&rng)
                        : a * raw_gm + scn->raw_gm_sigma * sqrt(1.0 - a * a) * sim_rng_gauss(&rng);
        gc->raw[k] = te.r + (noise ? raw_gm + scn->raw_white * sim_rng_gauss(&rng) : 0.0);
        if (scn_in_gap(scn, t)) {
            gc->raw[k] = NAN;
        }
    }
    truth_sim_free(ts);
    return 0;
}

int gnss_chain_at(const gnss_chain *gc, long c, double out[3])
{
    int j;
    if (c - gc->half < 0 || c + gc->half >= gc->n_raw) {
        return -1;
    }
    out[0] = out[1] = out[2] = 0.0;
    for (j = -gc->half; j <= gc->half; ++j) {
        const double y = gc->raw[c + j];
        if (isnan(y)) {
            return -1;
        }
        out[0] += gc->w[0][j + gc->half] * y;
        out[1] += gc->w[1][j + gc->half] * y;
        out[2] += gc->w[2][j + gc->half] * y;
    }
    return 0;
}

void gnss_chain_free(gnss_chain *gc)
{
    free(gc->raw);
    gc->raw = NULL;
}

int gnss_pick_outliers(const scenario *scn, long n, long gnss_step, long **at, double **sign,
                       char *err, size_t errlen)
{
    const long n_gnss = (n + gnss_step - 1) / gnss_step;
    sim_rng rng;
    long count = 0;
    sim_rng_seed(&rng, scn->seed, 11);
    *at = malloc((size_t)scn->outliers * sizeof **at);
    *sign = malloc((size_t)scn->outliers * sizeof **sign);
    if (!*at || !*sign || n_gnss < 20 + scn->outliers) {
        snprintf(err, errlen, "[gnss] outliers: too many for %ld GNSS epochs", n_gnss);
        return -1;
    }
    while (count < scn->outliers) {
        const long pick = 10 + (long)(sim_rng_uniform(&rng) * (double)(n_gnss - 10));
        long j;
        int dup = 0;
        for (j = 0; j < count; ++j) {
            dup |= (*at)[j] == pick * gnss_step;
        }
        if (!dup) {
            (*sign)[count] = sim_rng_uniform(&rng) < 0.5 ? -1.0 : 1.0;
            (*at)[count++] = pick * gnss_step;
        }
    }
    return 0;
}
