/* The verdict on a line that `gis run --qc TARGET` gives at its end (README "Quality
 * control of a line"), and the warning every run gives when the innovations contradict the
 * configuration: the text of the flight library's in-flight quality control
 * (gis/gis_qc.h), whose numbers and limits they are. The host adds only the receiver's
 * quality classes (gnss_feed.h), which the library cannot see.
 *
 * With --lag the σ of the lagged estimate is judged against the target (RE-FLY when its
 * mean is above it): with a configuration learned on a previous line it states the error
 * to within a factor 1.5 on the realistic lines (mean normalised squared error 0.45-2.3).
 * Without --lag the causal σ is reported and not judged: with the flight profile it states
 * some 5× its error (24 mGal against 4.3), so it cannot say whether a line meets a
 * target. */
#ifndef GIS_HOST_LINE_QC_H
#define GIS_HOST_LINE_QC_H

#include <stddef.h>

#include "gis/gis_qc.h"
#include "gnss_feed.h"

/* The library's default limits (gis_qc_default_config) with the target σ of g3 (mGal, 0:
 * none) into qc. 0, or −1 for a target the library refuses. */
int line_qc_init(gis_qc *qc, double target_mgal);

/* The receiver's quality classes (counts, NULL without a GNSS solution) into qc, once, at
 * the line's end. */
void line_qc_fixes(gis_qc *qc, const gnss_counts *counts);

/* The warning's sentence when some innovation window was far from 1 (1, text set; t_first
 * the run's time of the first epoch, s, for the windows' starts), 0 otherwise (text ""). */
int line_qc_nis_warning(const gis_qc_report *rep, double window_s, double t_first, char *text,
                        size_t len);

/* The verdict: 1 RE-FLY, 0 GOOD, with one line of text (the verdict, its reasons, then
 * every number; times in the run's seconds from t_first, the first epoch's; lag_s the
 * smoother's lag, s, stated beside its σ). */
int line_qc_verdict(const gis_qc *qc, const gis_qc_report *rep, double t_first, double lag_s,
                    char *text, size_t len);

#endif
