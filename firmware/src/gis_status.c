#include "gis/gis_status.h"

const char *gis_status_name(gis_status status)
{
    switch (status) {
    case GIS_OK: return "ok";
    case GIS_ERR_NULL: return "null pointer";
    case GIS_ERR_NONFINITE: return "non-finite input";
    case GIS_ERR_TIME: return "time step not in (0, dt_max]";
    case GIS_ERR_RANGE: return "input out of range";
    case GIS_ERR_CONFIG: return "configuration out of range";
    case GIS_ERR_NOT_INITIALISED: return "no GNSS yet to initialise from";
    case GIS_ERR_NUMERIC: return "numerical failure";
    default: break;
    }
    return "unknown status";
}
