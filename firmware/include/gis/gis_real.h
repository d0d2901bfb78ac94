/* Precision of the flight library, chosen in one place.
 *
 * Default: IEEE double (the Cortex-M7 with fpv5-d16 has a double-precision FPU).
 * Build with -DGIS_SINGLE_PRECISION for float; every literal and math call in the
 * library goes through the names below so the switch is complete. */
#ifndef GIS_REAL_H
#define GIS_REAL_H

#include <math.h>

#ifdef GIS_SINGLE_PRECISION
typedef float gis_real;
#define gis_sqrt(x) sqrtf(x)
#define gis_sin(x) sinf(x)
#define gis_cos(x) cosf(x)
#define gis_fabs(x) fabsf(x)
#define gis_ceil(x) ceilf(x)
#else
typedef double gis_real;
#define gis_sqrt(x) sqrt(x)
#define gis_sin(x) sin(x)
#define gis_cos(x) cos(x)
#define gis_fabs(x) fabs(x)
#define gis_ceil(x) ceil(x)
#endif

/* A literal in the library's precision (no implicit double-to-float conversion). */
#define GIS_R(x) ((gis_real)(x))

/* C99 isfinite is type-generic; keep the name in one place. */
#define gis_isfinite(x) (isfinite(x))

/* Speed against size. The per-epoch cost comes from unrolled loops, functions inlined
 * with constant sizes, and a Kalman core specialised for the 6-state layout; together they
 * double the code. A build for size (-Os: GCC and clang define __OPTIMIZE_SIZE__) drops
 * all three. The arithmetic is the same, in the same order, so both builds give the same
 * numbers bit for bit.
 * GIS_ALWAYS_INLINE: a static function the compiler must inline, so that a constant
 * argument unrolls its loops; GIS_UNROLL before a loop: unroll it (up to 8);
 * GIS_SPECIALISE: 1 to call the core's fixed-size forms. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define GIS_ALWAYS_INLINE static inline __attribute__((always_inline))
#define GIS_UNROLL _Pragma("GCC unroll 8")
#define GIS_SPECIALISE 1
#else
#define GIS_ALWAYS_INLINE static inline
#define GIS_UNROLL
#define GIS_SPECIALISE 0
#endif

/* A static function the compiler must not inline, so that its locals stay out of its
 * caller's frame (the worst stack path); plain static where the attribute is unknown. */
#if defined(__GNUC__)
#define GIS_NEVER_INLINE static __attribute__((noinline))
#else
#define GIS_NEVER_INLINE static
#endif

#endif
