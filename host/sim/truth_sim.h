/* Truth by integration: the vehicle's motion in the inertial frame under the
 * true field (normal WGS84 GM + J2 of docs/design.md §4 plus point masses fixed to the rotating
 * Earth) and a specific-force programme that flies the scenario's path, integrated with
 * CVODE (SUNDIALS). The frame ECI coincides with Earth-fixed axes at t = 0. */
#ifndef GIS_HOST_TRUTH_SIM_H
#define GIS_HOST_TRUTH_SIM_H

#include <stddef.h>

#include "scenario.h"

/* CVODE tolerances: relative 1e-12; absolute 1e-6 m on position, 1e-9 m/s on velocity. */
#define TRUTH_RTOL 1e-12
#define TRUTH_ATOL_POS 1e-6
#define TRUTH_ATOL_VEL 1e-9

/* Everything the truth file holds at one epoch; platform axes are the ideal level
 * platform at the vehicle (East, North, Up). */
typedef struct {
    double t;                 /* s */
    double r, rdot, rddot;    /* m, m/s, m/s² (geocentric radius) */
    double lat, lon;          /* rad, geocentric latitude and longitude */
    double q[3], p[3];        /* m, m/s: q = (0, 0, r), p = inertial velocity */
    double w[3], dw[3];       /* rad/s, rad/s²: absolute platform rate and derivative */
    double f[3];              /* m/s², true specific force */
    double g[3];              /* m/s², anomaly G_true − G_normal */
    double g_normal[3];       /* m/s², normal field */
} truth_epoch;

typedef struct truth_sim truth_sim;

/* Start the integration; NULL with a message in err on failure. */
truth_sim *truth_sim_new(const scenario *scn, char *err, size_t errlen);

/* Advance to time t (≥ the last) and fill out; 0 ok, -1 with message. */
int truth_sim_at(truth_sim *ts, double t, truth_epoch *out, char *err, size_t errlen);

/* Earth-fixed positions (m) and GM of the point masses, for the masses file. */
int truth_sim_masses(const truth_sim *ts, double (*pos)[3], double *gm, int max);

/* The prescribed track's point at time t (not the flown one: the autopilot follows it
 * within its path error): geocentric latitude and longitude, rad. */
void truth_sim_track_point(const truth_sim *ts, double t, double *lat, double *lon);

/* CVODE statistics: steps and right-hand-side evaluations so far. */
void truth_sim_stats(const truth_sim *ts, long *steps, long *rhs_evals);

void truth_sim_free(truth_sim *ts);

#endif
