/* The verdict on a line that `gis run --qc TARGET` gives at its end (README "Quality
 * control of a line"), from what the flight filter knows while the line is flown: its
 * innovations over windows of minutes (nis_watch.h), the updates it gated, the longest
 * stretch without a GNSS update and the solution's quality classes. RE-FLY when any of
 * them is beyond its limit; GOOD otherwise. With --lag the σ of the lagged estimate is
 * judged against the target too (RE-FLY when its mean is above it): with a configuration
 * learned on a previous line it states the error to within a factor 1.5 on the realistic
 * lines (mean normalised squared error 0.45-2.3). Without --lag the causal σ is reported
 * and not judged: with the flight profile it states some 5× its error (24 mGal against
 * 4.3), so it cannot say whether a line meets a target. */
#ifndef GIS_HOST_LINE_QC_H
#define GIS_HOST_LINE_QC_H

#include <stddef.h>

#include "gis/gis_filter.h"
#include "gnss_feed.h"
#include "nis_watch.h"

/* Limits of a GOOD line. A clean realistic line gates 0.1 % of its updates, has no
 * outage beyond its fix interval and 3 % float fixes (a 100 s float interval in an
 * hour). */
#define QC_MAX_GATED_FRACTION 0.02 /* of the GNSS updates tried */
#define QC_MAX_OUTAGE_S 30.0       /* s without an applied update: 1.7 km at 55 m/s, a
                                      quarter of the shortest wavelength resolved */
#define QC_MAX_FLOAT_FRACTION 0.05 /* of the fixes used */
#define QC_SETTLE_S 120.0          /* s from the start before σ is averaged */

typedef struct {
    double target_mgal;    /* mGal, the σ of g3 the operator asks for */
    long tried, gated;     /* GNSS updates tried (applied or gated), of them gated */
    double t_first;        /* s, first epoch */
    double t_last;         /* s, last epoch */
    double last_update_t;  /* s, the last applied update (t_first before any) */
    double longest_outage; /* s */
    double outage_from;    /* s, its start */
    double sigma_sum;      /* Σ σ(g3) in mGal after QC_SETTLE_S */
    long sigma_n;
    double lag_sigma_sum;  /* Σ σ of the lagged dg (mGal), given out at the full lag */
    double lag_sigma_max;  /* mGal, the largest of them */
    long lag_n;
    double lag_s;          /* s, their lag (0: no --lag) */
    int started;
} line_qc;

void line_qc_init(line_qc *qc, double target_mgal);

/* One epoch of the filter at t (s) with its output. */
void line_qc_epoch(line_qc *qc, double t, const gis_output *out);

/* --lag: one lagged estimate given out at the full lag lag_s (s), with σ in mGal. */
void line_qc_lag(line_qc *qc, double lag_s, double sigma_mgal);

/* The verdict: 1 RE-FLY, 0 GOOD, with one line of text (the verdict, its reasons, then
 * every number). counts (NULL: no GNSS solution) are the solution's quality classes. */
int line_qc_verdict(const line_qc *qc, const nis_watch *nis, const gnss_counts *counts,
                    char *text, size_t len);

#endif
