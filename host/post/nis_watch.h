/* The filter's innovations watched over windows of minutes (README "Sensor noise from the
 * line"): the mean normalised innovation squared (NIS, y²/S) of the GNSS radius and of the
 * GNSS horizontal velocity per window, and a verdict when a window's mean is far from 1,
 * the value a filter told the truth averages. Such a window says the configuration (a
 * datasheet's noise, the solution's σ) contradicts the data. */
#ifndef GIS_HOST_NIS_WATCH_H
#define GIS_HOST_NIS_WATCH_H

#include <stddef.h>

#include "gis/gis_filter.h"

#define NIS_WATCH_WINDOW_S 300.0 /* s: minutes, as a sensor's noise shows over a Schuler loop */
/* a window is judged with at least this many innovations: the χ² mean of 30 values has a
 * 99.9 % upper bound of 1.86, so the factor NIS_WATCH_FAR beyond 1 is not chance */
#define NIS_WATCH_MIN_N 30
#define NIS_WATCH_FAR 2.0 /* a window's mean NIS above 2 or below 1/2 is far from 1 (the
                             velocity's: above 2 only, nis_watch.c) */

typedef enum { NIS_RADIUS, NIS_VELOCITY, NIS_KINDS } nis_kind;

typedef struct {
    double t_start;              /* s, of the current window */
    int started;
    double sum[NIS_KINDS];       /* Σ y²/S in the current window */
    long n[NIS_KINDS];           /* innovations in it */
    int windows[NIS_KINDS];      /* windows judged */
    int far[NIS_KINDS];          /* of them, far from 1 */
    double worst[NIS_KINDS];     /* the mean NIS of the window furthest from 1 (in ratio;
                                    the velocity's: the highest) */
    double worst_t[NIS_KINDS];   /* s, its start */
} nis_watch;

void nis_watch_init(nis_watch *w);

/* One epoch at t (s) with the filter's output: its applied radius update and velocity
 * updates (gated ones are the gate's business, not counted). */
void nis_watch_epoch(nis_watch *w, double t, const gis_output *out);

/* Close the last window (judged like the others if it holds NIS_WATCH_MIN_N). */
void nis_watch_finish(nis_watch *w);

/* 1 when some window was far from 1, with the sentence in text; 0 otherwise (text ""). */
int nis_watch_verdict(const nis_watch *w, char *text, size_t len);

#endif
