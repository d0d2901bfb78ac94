#include "gis/gis_time.h"

gis_real gis_time_diff(gis_time a, gis_time b)
{
    /* the whole seconds first: their difference is exact, then the small fractions */
    const int64_t whole = a.sec - b.sec;
    return (gis_real)whole + (a.frac - b.frac);
}

int gis_time_valid(gis_time t)
{
    /* a NaN fraction fails the range tests too; the finiteness test says so outright */
    return gis_isfinite(t.frac) && t.frac >= GIS_R(0.0) && t.frac < GIS_R(1.0);
}
