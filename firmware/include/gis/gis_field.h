/* Normal gravitational field, WGS84 GM + J2 (docs/design.md §4).
 *
 * Gravitational only (no centrifugal term): the formulation is inertial. Latitude is
 * geocentric. Platform axes are East, North, Up (indices 0, 1, 2). */
#ifndef GIS_FIELD_H
#define GIS_FIELD_H

#include "gis_real.h"

#define GIS_WGS84_GM 3.986004418e14    /* m³/s² */
#define GIS_WGS84_A 6378137.0          /* m, semi-major axis */
#define GIS_WGS84_J2 1.08262998905e-3  /* dimensionless */
#define GIS_EARTH_RATE 7.292115e-5     /* rad/s */

/* Potential U(r, φ) = (GM/r)[1 − J2 (a/r)² P2(sin φ)], m²/s². */
gis_real gis_field_potential(gis_real r_m, gis_real sin_lat);

/* Field at geocentric radius r and latitude φ in local Up and North (m/s²);
 * East is zero by symmetry. */
void gis_field_spherical(gis_real r_m, gis_real sin_lat, gis_real cos_lat,
                         gis_real *g_up, gis_real *g_north);

/* Field at a computed platform position q (m, platform axes) as the mechanisation uses
 * it (docs/design.md §3): central term −GM q/|q|³ at q (carries the Schuler coupling) plus the
 * J2 part at (|q|, φ) with φ the GNSS latitude. Writes G (m/s²) and, when gamma is not
 * NULL, the gradient Γ_ij = ∂G_i/∂q_j (1/s²). */
void gis_field_platform(const gis_real q[3], gis_real sin_lat, gis_real cos_lat,
                        gis_real g[3], gis_real gamma[3][3]);

#endif
