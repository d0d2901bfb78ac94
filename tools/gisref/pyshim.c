/* The few entry points the Python binding (tools/gisref/cbind.py) needs beyond the public
 * API: the size of the caller-owned filter object, initialisation with the defaults of a
 * scheme, and the state and covariance diagonal (through gis_filter_get_state). */
#include <stddef.h>

#include "gis/gis_filter.h"

size_t gisb_filter_size(void);
size_t gisb_input_size(void);
size_t gisb_output_size(void);
int gisb_init_default(gis_filter *filter, int scheme);
int gisb_init_psd(gis_filter *filter, int scheme, double g3_psd_per_m);
void gisb_state(const gis_filter *filter, double x[GIS_NX], double p_diag[GIS_NX]);

size_t gisb_filter_size(void) { return sizeof(gis_filter); }
size_t gisb_input_size(void) { return sizeof(gis_input); }
size_t gisb_output_size(void) { return sizeof(gis_output); }

int gisb_init_default(gis_filter *filter, int scheme)
{
    gis_config cfg;
    gis_config_default(&cfg, scheme == 1 ? GIS_SCHEME_RADIUS_3D : GIS_SCHEME_DALEMBERT_2D);
    return (int)gis_filter_init(filter, &cfg);
}

/* The defaults with another along-track PSD of g3 ((m/s²)²/m), for tuning studies. */
int gisb_init_psd(gis_filter *filter, int scheme, double g3_psd_per_m)
{
    gis_config cfg;
    gis_config_default(&cfg, scheme == 1 ? GIS_SCHEME_RADIUS_3D : GIS_SCHEME_DALEMBERT_2D);
    cfg.anomaly.g3_psd_per_m = g3_psd_per_m;
    return (int)gis_filter_init(filter, &cfg);
}

void gisb_state(const gis_filter *filter, double x[GIS_NX], double p_diag[GIS_NX])
{
    gis_filter_state st;
    int i;
    gis_filter_get_state(filter, &st);
    for (i = 0; i < GIS_NX; ++i) {
        x[i] = st.x[i];
        p_diag[i] = st.p.m[i][i];
    }
}
