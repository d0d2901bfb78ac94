#include "line_qc.h"

#include <math.h>
#include <stdio.h>

void line_qc_init(line_qc *qc, double target_mgal)
{
    qc->target_mgal = target_mgal;
    qc->tried = 0;
    qc->gated = 0;
    qc->t_first = 0.0;
    qc->t_last = 0.0;
    qc->last_update_t = 0.0;
    qc->longest_outage = 0.0;
    qc->outage_from = 0.0;
    qc->sigma_sum = 0.0;
    qc->sigma_n = 0;
    qc->lag_sigma_sum = 0.0;
    qc->lag_sigma_max = 0.0;
    qc->lag_n = 0;
    qc->lag_s = 0.0;
    qc->started = 0;
}

void line_qc_lag(line_qc *qc, double lag_s, double sigma_mgal)
{
    qc->lag_s = lag_s;
    qc->lag_sigma_sum += sigma_mgal;
    qc->lag_sigma_max = sigma_mgal > qc->lag_sigma_max ? sigma_mgal : qc->lag_sigma_max;
    qc->lag_n += 1;
}

static void outage_until(line_qc *qc, double t)
{
    if (t - qc->last_update_t > qc->longest_outage) {
        qc->longest_outage = t - qc->last_update_t;
        qc->outage_from = qc->last_update_t;
    }
}

void line_qc_epoch(line_qc *qc, double t, const gis_output *out)
{
    if (!qc->started) {
        qc->started = 1;
        qc->t_first = t;
        qc->last_update_t = t;
    }
    qc->t_last = t;
    if (out->flags & (GIS_FLAG_UPDATED | GIS_FLAG_GATED)) {
        qc->tried += 1;
        qc->gated += (out->flags & GIS_FLAG_GATED) != 0;
    }
    if (out->flags & GIS_FLAG_UPDATED) {
        outage_until(qc, t);
        qc->last_update_t = t;
    }
    if (t - qc->t_first >= QC_SETTLE_S && out->g_sigma[2] > 0.0) {
        qc->sigma_sum += 1e5 * (double)out->g_sigma[2];
        qc->sigma_n += 1;
    }
}

int line_qc_verdict(const line_qc *qc, const nis_watch *nis, const gnss_counts *counts,
                    char *text, size_t len)
{
    char why[600];
    size_t w = 0;
    const double gated = qc->tried > 0 ? (double)qc->gated / (double)qc->tried : 0.0;
    const long used = counts ? counts->used_fix + counts->used_float : 0;
    const double floats = used > 0 ? (double)counts->used_float / (double)used : 0.0;
    const double sigma = qc->sigma_n > 0 ? qc->sigma_sum / (double)qc->sigma_n : NAN;
    const double lag_sigma = qc->lag_n > 0 ? qc->lag_sigma_sum / (double)qc->lag_n : NAN;
    char judged[200];
    line_qc end = *qc;
    int k;
    outage_until(&end, end.t_last); /* a line that ends in an outage */
    why[0] = '\0';
    if (qc->tried == 0) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; no GNSS update");
    }
    for (k = 0; k < NIS_KINDS && w < sizeof why; ++k) {
        if (nis->far[k] > 0) {
            w += (size_t)snprintf(why + w, sizeof why - w, "; %s NIS far from 1 in %d of %d "
                                  "windows", k == NIS_RADIUS ? "radius" : "velocity",
                                  nis->far[k], nis->windows[k]);
        }
    }
    if (gated > QC_MAX_GATED_FRACTION && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; %.1f %% of the updates gated (limit "
                              "%.0f %%)", 100.0 * gated, 100.0 * QC_MAX_GATED_FRACTION);
    }
    if (end.longest_outage > QC_MAX_OUTAGE_S && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; %.0f s without a GNSS update from "
                              "t = %.0f s (limit %.0f s)", end.longest_outage, end.outage_from,
                              QC_MAX_OUTAGE_S);
    }
    if (floats > QC_MAX_FLOAT_FRACTION && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; %.1f %% float fixes (limit %.0f %%)",
                              100.0 * floats, 100.0 * QC_MAX_FLOAT_FRACTION);
    }
    if (qc->lag_n > 0 && lag_sigma > qc->target_mgal && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; sigma of the lagged dg %.3g mGal "
                              "above the target %.3g", lag_sigma, qc->target_mgal);
    }
    char worst[NIS_KINDS][32];
    for (k = 0; k < NIS_KINDS; ++k) {
        if (nis->windows[k] > 0) {
            snprintf(worst[k], sizeof worst[k], "%.3g", nis->worst[k]);
        } else {
            snprintf(worst[k], sizeof worst[k], "none");
        }
    }
    if (qc->lag_n > 0) {
        snprintf(judged, sizeof judged, "sigma of dg lagged %.0f s (mean of %ld) %.3g mGal, "
                 "largest %.3g, target %.3g (judged); ", qc->lag_s, qc->lag_n, lag_sigma,
                 qc->lag_sigma_max, qc->target_mgal);
    } else {
        judged[0] = '\0';
    }
    snprintf(text, len, "%s%s%s | %ssigma of g3 (causal, mean after %.0f s) %.3g mGal, target "
             "%.3g (not judged: the causal sigma is not the error); worst window NIS radius %s, velocity %s; gated %ld of %ld updates; "
             "longest time without an update %.1f s; fixes used %ld (float %ld), rejected %ld",
             w > 0 ? "RE-FLY" : "GOOD", w > 0 ? ": " : "", w > 0 ? why + 2 : "", judged, QC_SETTLE_S,
             sigma, qc->target_mgal, worst[NIS_RADIUS], worst[NIS_VELOCITY],
             qc->gated, qc->tried, end.longest_outage, used, counts ? counts->used_float : 0L,
             counts ? counts->rej_quality + counts->rej_sdu : 0L);
    return w > 0;
}
