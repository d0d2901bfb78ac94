/* The flight filter behind the caller's opaque storage (gis_filter.h): what every scheme
 * shares, and each scheme's own mechanisation state. Private to the library: the caller
 * sees only the storage and the accessors of gis_filter.h. */
#ifndef GIS_FILTER_IMPL_H
#define GIS_FILTER_IMPL_H

#include "gis/gis_filter.h"
#include "gis/gis_lag.h"
#include "gis_errmodel.h"
#include "gis_ins.h"
#include "gis_kalman.h"
#include "gis_predict2d.h"

/* dalembert-2d: the 2D-INS and the vertical channel that carries r through GNSS gaps and
 * between the fixes of a lower rate (docs/design.md §3). */
typedef struct {
    gis_real x[GIS_INS2_N]; /* q1 q2 (m), p1 p2 (m/s), indexed by GIS_INS2_* */
    gis_real r;             /* m, radius of the vertical channel */
    gis_real rdot;          /* m/s, its rate */
    gis_real rddot;         /* m/s², the last r̈ it used */
} gis_ins2d_state;

/* radius-3d: the 3D-INS. */
typedef struct {
    gis_real x[GIS_INS3_N]; /* q1 q2 q3 (m), p1 p2 p3 (m/s), indexed by GIS_INS3_* */
} gis_ins3d_state;

typedef struct {
    gis_config cfg;
    gis_kf kf;
    int initialised;
    gis_time t_prev;        /* s */
    gis_time t_start;       /* s, epoch of (re)initialisation */
    gis_ins_sample prev;    /* mechanisation inputs of the previous epoch */
    gis_real w_prev[3];     /* rad/s */
    gis_real dw_est[3];     /* rad/s², low-passed difference of ω */
    union {
        gis_ins2d_state d2; /* dalembert-2d */
        gis_ins3d_state d3; /* radius-3d */
    } ins;                  /* the scheme's mechanisation, read by its module only */
    gis_real sin_lat;       /* of the last GNSS latitude */
    gis_real cos_lat;
    gis_real lat_anchor;    /* rad, where sin and cos were last taken exactly */
    gis_real sin_anchor;
    gis_real cos_anchor;
    gis_real speed;         /* m/s, along-track ground speed */
    int rejects_in_row;     /* consecutive gated updates */
    gis_real correction[6]; /* closed-loop correction applied this epoch to q1 q2 q3 p1 p2
                               p3 (m, m/s; δx units: subtracted), for telemetry */
    gis_errmodel_point point; /* scratch: linearisation point of this epoch */
    int block_predict;        /* 1: the prediction in block form (gis_predict2d.h) */
    gis_predict2d model2d;    /* then this epoch's Φ and Q in that form */
    gis_matrix work_a;        /* scratch of the general prediction: system matrix */
    gis_matrix work_phi;      /* its transition */
    gis_matrix work_q;        /* its process noise */
    gis_matrix work;          /* its scratch */
} gis_filter_impl;

/* The implementation in the caller's storage: the storage is a union of the widest
 * members (gis_filter.h), so its alignment serves every member here, and its size is held
 * to this struct's at compile time (gis_filter.c). Only the library's code reads it. */
static inline gis_filter_impl *gis_impl(gis_filter *filter)
{
    return (gis_filter_impl *)(void *)filter;
}

static inline const gis_filter_impl *gis_impl_const(const gis_filter *filter)
{
    return (const gis_filter_impl *)(const void *)filter;
}

/* gis_filter_step with the fixed-lag smoother's share of the epoch (gis_lag.c calls it;
 * lag not NULL): its snapshots moved at the prediction, at every accepted update and at
 * the conditioning, and closed at a restart. */
gis_status gis_filter_step_lagged(gis_filter *filter, gis_lag *lag, const gis_input *in,
                                  gis_output *out);

#endif
