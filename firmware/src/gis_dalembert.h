/* The D'Alembert residual (docs/design.md §3, paper eq. 2) and its linearisation.
 *
 * On the platform's y3 axis, physical plus inertial forces balance:
 *   z = r̈ − (ω̇2 + ω1ω3) q1 − (ω2ω3 − ω̇1) q2 + (ω1² + ω2²) q3
 *         − 2 ω2 p1 + 2 ω1 p2 − G3(q) − F3
 * With true values z ≡ 0; with measured and computed values it is the measurement ẑ. */
#ifndef GIS_DALEMBERT_H
#define GIS_DALEMBERT_H

#include "gis/gis_real.h"
#include "gis/gis_state.h"

/* Inputs of the residual at one epoch; the vectors by reference to where the caller keeps
 * them (the epoch's input, the linearisation point), so that nothing is copied. */
typedef struct {
    const gis_real *q;  /* m, 3: q1 q2 from the 2D-INS, q3 = r̃ */
    const gis_real *p;  /* m/s, 2: p1 p2 from the 2D-INS */
    const gis_real *w;  /* rad/s, 3: absolute platform rate */
    const gis_real *dw; /* rad/s², 3: its derivative */
    gis_real rddot;  /* m/s², r̈ (GNSS-smoothed) */
    gis_real f3;     /* m/s², vertical specific force */
    gis_real g3;     /* m/s², normal field G3 at the computed point */
} gis_dalembert_in;

/* ẑ of eq. 2, m/s². */
gis_real gis_dalembert_residual(const gis_dalembert_in *in);

/* The measurement row H of ẑ = H δx + v over the state layout (docs/design.md §3, our signs):
 *   δq1 → −(ω̇2 + ω1ω3 + Γ31), δq2 → −(ω2ω3 − ω̇1 + Γ32), δp1 → −2ω2, δp2 → +2ω1,
 *   g3 → +1, f3 → −1; the other entries are zero. gamma3 is the third row of the normal
 * gradient, Γ3j = ∂G3/∂q_j (1/s²). */
void gis_dalembert_h_row(const gis_real w[3], const gis_real dw[3], const gis_real gamma3[3],
                         gis_real h[GIS_NX]);

#endif
