#include "gis_scheme.h"

void gis_scheme_active(const gis_config *cfg, unsigned char active[GIS_NX])
{
    gis_errmodel_active_common(cfg, active);
    gis_scheme_ops_of(cfg->scheme)->active_states(cfg, active);
}
