/* The smallest flight program that uses the filter: a configuration, the filter's storage
 * and one step. Linked with --gc-sections against the -Os library (make cross), its map
 * says how much of the library a system that links neither the strapdown front end, the
 * fixed-lag smoother nor the quality control carries (tools/linked_size.py). */
#include "gis/gis_config.h"
#include "gis/gis_filter.h"

static gis_filter filter;

int main(void);

int main(void)
{
    static const gis_input in; /* zero: refused, but the step's code is linked */
    gis_config cfg;
    gis_output out;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    if (gis_filter_init(&filter, &cfg) != GIS_OK) {
        return 1;
    }
    return (int)gis_filter_step(&filter, &in, &out);
}
