/* Status codes returned by every public call of the flight library. */
#ifndef GIS_STATUS_H
#define GIS_STATUS_H

typedef enum {
    GIS_OK = 0,
    GIS_ERR_NULL = 1,            /* a required pointer was NULL */
    GIS_ERR_NONFINITE = 2,       /* an input was NaN or Inf */
    GIS_ERR_TIME = 3,            /* dt <= 0 or dt > the configuration's dt_max (itself at most
                                    GIS_DT_MAX_S): the caller restarts with gis_filter_init */
    GIS_ERR_RANGE = 4,           /* an input was outside its physical range */
    GIS_ERR_CONFIG = 5,          /* configuration out of range */
    GIS_ERR_NOT_INITIALISED = 6, /* first epoch has no GNSS: nothing to start from */
    GIS_ERR_NUMERIC = 7          /* the state became non-finite (should not happen) */
} gis_status;

/* Short English name of a status, for host tools' messages. */
const char *gis_status_name(gis_status status);

#endif
