/* The GNSS columns of a simulated gis-stream/1 (r, ṙ, r̈ at the stream's GNSS epochs):
 * white errors on the exact values (the paper's assumption), or the raw-radius chain (a
 * raw radius at raw_rate with white and Gauss–Markov errors, smoothed by a centred
 * least-squares quadratic over the window), and gross r̈ outliers (scenario.h). */
#ifndef GIS_HOST_GNSS_STREAM_H
#define GIS_HOST_GNSS_STREAM_H

#include <stddef.h>

#include "scenario.h"
#include "sensor_sim.h"

typedef struct {
    long n_raw;
    long step;       /* IMU epochs per raw epoch */
    int half;        /* samples on each side of the centre */
    double *raw;     /* m, measured raw radius, NaN in gaps */
    double w[3][41 * 20 + 1]; /* weights giving r, ṙ, r̈ at the centre */
} gnss_chain;

/* 1 when t (s) is inside one of the scenario's GNSS gaps. */
int scn_in_gap(const scenario *s, double t);

/* The chain's raw radius over the whole line (its own truth integration): n IMU epochs.
 * 0 ok, -1 with a message. gc must be zeroed first; gnss_chain_free releases it. */
int gnss_chain_prepare(gnss_chain *gc, const scenario *scn, long n, int noise, char *err,
                       size_t errlen);

/* Smoothed r, ṙ, r̈ (m, m/s, m/s²) at raw index c; 0 ok, -1 when the window is incomplete
 * (line ends, gaps). */
int gnss_chain_at(const gnss_chain *gc, long c, double out[3]);

void gnss_chain_free(gnss_chain *gc);

/* The IMU epochs (multiples of gnss_step) that get a gross r̈ outlier and its sign, drawn
 * among the GNSS epochs of n IMU epochs: scn->outliers of them into *at and *sign
 * (malloc'd, the caller frees). 0 ok, -1 with a message. */
int gnss_pick_outliers(const scenario *scn, long n, long gnss_step, long **at, double **sign,
                       char *err, size_t errlen);

#endif
