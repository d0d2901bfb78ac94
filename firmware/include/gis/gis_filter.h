/* The flight filter: the API a flight computer calls epoch by epoch.
 *
 * All memory is the caller's: one gis_filter object (GIS_FILTER_BYTES, below; README
 * states it for both precisions, held to the build by a test), most of it scratch; the
 * library has no heap, no stdio and no mutable globals. The object is opaque storage: only
 * the library reads it, and the accessors below give what a caller or a smoother needs.
 * Every call returns a status;
 * a refused epoch (non-finite or out-of-range input, bad time step) leaves the filter
 * exactly as it was, so the caller can skip the sample and go on. */
#ifndef GIS_FILTER_H
#define GIS_FILTER_H

#include <stdint.h>

#include "gis_config.h"
#include "gis_real.h"
#include "gis_state.h"
#include "gis_status.h"
#include "gis_time.h"

/* Accepted ranges of the inputs (beyond them an input is refused with GIS_ERR_RANGE). */
#define GIS_MAX_SPECIFIC_FORCE 100.0 /* m/s², per component */
#define GIS_MAX_RATE 0.01            /* rad/s: a level platform turns with the transport
                                        and Earth rates only, ~1e-4 rad/s */
#define GIS_MAX_RATE_DERIVATIVE 1e-3 /* rad/s² */
#define GIS_MIN_RADIUS 6.0e6         /* m */
#define GIS_MAX_RADIUS 6.6e6         /* m */
#define GIS_MAX_RDOT 500.0           /* m/s */
#define GIS_MAX_RDDOT 100.0          /* m/s² */
#define GIS_MAX_RADIUS_SIGMA 1000.0  /* m, largest per-epoch σ of r̃ */
#define GIS_MAX_VH 2000.0            /* m/s, per component of vh (inertial: the Earth's
                                        465 m/s at the equator, plus the vehicle's) */

/* Measured inputs of one epoch (docs/design.md §7, gis-stream/1). */
typedef struct {
    gis_time t;       /* s, strictly increasing (whole seconds + fraction, gis_time.h) */
    gis_real f[3];    /* m/s², specific force, platform axes E N U */
    gis_real w[3];    /* rad/s, absolute angular rate of the platform */
    gis_real dw[3];   /* rad/s², its derivative (used when has_dw) */
    int has_dw;       /* 0: ω̇ is formed from successive ω */
    int has_gnss;     /* 0: no GNSS this epoch; r, rdot, rddot, lat are ignored */
    gis_real r;       /* m, GNSS geocentric radius */
    gis_real rdot;    /* m/s, its smoothed rate */
    gis_real rddot;   /* m/s², its smoothed second derivative */
    gis_real lat;     /* rad, geocentric latitude */
    gis_real r_sigma; /* m, σ of the white error of this epoch's r̃ (a GNSS solution's
                         sdu); 0: the configuration's radius_sigma */
    gis_real vh[2];   /* m/s, GNSS horizontal velocity, inertial, along the platform's E and N
                         axes (p1, p2 of docs/design.md §2; used when has_vh and has_gnss) */
    int has_vh;       /* 1: vh is given and the configuration's gnss_vh_sigma > 0 applies it */
} gis_input;

/* Per-epoch flags (bit set). */
#define GIS_FLAG_GNSS 0x01u      /* GNSS was present */
#define GIS_FLAG_UPDATED 0x02u   /* the measurement update was applied */
#define GIS_FLAG_GATED 0x04u     /* the update was rejected by the innovation gate */
#define GIS_FLAG_REFUSED 0x08u   /* the update was refused (covariance safeguard) */
#define GIS_FLAG_FORCED 0x10u    /* applied beyond the gate after too many rejections */
#define GIS_FLAG_INIT 0x20u      /* this epoch initialised the filter */
#define GIS_FLAG_SKIPPED 0x40u   /* the epoch was refused (set by the caller on error) */

