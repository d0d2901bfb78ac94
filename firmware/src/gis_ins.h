/* Inertial mechanisation (docs/design.md §3, paper eq. 1), integrated between two epochs.
 *
 * 2D-INS: states q1, q2 (m), p1, p2 (m/s); q3 and p3 come from the vertical channel
 * (GNSS radius and its rate). 3D-INS (radius-3d scheme): all of q, p. Inputs between the
 * two epochs are interpolated: F and ω linearly, r by the cubic Hermite of (r, ṙ), ṙ
 * linearly; RK4 with sub-steps of at most GIS_INS_MAX_STEP_S. The 2D-INS takes the
 * horizontal field linearised in the radius over the epoch (gis_ins.c: below 1e-6 of G on
 * the longest accepted epoch); the 3D-INS evaluates it in full at every stage. */
#ifndef GIS_INS_H
#define GIS_INS_H

#include "gis/gis_real.h"

#define GIS_INS_MAX_STEP_S 0.25 /* s, longest RK4 sub-step */
#define GIS_INS_MAX_SUBSTEPS 64 /* bound of the sub-step loop (dt ≤ 16 s) */

/* Inputs of the mechanisation at one epoch. */
typedef struct {
    gis_real f[3];    /* m/s², measured specific force, platform axes E N U */
    gis_real w[3];    /* rad/s, measured absolute angular rate of the platform */
    gis_real r;       /* m, radius used as q3 (GNSS, or carried through a gap) */
    gis_real rdot;    /* m/s, radial rate used in p3 */
    gis_real sin_lat; /* sine of the geocentric latitude (for the J2 part) */
    gis_real cos_lat; /* cosine of the geocentric latitude */
} gis_ins_sample;

/* Index of the 2D state vector [q1 q2 p1 p2]. */
enum { GIS_INS2_Q1 = 0, GIS_INS2_Q2 = 1, GIS_INS2_P1 = 2, GIS_INS2_P2 = 3, GIS_INS2_N = 4 };

/* Integrate the 2D-INS state x from sample a to sample b over dt_s seconds (0 < dt). */
void gis_ins2d_propagate(gis_real x[GIS_INS2_N], const gis_ins_sample *a,
                         const gis_ins_sample *b, gis_real dt_s);

/* Index of the 3D state vector [q1 q2 q3 p1 p2 p3]. */
enum {
    GIS_INS3_Q1 = 0,
    GIS_INS3_Q2 = 1,
    GIS_INS3_Q3 = 2,
    GIS_INS3_P1 = 3,
    GIS_INS3_P2 = 4,
    GIS_INS3_P3 = 5,
    GIS_INS3_N = 6
};

/* Right-hand side of the full 3D equations q̇ = −ω×q + p, ṗ = −ω×p + G(q) + F, with the
 * state [q1 q2 q3 p1 p2 p3]. The r and rdot of the sample are not used. */
void gis_ins3d_rate(const gis_ins_sample *s, const gis_real x[GIS_INS3_N],
                    gis_real xdot[GIS_INS3_N]);

/* Integrate the 3D state x from sample a to sample b over dt_s seconds. */
void gis_ins3d_propagate(gis_real x[GIS_INS3_N], const gis_ins_sample *a, const gis_ins_sample *b,
                         gis_real dt_s);

#endif
