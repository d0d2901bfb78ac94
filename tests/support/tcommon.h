/* Helpers shared by the Unity tests: flight-library inputs from analytic states. */
#ifndef TCOMMON_H
#define TCOMMON_H

#include "gis/gis_filter.h"
#include "gis_ins.h"
#include "tflight.h"

/* The analytic truth is double; the library's gis_real may be float (GIS_SINGLE_PRECISION):
 * copies of a vector into the library's type. */
void tc_real_vec(const double *in, int n, gis_real *out);

/* Tolerance of a check: tol in double precision, tol_float in single (stated at each use
 * with its reason: float carries 24 bits, 6e-8 relative). */
#ifdef GIS_SINGLE_PRECISION
#define TC_TOL(tol, tol_float) (tol_float)
#else
#define TC_TOL(tol, tol_float) (tol)
#endif

/* A time in seconds as the library's two-part time (whole seconds + fraction). */
gis_time tc_time(double t);

/* gis_input of the flight at time t (exact values, GNSS present, ω̇ given). */
void tc_input(const tflight *fl, double t, gis_input *in);

/* Mechanisation sample from an analytic state. */
void tc_sample(const tflight_state *s, gis_ins_sample *out);

/* 1 when the active block of the filter's P is symmetric to the bit and has a Cholesky
 * factor. */
int tc_covariance_ok(const gis_filter *filter);

#endif