typedef struct {
    gis_time t;                /* s, the input's epoch */
    gis_real g[3];             /* m/s², anomaly estimate g1 g2 g3 (g1, g2 = 0 if frozen) */
    gis_real g_sigma[3];       /* m/s², their standard deviations */
    gis_real f3;               /* m/s², vertical accelerometer error estimate */
    gis_real f3_sigma;         /* m/s² */
    gis_real q[3];             /* m, corrected INS position (q1 q2: horizontal offset of
                                  the platform's y3 axis from the radius; q3: radius) */
    gis_real q_sigma[3];       /* m, σ of the position errors δq (0 if inhibited) */
    gis_real p[3];             /* m/s, corrected specific momentum */
    gis_real p_sigma[3];       /* m/s, σ of δp (0 if inhibited) */
    gis_real tilt[2];          /* rad, platform tilts q1/r, q2/r */
    gis_real innovation;       /* m/s² (dalembert-2d) or m (radius-3d); 0 without GNSS */
    gis_real innovation_sigma; /* same unit, √S */
    gis_real nis;              /* normalised innovation squared y²/S; −1 without update */
    gis_real vh_innovation[2]; /* m/s, innovations of the GNSS horizontal velocity update
                                  (E, N; docs/design.md §11b); 0 where none was made */
    gis_real vh_innovation_sigma[2]; /* m/s, their √S; 0: no velocity update on that axis
                                        (a gated one is reported: |y| > gate_sigma·√S) */
    unsigned flags;            /* GIS_FLAG_* */
} gis_output;

/* Bytes of one filter in this build (precision and state layout), the implementation's
 * size to within 16 bytes: gis_filter.c fails to compile if it no longer fits or has
 * grown apart. */
#ifdef GIS_SINGLE_PRECISION
#ifdef GIS_G3_SLOPE_STATE
#define GIS_FILTER_BYTES 3688u
#else
#define GIS_FILTER_BYTES 3176u
#endif
#else
#ifdef GIS_G3_SLOPE_STATE
#define GIS_FILTER_BYTES 7280u
#else
#define GIS_FILTER_BYTES 6248u
#endif
#endif

/* One storage word: aligned for every member of the implementation. */
typedef union {
    gis_real real;
    int64_t whole;
} gis_filter_word;

/* The filter's storage: allocate it (static, on the stack of the task that owns the
 * filter, or in a pool), give it to gis_filter_init, and never read or write it. */
typedef struct {
    gis_filter_word storage[(GIS_FILTER_BYTES + sizeof(gis_filter_word) - 1u) /
                            sizeof(gis_filter_word)];
} gis_filter;

/* Prepare filter with cfg (copied). GIS_ERR_CONFIG leaves filter untouched. */
gis_status gis_filter_init(gis_filter *filter, const gis_config *cfg);

/* Process one epoch: mechanise from the previous epoch, predict the covariance, apply
 * the scheme's measurement when GNSS is present, correct the mechanisation (closed loop)
 * and write the estimate to out. On any status other than GIS_OK the filter is unchanged
 * (GIS_ERR_NUMERIC excepted: the filter then restarts at the next GNSS epoch). */
gis_status gis_filter_step(gis_filter *filter, const gis_input *in, gis_output *out);

/* What the last successful gis_filter_step used and did, for a fixed-interval smoother
 * outside the library (the host's RTS): the transition Φ and the process noise Q of the
 * prediction into that epoch (not meaningful at an epoch flagged GIS_FLAG_INIT, which has
 * no prediction), and the closed-loop correction applied to the mechanisation at it
 * (m, m/s, subtracted from q1 q2 q3 p1 p2 p3). Written out on the whole layout here, not
 * in the step, which keeps the 2D scheme's model in block form (gis_predict2d.h). */
typedef struct {
    gis_matrix phi;         /* 1, state layout of gis_state.h */
    gis_matrix q;           /* state units squared */
    gis_real correction[6]; /* m, m, m, m/s, m/s, m/s */
} gis_filter_model;

void gis_filter_last_model(const gis_filter *filter, gis_filter_model *model);

/* The error state after the last step, for a smoother, a test or telemetry. */
typedef struct {
    gis_real x[GIS_NX];           /* error-state estimate, units of gis_state.h (the
                                     kinematic part is 0 after the closed-loop correction) */
    gis_matrix p;                 /* its covariance, products of those units */
    unsigned char active[GIS_NX]; /* 1: estimated; 0: inhibited (its row and column 0) */
    int initialised;              /* 0 before the first GNSS epoch and after a restart */
    gis_time t_last;              /* s, the last accepted epoch (when initialised) */
} gis_filter_state;

void gis_filter_get_state(const gis_filter *filter, gis_filter_state *state);

/* Which states a configuration estimates (1) or inhibits (0): the scheme's kinematic
 * states, the anomaly model's and the GNSS error's. GIS_ERR_CONFIG for an unknown scheme. */
gis_status gis_filter_active_states(const gis_config *cfg, unsigned char active[GIS_NX]);

#endif
