/* The (q, p, g, f3) layout of docs/design.md §3, one fixed layout for both schemes, plus the
 * correlated error of the GNSS radius (radius-3d with a Gauss–Markov GNSS error model).
 *
 * Errors are "computed minus true" (docs/design.md §2). g is the anomaly G_true - G_normal in
 * platform axes; f3 the vertical accelerometer error. */
#ifndef GIS_STATE_H
#define GIS_STATE_H

#include "gis_real.h"

enum {
    GIS_DQ1 = 0, /* m,    East position error of the 2D/3D-INS */
    GIS_DQ2 = 1, /* m,    North position error */
    GIS_DQ3 = 2, /* m,    vertical position error (radius-3d only) */
    GIS_DP1 = 3, /* m/s,  East specific-momentum error */
    GIS_DP2 = 4, /* m/s,  North specific-momentum error */
    GIS_DP3 = 5, /* m/s,  vertical specific-momentum error (radius-3d only) */
    GIS_G1 = 6,  /* m/s², East anomaly (frozen at 0 unless enabled) */
    GIS_G2 = 7,  /* m/s², North anomaly (frozen at 0 unless enabled) */
    GIS_G3 = 8,  /* m/s², vertical anomaly g3 = G3_true - G3_normal */
    GIS_F3 = 9,  /* m/s², vertical accelerometer error */
    /* Time-correlated (first-order Gauss–Markov) part of the GNSS radius error, the
     * minutes-long wander of a PPK/PPP height: measured r̃ = r + ε_gm + ε_white. Active in
     * radius-3d when the sensor specification gives it a σ (docs/design.md §3a). */
    GIS_EG = 10, /* m */
#ifdef GIS_G3_SLOPE_STATE
    /* Compile-time option (host post-processing): the along-track slope of g3, for the
     * second-order anomaly model; the 11-state layout stays the default. */
    GIS_G3S = 11, /* (m/s²)/m, dg3/ds */
    GIS_NX = 12
#else
    GIS_NX = 11
#endif
};

/* A square matrix over the layout, wrapped so that const pointers to it are valid C99. */
typedef struct {
    gis_real m[GIS_NX][GIS_NX];
} gis_matrix;

/* The measurement schemes sharing the layout (docs/design.md §3). */
typedef enum {
    GIS_SCHEME_DALEMBERT_2D = 0, /* the paper: 2D-INS, D'Alembert residual */
    GIS_SCHEME_RADIUS_3D = 1     /* comparison: 3D-INS, GNSS radius */
} gis_scheme;

#endif
