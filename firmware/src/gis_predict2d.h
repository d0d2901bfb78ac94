/* Covariance prediction of the 2D scheme in the block pattern of its model
 * (docs/design.md §3). With g1 g2 not estimated (the default), A couples the kinematic
 * block K = (δq1 δq2 δp1 δp2) only within itself and the slow block D = (g3, f3, and the
 * slope of g3 in a build with that state) only within itself; δq3, δp3 and ε_gm are not
 * states of the scheme. So Φ = diag(Φ_K, Φ_D), Q = diag(Q_K, Q_D), and P' = Φ P Φᵀ + Q
 * is three small dense products of fixed size instead of one over the whole layout.
 * (With g1 g2 estimated they drive δṗ1 δṗ2, and the filter takes the general path.)
 *
 * It is the model of the 2D scheme's system and process_noise (gis_scheme_dalembert.c)
 * with gis_errmodel_transition, formed from the same functions of gis_errmodel.h; the unit
 * tests hold the two forms equal. */
#ifndef GIS_PREDICT2D_H
#define GIS_PREDICT2D_H

#include "gis/gis_config.h"
#include "gis_errmodel.h"
#include "gis_kalman.h"

#ifdef GIS_G3_SLOPE_STATE
#define GIS_P2D_D 3 /* g3 f3 g3-slope (the slope's rows stay 0 when it is inhibited) */
#else
#define GIS_P2D_D 2 /* g3 f3 */
#endif

typedef struct {
    gis_real phi_k[GIS_K2D_N][GIS_K2D_N]; /* 1, s, 1/s (layout units over each other) */
    gis_real q_k[GIS_K2D_N][GIS_K2D_N];   /* m², m²/s, m²/s² */
    gis_real phi_d[GIS_P2D_D][GIS_P2D_D]; /* 1 (and m for g3 ← slope) */
    gis_real q_d[GIS_P2D_D][GIS_P2D_D];   /* (m/s²)² and friends */
} gis_predict2d;

/* Whether the block form holds for these active flags (gis_scheme_active) of the 2D
 * scheme: 1 unless g1 g2 are estimated. */
int gis_predict2d_applies(const unsigned char active[GIS_NX]);

/* Φ and Q over dt at the linearisation point pt. */
void gis_predict2d_model(const gis_errmodel_point *pt, const gis_config *cfg,
                         const unsigned char active[GIS_NX], gis_real dt_s, gis_predict2d *m);

/* x ← Φ x, P ← Φ P Φᵀ + Q (exactly symmetric); work is caller scratch. */
void gis_predict2d_apply(const gis_predict2d *m, gis_kf *kf, gis_matrix *work);

/* Φ and Q written out on the whole layout (other states: Φ 1 on the diagonal, Q 0). */
void gis_predict2d_expand(const gis_predict2d *m, gis_matrix *phi, gis_matrix *q);

#endif
