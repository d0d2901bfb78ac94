#include "gis_scheme.h"

void gis_scheme_active(const gis_config *cfg, unsigned char active[GIS_NX])
{
    const gis_scheme_ops *scheme = gis_scheme_ops_of(cfg->scheme);
    gis_errmodel_active_common(cfg, active);
    if (scheme != NULL) { /* a valid configuration always names one (gis_config_check) */
        scheme->active_states(cfg, active);
    }
}
