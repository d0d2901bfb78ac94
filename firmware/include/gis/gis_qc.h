/* In-flight quality control of a line (docs/design.md §7d): the numbers an operator acts on
 * before landing, gathered from the filter's own output at every epoch, and the verdict
 * they give.
 *
 * - the innovations over windows of minutes: the mean normalised innovation squared (NIS,
 *   y²/S) of the GNSS radius and of the GNSS horizontal velocity per window; a filter told
 *   the truth averages 1, a window far from it says the configuration (a stated noise, the
 *   solution's σ) is not this line's;
 * - the updates tried and, of them, gated;
 * - the longest time without an applied update;
 * - the receiver's fixes by quality class (the integrator counts them: the library sees
 *   only the measurements it is given);
 * - with a fixed-lag smoother (gis_lag.h), the σ of the lagged g3 against a target: its σ
 *   given the filter's f3 (g3_sigma_tied), since the line's constant offset (the vertical
 *   accelerometer's bias, tens of mGal for a real IMU) is what a survey's ties remove.
 *
 * All memory is the caller's (one gis_qc); no heap, no stdio, no mutable globals; nothing
 * loops over the line: every call is a fixed number of operations. */
#ifndef GIS_QC_H
#define GIS_QC_H

#include "gis_filter.h"
#include "gis_lag.h"
#include "gis_real.h"
#include "gis_status.h"
#include "gis_time.h"

/* The kinds of innovation watched. */
#define GIS_QC_RADIUS 0   /* the scheme's GNSS measurement (its NIS in gis_output) */
#define GIS_QC_VELOCITY 1 /* the GNSS horizontal velocity, both axes */
#define GIS_QC_KINDS 2

/* Reasons of a RE-FLY verdict (gis_qc_report.reasons; 0: GOOD). */
#define GIS_QC_NO_UPDATE 0x01u     /* no GNSS update was tried */
#define GIS_QC_NIS_RADIUS 0x02u    /* a window of the radius's NIS far from 1 */
#define GIS_QC_NIS_VELOCITY 0x04u  /* a window of the velocity's NIS far above 1 */
#define GIS_QC_GATED 0x08u         /* more of the updates gated than max_gated_fraction */
#define GIS_QC_OUTAGE 0x10u        /* longer without an applied update than max_outage_s */
#define GIS_QC_FLOAT 0x20u         /* more float fixes than max_float_fraction */
#define GIS_QC_LAG_SIGMA 0x40u     /* the lagged g3's mean σ given f3 above target_sigma */

typedef struct {
    gis_real window_s;           /* s, length of an innovation window, > 0 (300: minutes,
                                    as a sensor's noise shows over a Schuler loop) */
    long window_min_n;           /* innovations a window needs to be judged, ≥ 1 (30: the χ²
                                    mean of 30 values has a 99.9 % upper bound of 1.86) */
    gis_real nis_far;            /* a window's mean NIS above nis_far or (radius only) below
                                    1/nis_far is far from 1, > 1 (2) */
    gis_real max_gated_fraction; /* of the updates tried, in [0, 1] (0.02) */
    gis_real max_outage_s;       /* s without an applied update, > 0 (30: 1.7 km at 55 m/s,
                                    a quarter of the shortest wavelength resolved) */
    gis_real max_float_fraction; /* of the fixes used, in [0, 1] (0.05) */
    gis_real settle_s;           /* s from the first epoch before σ(g3) is averaged, ≥ 0 */
    gis_real target_sigma;       /* m/s², the σ of the lagged g3 given f3 asked for; 0: not
                                    judged */
} gis_qc_config;

/* One kind of innovation's windows. */
typedef struct {
    gis_real sum;     /* Σ y²/S in the current window (dimensionless) */
    long n;           /* innovations in it */
    int windows;      /* windows judged */
    int far;          /* of them, far from 1 */
    gis_real worst;   /* the judged window's mean NIS furthest from 1 (in ratio; the
                         velocity's: the highest); 1 (radius) or 0 (velocity) before any */
    gis_time worst_t; /* s, that window's start */
} gis_qc_nis;

