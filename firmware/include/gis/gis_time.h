/* Epoch time in two parts, so that neither a single-precision build nor a large time base
 * loses digits: t = sec + frac seconds. GPS seconds since 1980 (1.4e9 s) keep only 2.4e-7 s
 * in a double and 128 s in a float; a 10-hour line in float seconds keeps 4 ms, 40 % of a
 * 100 Hz step. Split, the fraction keeps 6e-8 s even in float, and time differences are
 * formed from the whole seconds first (docs/design.md §7a). */
#ifndef GIS_TIME_H
#define GIS_TIME_H

#include <stdint.h>

#include "gis_real.h"

typedef struct {
    int64_t sec;   /* s, whole seconds in the caller's time base (any origin) */
    gis_real frac; /* s, the fraction, 0 <= frac < 1 */
} gis_time;

/* a − b in seconds. */
gis_real gis_time_diff(gis_time a, gis_time b);

/* 1 when frac is finite and in [0, 1). */
int gis_time_valid(gis_time t);

#endif
