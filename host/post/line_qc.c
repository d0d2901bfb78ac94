#include "line_qc.h"

#include <math.h>
#include <stdio.h>

#define MGAL 1e5 /* mGal per m/s² */

int line_qc_init(gis_qc *qc, double target_mgal)
{
    gis_qc_config cfg;
    gis_qc_default_config(&cfg);
    cfg.target_sigma = (gis_real)(target_mgal / MGAL);
    return gis_qc_init(qc, &cfg) == GIS_OK ? 0 : -1;
}

void line_qc_fixes(gis_qc *qc, const gnss_counts *counts)
{
    if (counts != NULL) {
        (void)gis_qc_fixes(qc, counts->used_fix, counts->used_float,
                           counts->rej_quality + counts->rej_sdu);
    }
}

int line_qc_nis_warning(const gis_qc_report *rep, double window_s, double t_first, char *text,
                        size_t len)
{
    static const char *const names[GIS_QC_KINDS] = {"GNSS radius", "GNSS horizontal velocity"};
    size_t n = 0;
    int k;
    text[0] = '\0';
    for (k = 0; k < GIS_QC_KINDS; ++k) {
        if (rep->far[k] == 0 || n >= len) {
            continue;
        }
        n += (size_t)snprintf(text + n, len - n, "%s%s innovations: mean NIS far from 1 in %d of "
                              "%d windows of %.0f s (worst %.3g, from t = %.0f s)",
                              n ? "; " : "", names[k], rep->far[k], rep->windows[k], window_s,
                              (double)rep->worst[k], t_first + (double)rep->worst_from_s[k]);
    }
    return n > 0;
}

int line_qc_verdict(const gis_qc *qc, const gis_qc_report *rep, double t_first, double lag_s,
                    char *text, size_t len)
{
    const gis_qc_config *cfg = &qc->cfg;
    const unsigned why_bits = rep->reasons;
    const double target = MGAL * (double)cfg->target_sigma;
    const double sigma = rep->sigma_mean >= 0 ? MGAL * (double)rep->sigma_mean : NAN;
    const double lag_sigma = MGAL * (double)rep->lag_sigma_mean;
    char why[600];
    char judged[200];
    char worst[GIS_QC_KINDS][32];
    size_t w = 0;
    int k;
    why[0] = '\0';
    if (why_bits & GIS_QC_NO_UPDATE) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; no GNSS update");
    }
    for (k = 0; k < GIS_QC_KINDS && w < sizeof why; ++k) {
        if (rep->far[k] > 0) {
            w += (size_t)snprintf(why + w, sizeof why - w, "; %s NIS far from 1 in %d of %d "
                                  "windows", k == GIS_QC_RADIUS ? "radius" : "velocity",
                                  rep->far[k], rep->windows[k]);
        }
    }
    if ((why_bits & GIS_QC_GATED) && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; %.1f %% of the updates gated (limit "
                              "%.0f %%)", 100.0 * (double)rep->gated_fraction,
                              100.0 * (double)cfg->max_gated_fraction);
    }
    if ((why_bits & GIS_QC_OUTAGE) && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; %.0f s without a GNSS update from "
                              "t = %.0f s (limit %.0f s)", (double)rep->longest_outage_s,
                              t_first + (double)rep->outage_from_s, (double)cfg->max_outage_s);
    }
    if ((why_bits & GIS_QC_FLOAT) && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; %.1f %% float fixes (limit %.0f %%)",
                              100.0 * (double)rep->float_fraction,
                              100.0 * (double)cfg->max_float_fraction);
    }
    if ((why_bits & GIS_QC_LAG_SIGMA) && w < sizeof why) {
        w += (size_t)snprintf(why + w, sizeof why - w, "; sigma of the lagged dg (the line's "
                              "offset apart) %.3g mGal above the target %.3g", lag_sigma, target);
    }
    for (k = 0; k < GIS_QC_KINDS; ++k) {
        if (rep->windows[k] > 0) {
            snprintf(worst[k], sizeof worst[k], "%.3g", (double)rep->worst[k]);
        } else {
            snprintf(worst[k], sizeof worst[k], "none");
        }
    }
    judged[0] = '\0';
    if (rep->lag_n > 0) {
        snprintf(judged, sizeof judged, "sigma of dg lagged %.0f s, the line's offset apart "
                 "(mean of %ld) %.3g mGal, largest %.3g, target %.3g (judged); ", lag_s,
                 rep->lag_n, lag_sigma,
                 MGAL * (double)rep->lag_sigma_max, target);
    }
    snprintf(text, len, "%s%s%s | %ssigma of g3 (causal, mean after %.0f s) %.3g mGal, target "
             "%.3g (not judged: the causal sigma is not the error); worst window NIS radius %s, "
             "velocity %s; gated %ld of %ld updates; longest time without an update %.1f s; "
             "fixes used %ld (float %ld), rejected %ld",
             w > 0 ? "RE-FLY" : "GOOD", w > 0 ? ": " : "", w > 0 ? why + 2 : "", judged,
             (double)cfg->settle_s, sigma, target, worst[GIS_QC_RADIUS], worst[GIS_QC_VELOCITY],
             rep->gated, rep->tried, (double)rep->longest_outage_s, rep->fixes_used,
             rep->fixes_float, rep->fixes_rejected);
    return w > 0;
}
