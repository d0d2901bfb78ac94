/* The strapdown front end: an analytic platform (docs/design.md §11).
 *
 * A strapdown IMU is fixed to the airframe and gives body-frame increments: the angle
 * Δθ (rad) and the velocity Δv (m/s) integrated over each sample interval. The front end
 * keeps the body→platform attitude as a quaternion and turns the platform frame at the
 * absolute rate of the level frame computed from the navigation solution, so that its
 * output is exactly the flight filter's per-epoch input (gis_input): the specific force F
 * (m/s²) and the absolute rate ω (rad/s) in platform axes East, North, Up. The filter and
 * its measurement schemes are those of a physical platform; the gyro errors make the
 * analytic platform drift as they make a physical one drift.
 *
 * Body axes are x forward, y right, z down (frd); a flu log is turned into frd by the
 * caller (y → −y, z → −z).
 *
 * Sequence per epoch:
 *   1. gis_strapdown_step(fe, increment, nav, &in, &ready): the increment over
 *      [t(k−1), t(k)] and the navigation solution of the last filter output. While the
 *      front end aligns, ready is 0. After it, ready is 1 and in holds the platform input
 *      of epoch t(k−1): F there is the mean specific force of the two intervals beside
 *      that epoch, weighted to it (one epoch of latency buys a centred, second-order
 *      accurate F).
 *   2. The caller adds the GNSS of that epoch to in (with the lever arm of
 *      gis_strapdown_lever_up) and calls gis_filter_step.
 *   3. The filter's output is the next step's navigation solution (gis_strapdown_nav_from):
 *      its corrected momentum sets the platform rate, its horizontal position the levelling
 *      torque (the closed loop).
 *
 * No heap, no stdio, no mutable globals; every call returns a status and a refused call
 * leaves the front end unchanged. */
#ifndef GIS_STRAPDOWN_H
#define GIS_STRAPDOWN_H

#include "gis_filter.h"
#include "gis_real.h"
#include "gis_status.h"
#include "gis_time.h"

/* Accepted ranges of one increment (beyond them the step is refused with GIS_ERR_RANGE). */
#define GIS_SD_MAX_DTHETA 1.0   /* rad per interval: more is not one IMU sample */
#define GIS_SD_MAX_DV 50.0      /* m/s per interval */
#define GIS_SD_MAX_SPEED 3000.0 /* m/s, each component of nav.p: an aircraft's or a ship's
                                   inertial velocity, the Earth's 465 m/s included */
#define GIS_SD_MAX_OFFSET 1e5   /* m, nav.q1, q2: a tilt of 0.016 rad (0.9°) times r, far
                                   beyond what the filter's levelling leaves */
#define GIS_SD_MAX_ALIGN_S 3600.0 /* s, longest alignment window */
#define GIS_SD_MIN_DT_S 1e-6    /* s, shortest sample interval (a 1 MHz IMU): F = Δv/dt */
#define GIS_SD_MIN_LEVEL_TAU_S 1.0 /* s, fastest levelling: the filter's position is an
                                     epoch old, and a faster loop would ring on it */
#define GIS_SD_MAX_AID_WINDOW_S 600.0 /* s, longest heading-aid window */
#define GIS_SD_AID_MIN_DV 1.0   /* m/s: a window whose integrated horizontal acceleration is
                                   smaller says nothing of the heading (straight flight) */
#define GIS_SD_AID_JERK_TAU_S 0.25 /* s, each of the two lags the horizontal jerk is
                                       estimated through (its noise: 1e-3 m/s³ from a
                                       navigation-grade accelerometer at 100 Hz) */
