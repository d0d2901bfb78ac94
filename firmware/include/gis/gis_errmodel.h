/* The linear error model on the state layout (docs/design.md §3): the continuous system
 * matrix A, the transition Φ = I + A dt + (A dt)²/2 over one epoch, the process noise from
 * the sensor specification, and the measurement variance, for both schemes.
 *
 * States a scheme does not use are inhibited: their rows and columns of Φ and Q stay 0
 * (Φ keeps 1 on the diagonal) and the caller skips them in the update. */
#ifndef GIS_ERRMODEL_H
#define GIS_ERRMODEL_H

#include "gis_config.h"
#include "gis_real.h"
#include "gis_state.h"

/* Where the model is linearised. */
typedef struct {
    gis_real w[3];        /* rad/s, measured platform rate */
    gis_real gamma[3][3]; /* 1/s², normal-field gradient at the computed point */
    gis_real q[3];        /* m, computed position (q3 = radius) */
    gis_real p[3];        /* m/s, computed specific momentum */
    gis_real speed;       /* m/s, along-track ground speed */
} gis_errmodel_point;

/* Which states the configuration's scheme, anomaly model and GNSS error model estimate
 * (1) or inhibit (0). */
void gis_errmodel_active(const gis_config *cfg, unsigned char active[GIS_NX]);

/* Continuous system matrix A of δẋ = A δx + noise (1/s and friends). */
void gis_errmodel_system(gis_scheme scheme, const gis_errmodel_point *pt,
                         const gis_config *cfg, gis_matrix *a);

/* Φ = I + A dt + (A dt)²/2 on the active states; work is caller scratch. */
void gis_errmodel_transition(const gis_matrix *a,
                             const unsigned char active[GIS_NX], gis_real dt_s,
                             gis_matrix *phi, gis_matrix *work);

/* Discrete process noise over dt: each white sensor error σ enters as (σ dt)² b bᵀ with
 * b its input column (docs/design.md §3), the anomaly and f3 models add their own terms. */
void gis_errmodel_process_noise(gis_scheme scheme, const gis_errmodel_point *pt,
                                const gis_config *cfg, const unsigned char active[GIS_NX],
                                gis_real dt_s, gis_matrix *qd);

/* Variance of the measurement noise v: for dalembert-2d v = ε2 + (ω1²+ω2²−Γ33) ε − f3_white,
 * for radius-3d v = −ε. (m/s²)² or m². */
gis_real gis_errmodel_measurement_variance(gis_scheme scheme, const gis_errmodel_point *pt,
                                           const gis_sensor_spec *sensors);

#endif
