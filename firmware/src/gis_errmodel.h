/* The linear error model on the state layout (docs/design.md §3), the pieces both schemes
 * share: the transition Φ = I + A dt + (A dt)²/2 over one epoch, the slow states' model
 * (anomaly, f3, ε_gm), the inertial sensors' process noise, and the 2D kinematic block the
 * block-form prediction uses. Each scheme composes its whole model from these in its own
 * module (gis_scheme.h). Private to the library.
 *
 * States a scheme does not use are inhibited: their rows and columns of Φ and Q stay 0
 * (Φ keeps 1 on the diagonal) and the caller skips them in the update. */
#ifndef GIS_ERRMODEL_H
#define GIS_ERRMODEL_H

#include "gis/gis_config.h"
#include "gis/gis_real.h"
#include "gis/gis_state.h"

/* Where the model is linearised. */
typedef struct {
    gis_real w[3];        /* rad/s, measured platform rate */
    gis_real g[3];        /* m/s², normal gravity at the computed point */
    gis_real gamma[3][3]; /* 1/s², normal-field gradient at the computed point */
    gis_real q[3];        /* m, computed position (q3 = radius) */
    gis_real p[3];        /* m/s, computed specific momentum */
    gis_real speed;       /* m/s, along-track ground speed */
    gis_real fh2;         /* (m/s²)², |f_h + g_h|²: the horizontal acceleration squared */
} gis_errmodel_point;

/* The flags every scheme shares: all states active, then g1 g2 as the anomaly model says
 * (and the slope of g3 in a build with it); the scheme then sets its own (gis_scheme.h). */
void gis_errmodel_active_common(const gis_config *cfg, unsigned char active[GIS_NX]);

/* m ← 0. */
void gis_errmodel_clear(gis_matrix *m);

/* The slow states' rows of the continuous system matrix A (decay of the anomaly, g3 ← its
 * slope); the caller has written the scheme's kinematic rows. */
void gis_errmodel_system_slow(const gis_config *cfg, const gis_errmodel_point *pt,
                              gis_matrix *a);

/* Φ = I + A dt + (A dt)²/2 on the active states; work is caller scratch. */
void gis_errmodel_transition(const gis_matrix *a,
                             const unsigned char active[GIS_NX], gis_real dt_s,
                             gis_matrix *phi, gis_matrix *work);

/* Discrete process noise over dt, shared part: qd ← 0, then the gyros and the horizontal
 * accelerometers, each white σ entering as (σ dt)² b bᵀ with b its input column
 * (docs/design.md §3). The scheme adds its own columns, then gis_errmodel_noise_slow. */
void gis_errmodel_noise_inertial(const gis_errmodel_point *pt, const gis_sensor_spec *sn,
                                 const unsigned char active[GIS_NX], gis_real dt_s,
                                 gis_matrix *qd);

/* qd += s2 b bᵀ on the active states (b over the whole layout). */
void gis_errmodel_add_column(gis_matrix *qd, const gis_real b[GIS_NX], gis_real s2,
                             const unsigned char active[GIS_NX]);

/* b ← 0. */
void gis_errmodel_clear_column(gis_real b[GIS_NX]);

/* The slow states' process noise over dt (gis_errmodel_slow_terms), added to qd. */
void gis_errmodel_noise_slow(const gis_config *cfg, const unsigned char active[GIS_NX],
                             gis_real speed, gis_real dt_s, gis_matrix *qd);

/* The 2D scheme's kinematic block: rows and columns δq1 δq2 δp1 δp2 (0..3 here). */
#define GIS_K2D_N 4

/* That block of A (1/s, 1, 1/s², 1/s). */
void gis_errmodel_kinematic_2d(const gis_errmodel_point *pt,
                               gis_real a[GIS_K2D_N][GIS_K2D_N]);

/* That block of the discrete process noise over dt (m², m²/s, (m/s)²): the gyros, the
 * horizontal accelerometers and the radius and radius-rate errors ε, ε1. */
void gis_errmodel_kinematic_noise_2d(const gis_errmodel_point *pt, const gis_sensor_spec *sn,
                                     gis_real dt_s,
                                     gis_real qk[GIS_K2D_N][GIS_K2D_N]);

/* The slow states' part of the model (g1 g2 g3, f3, ε_gm, the slope of g3), shared by
 * both schemes. The process-noise terms are over dt and 0 for an inhibited state. */
typedef struct {
    gis_real decay;      /* 1/s, β: ġ = −β g (Gauss–Markov anomaly; 0 for a random walk) */
    gis_real slope_rate; /* m/s, ġ3 = v s (second-order model; 0 otherwise) */
    gis_real q_g3;       /* (m/s²)², g3 */
    gis_real q_g12;      /* (m/s²)², each of g1 and g2 */
    gis_real q_f3;       /* (m/s²)², f3 */
    gis_real q_eg;       /* m², ε_gm */
    gis_real q_g3_g3s;   /* (m/s²)²/m, g3 with its slope */
    gis_real q_g3s;      /* ((m/s²)/m)², the slope */
} gis_errmodel_slow;

void gis_errmodel_slow_terms(const gis_config *cfg, const unsigned char active[GIS_NX],
                             gis_real speed, gis_real dt_s, gis_errmodel_slow *t);

#endif