/* The state (the library's; read it through gis_qc_report_now). */
typedef struct {
    gis_qc_config cfg;
    int started;             /* 1 after the first epoch */
    gis_time t_first;        /* s, first epoch */
    gis_time t_last;         /* s, last epoch */
    gis_time window_t;       /* s, start of the current innovation window */
    gis_qc_nis nis[GIS_QC_KINDS];
    long tried;              /* GNSS updates tried (applied or gated) */
    long gated;              /* of them, gated */
    gis_time last_update_t;  /* s, the last applied update (t_first before any) */
    gis_real longest_outage; /* s, the longest time between applied updates so far */
    gis_time outage_from;    /* s, its start */
    gis_real sigma_sum;      /* m/s², Σ σ(g3) of the causal estimate after settle_s */
    long sigma_n;
    gis_real lag_sigma_sum;  /* m/s², Σ σ given f3 of the lagged g3 given out at the full lag */
    gis_real lag_sigma_max;  /* m/s² */
    long lag_n;
    long fixes_fixed;        /* receiver fixes used at full weight (RTKLIB Q 1 or 6) */
    long fixes_float;        /* used down-weighted (Q 2) */
    long fixes_rejected;     /* not used (quality class or σ) */
} gis_qc;

/* The numbers, at any moment of the line, and the verdict. */
typedef struct {
    unsigned reasons;             /* GIS_QC_* bits; 0: GOOD */
    int windows[GIS_QC_KINDS];    /* innovation windows judged (the current one with them
                                     once it holds window_min_n) */
    int far[GIS_QC_KINDS];        /* of them, far from 1 */
    gis_real worst[GIS_QC_KINDS]; /* the mean NIS of the window furthest from 1 */
    gis_real worst_from_s[GIS_QC_KINDS]; /* s after the first epoch, that window's start */
    long tried;                   /* GNSS updates tried */
    long gated;                   /* of them, gated */
    gis_real gated_fraction;      /* gated / tried (0 before any) */
    gis_real longest_outage_s;    /* s, the longest time without an applied update, the one
                                     running at the last epoch included */
    gis_real outage_from_s;       /* s after the first epoch, its start */
    long fixes_used;              /* fixed + float */
    long fixes_float;
    long fixes_rejected;
    gis_real float_fraction;      /* float / used (0 before any) */
    gis_real sigma_mean;          /* m/s², mean σ of the causal g3 after settle_s; −1: none.
                                     Reported, not judged: the causal σ is not the error */
    gis_real lag_sigma_mean;      /* m/s², mean σ given f3 of the lagged g3; −1: none */
    gis_real lag_sigma_max;       /* m/s² */
    long lag_n;                   /* lagged estimates given out at the full lag */
    gis_real duration_s;          /* s, first to last epoch */
} gis_qc_report;

/* The limits stated in gis_qc_config's comments, target_sigma 0. */
void gis_qc_default_config(gis_qc_config *cfg);

/* Prepare qc with cfg (copied). GIS_ERR_CONFIG (qc untouched) for a limit out of its
 * stated range. */
gis_status gis_qc_init(gis_qc *qc, const gis_qc_config *cfg);

/* One epoch of the filter with its output (a gis_filter_step or gis_lag_step that returned
 * GIS_OK), in time order. GIS_ERR_TIME (nothing changes) for an epoch before the last one
 * or an invalid time. */
gis_status gis_qc_epoch(gis_qc *qc, const gis_output *out);

/* With a fixed-lag smoother: its output at the epoch. An estimate given out at the full lag
 * counts towards the lagged σ; a closed one (a stretch before a restart, younger than the
 * lag) or none changes nothing. */
gis_status gis_qc_lag(gis_qc *qc, const gis_lag_output *lo);

/* The receiver's fixes, as the integrator classifies them: counts added (each ≥ 0,
 * GIS_ERR_RANGE otherwise). */
gis_status gis_qc_fixes(gis_qc *qc, long fixed, long floating, long rejected);

/* The numbers and the verdict now (the line so far; at its end, the line's). */
gis_status gis_qc_report_now(const gis_qc *qc, gis_qc_report *rep);

#endif