#define GIS_SD_AID_GATE 5.0     /* a window's heading error beyond this many σ of what is
                                   expected (the error left and the window's own σ) is a
                                   GNSS velocity fault, not a heading error: not used */

/* How the heading is found at the end of the alignment window. */
typedef enum {
    GIS_SD_HEADING_GIVEN = 0,  /* nav.heading at the end of the window (GNSS track in
                                  straight flight, a dual-antenna receiver, a survey mark) */
    GIS_SD_HEADING_GYROCOMPASS = 1 /* from the gyros' view of the Earth rate: static only,
                                      navigation-grade gyros (0.002 °/h bias: 0.015° at 45°) */
} gis_sd_heading;

typedef struct {
    gis_real align_s;       /* s, alignment window (coarse levelling and heading), > 0 */
    gis_sd_heading heading; /* heading source at the end of the window */
    gis_real level_tau_s;   /* s, time constant of the levelling torque from the filter's
                               horizontal position (docs/design.md §11); 0: no levelling,
                               else ≥ GIS_SD_MIN_LEVEL_TAU_S */
    gis_real aid_window_s;  /* s, window of the in-flight heading aid (docs/design.md §11c):
                               the GNSS horizontal velocity's change over it against the
                               front end's integrated acceleration; 0: no aid, else in
                               (0, GIS_SD_MAX_AID_WINDOW_S] */
    gis_real aid_vel_sigma; /* m/s, 1σ of each GNSS horizontal velocity component at a
                               window's ends, > 0 */
    gis_real aid_heading_sigma; /* rad, 1σ of the heading error after the alignment, > 0
                                   (the GNSS course against the heading: the crab angle) */
    gis_real aid_fit_s2;    /* s², the GNSS velocity's bias per unit of horizontal jerk
                               (m/s per m/s³), ≥ 0: a velocity fitted to positions over ±T
                               carries about T²/10 of the jerk (docs/design.md §11c); 0 for
                               a receiver's Doppler velocity */
} gis_strapdown_config;

/* Defaults: 60 s alignment, heading given, levelling over 300 s; heading aid over 10 s
 * windows, 0.05 m/s velocity, 3° of heading error after the alignment, an instantaneous
 * GNSS velocity (aid_fit_s2 0). */
gis_strapdown_config gis_strapdown_default_config(void);

/* One IMU sample: the increments over (t_prev, t], body axes frd. */
typedef struct {
    gis_time t;         /* s, end of the interval (strictly increasing) */
    gis_real dtheta[3]; /* rad, angle increment */
    gis_real dv[3];     /* m/s, velocity increment */
} gis_imu_increment;

/* The navigation solution the platform is turned with. */
typedef struct {
    gis_real p[3];    /* m/s, specific momentum (inertial velocity) in platform axes:
                         East (includes Ω r cos φ), North, Up */
    gis_real q[2];    /* m, horizontal offsets q1 q2 of the platform's y3 axis from the
                         radius (gis_output.q): the estimated tilt times r */
    gis_real r;       /* m, geocentric radius */
    gis_real lat;     /* rad, geocentric latitude */
    gis_real heading; /* rad, azimuth of the body x axis from North, clockwise; read at
                         the end of the alignment window when the heading is given */
    int has_tilt;     /* 1: q holds the filter's estimate and the platform is levelled */
} gis_strapdown_nav;

/* The front end's storage (caller-owned; read it through the accessors). */
typedef struct {
    gis_strapdown_config cfg;
    gis_real quat[4];         /* body→platform (or, aligning, body→first body) w x y z */
    gis_real pending[3];      /* rad, body axes: rotation still to fold into quat (the
                                 attitude is quat ⊗ q(pending)) */
    gis_real quat_out[4];     /* body→platform at the epoch last given out */
    gis_real dtheta_prev[3];  /* rad, the previous increment (coning, sculling) */
    gis_real dv_prev[3];      /* m/s */
    gis_real f_prev[3];       /* m/s², mean platform specific force of the last interval */
    gis_real w_prev[3];       /* rad/s, platform rate at the last epoch */
    gis_real dt_prev;         /* s, the last interval */
    gis_time t_prev;          /* s, the last epoch */
    gis_real sum_dv[3];       /* m/s, aligning: Δv summed in the first body's axes */
    gis_real sum_dtheta[3];   /* rad, aligning: Δθ summed likewise */
    gis_real p_start[3];      /* m/s, aligning: nav.p at the window's start */
    gis_real align_t;         /* s, aligning: time summed so far */
    int started;              /* 1 once the first sample has set t_prev */
    int aligned;              /* 1 after the window: quat is body→platform */
    int have_f;               /* 1 once f_prev holds an aligned interval */
    /* the heading aid (gis_strapdown_heading_aid) */
    gis_real aid_v0[2];       /* m/s, GNSS horizontal velocity (inertial, E N) at the
                                 window's start */
    gis_real aid_dv[2];       /* m/s, ∫(F + G − ω × p) over the window so far, E N */
    gis_real aid_a_prev[2];   /* m/s², that integrand at the last epoch */
    gis_real aid_t;           /* s, the window's length so far */
    gis_time aid_t0;          /* s, the window's start */
    gis_time aid_t_prev;      /* s, the last epoch seen */
    gis_real aid_r;           /* m, radius of the last GNSS epoch */
    gis_real aid_lat;         /* rad, its geocentric latitude */
    gis_real aid_rdot;        /* m/s, its vertical velocity */
    gis_real aid_g_north;     /* m/s², the normal field's North component there (§4) */
    gis_real aid_var;         /* rad², variance of the heading error still left */
    gis_real aid_lp1[2];      /* m/s², the horizontal force through one lag (E N) */
    gis_real aid_lp2[2];      /* m/s², and through two */
    int aid_lp_on;            /* 1 once the lags hold a value */
    gis_real aid_applied;     /* rad, heading corrections applied so far (sum) */
    long aid_used;            /* windows whose correction was applied */
    int aid_open;             /* 1 while a window is open */
} gis_strapdown;

/* Prepare fe with cfg (copied). GIS_ERR_CONFIG for a window outside (0, 3600] s, an
 * unknown heading source or a time constant neither 0 nor in [GIS_SD_MIN_LEVEL_TAU_S, ∞). */
gis_status gis_strapdown_init(gis_strapdown *fe, const gis_strapdown_config *cfg);

/* Start aligned at a known attitude (body→platform quaternion w x y z, normalised here),
 * skipping the window: for a transfer alignment, a restart or a test. */
gis_status gis_strapdown_set_attitude(gis_strapdown *fe, const gis_real quat_bp[4]);

/* One IMU sample; see the sequence above. nav must hold a finite solution at every call
 * (before the first filter output: the GNSS one, with has_tilt 0). */
gis_status gis_strapdown_step(gis_strapdown *fe, const gis_imu_increment *inc,
                              const gis_strapdown_nav *nav, gis_input *out, int *ready);

/* The in-flight heading aid (docs/design.md §11c): in, the filter's input of the epoch
 * just given out by gis_strapdown_step with the GNSS added (the antenna's horizontal
 * velocity in vh when has_vh). Over windows of cfg.aid_window_s between GNSS velocities
 * the change of the GNSS velocity is compared with the front end's own integrated
 * acceleration F + G − ω × p: a heading error ε turns the latter by ε, which a turn's
 * acceleration shows. Each window's ε, weighted against the velocity's σ, corrects the
 * attitude about the platform's Up axis (a scalar Kalman update of the heading error).
 * In straight flight the windows carry no information and nothing changes. Call it each
 * epoch after gis_strapdown_step gave one out (ready 1); *applied_rad (may be NULL) gets
 * the correction applied at this call (rad, 0 at most calls). GIS_OK while aligning or
 * with the aid off (aid_window_s 0); refused, changing nothing: GIS_ERR_NONFINITE,
 * GIS_ERR_RANGE (r, lat, vh or rdot beyond the filter's limits), GIS_ERR_TIME (an epoch
 * not after the last). */
gis_status gis_strapdown_heading_aid(gis_strapdown *fe, const gis_input *in,
                                     gis_real *applied_rad);

/* The navigation solution from a filter output and the epoch's latitude (rad). */
void gis_strapdown_nav_from(const gis_output *out, gis_real lat, gis_strapdown_nav *nav);

/* The body→platform quaternion (w x y z) at the last epoch given out (t(k−1)) when
 * aligned; 0 for aligned, GIS_ERR_NOT_INITIALISED while aligning. */
gis_status gis_strapdown_attitude(const gis_strapdown *fe, gis_real quat_bp[4]);

/* The lever arm l_b (body axes frd, m, IMU to antenna) in platform axes E N U (m) at the
 * epoch last given out: C(q_bp) l_b, the antenna's position minus the IMU's. A host that
 * fits velocities to the antenna's positions takes this off each fix before the fit (the
 * attitude at the fix's time), since a fit over seconds smooths the antenna's swing and an
 * instantaneous ω × l would not match it (docs/design.md §11, lever arm). */
gis_status gis_strapdown_lever(const gis_strapdown *fe, const gis_real lever_b[3],
                               gis_real lever_p[3]);

/* Up component (m) of the lever arm l_b (body axes frd, m, IMU to antenna) in platform
 * axes at the epoch last given out: the antenna's radius minus this is the IMU's. */
gis_status gis_strapdown_lever_up(const gis_strapdown *fe, const gis_real lever_b[3],
                                  gis_real *up_m);

#endif
