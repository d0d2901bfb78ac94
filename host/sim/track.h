/* The horizontal track a scenario prescribes (docs/design.md §11b): a rhumb line at a constant
 * heading, or a survey pattern of `legs` straight legs joined by 180° turns, flown at the
 * scenario's ground speed. The truth simulator's autopilot follows it, and the strapdown
 * simulator banks the airframe on it.
 *
 * A turn's rate ramps in and out as a raised cosine over turn_ramp seconds, so the heading
 * has a continuous second derivative and the bank (∝ turn rate) no step. The pattern is a
 * serpentine: the turns alternate their side, so the legs are parallel and flown in
 * alternate directions, the way adjacent survey lines are. */
#ifndef GIS_HOST_TRACK_H
#define GIS_HOST_TRACK_H

#include "scenario.h"

#define TRACK_MAX_LEGS 64

/* The course of the track at one time. */
typedef struct {
    double psi;     /* rad, course from North, clockwise */
    double psi_dot; /* rad/s, its rate (positive: turning right) */
    double psi_ddot;/* rad/s² */
} track_course;

/* The pattern's turns, with the horizontal displacement at each leg's start. */
typedef struct {
    int legs;                          /* 1: the rhumb line */
    double east0[TRACK_MAX_LEGS];      /* m, east displacement from t = 0 at leg k's start */
    double north0[TRACK_MAX_LEGS];     /* m, north displacement */
} track_pattern;

/* Leg k's time span (s); the last leg runs to the scenario's end. */
void track_leg_span(const scenario *scn, int k, double *t0, double *t1);

/* The leg flown at t, or -1 in a turn. */
int track_leg_at(const scenario *scn, double t);

/* The course at t, from the scenario alone (cheap: no integration). */
void track_course_at(const scenario *scn, double t, track_course *c);

/* Integrate the turns once (Gauss–Legendre), for track_plane_at. */
void track_pattern_init(track_pattern *p, const scenario *scn);

/* East and north displacement from t = 0 (m), its velocity (m/s) and acceleration (m/s²):
 * a local plane, mapped to the sphere by the truth simulator. */
void track_plane_at(const track_pattern *p, const scenario *scn, double t, double en[2],
                    double en_dot[2], double en_ddot[2]);

#endif
