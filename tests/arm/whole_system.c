/* A flight program that uses every module of the library: the strapdown front end with
 * its heading aid, the filter stepped with the fixed-lag smoother, and the in-flight
 * quality control, one epoch of each in the order of README "Strapdown IMUs" and "Gravity
 * on board". Linked with --gc-sections against the -Os library (make cross), its map says
 * what the whole system carries (tools/linked_size.py), beside tests/arm/filter_only.c. */
#include "gis/gis_config.h"
#include "gis/gis_filter.h"
#include "gis/gis_lag.h"
#include "gis/gis_qc.h"
#include "gis/gis_strapdown.h"

static gis_filter filter;
static gis_lag lag;
static gis_strapdown front_end;
static gis_qc qc;

int main(void);

int main(void)
{
    static const gis_imu_increment inc; /* zero: refused, but the step's code is linked */
    static const gis_lag_config lag_cfg = {GIS_R(120.0), GIS_R(10.0)};
    gis_strapdown_config sd_cfg = gis_strapdown_default_config();
    gis_strapdown_nav nav = {{GIS_R(0.0)}, {GIS_R(0.0)}, GIS_R(6.4e6), GIS_R(0.8), GIS_R(0.0), 0};
    gis_qc_config qc_cfg;
    gis_config cfg;
    gis_input in;
    gis_output out;
    gis_lag_output lag_out;
    gis_qc_report rep;
    int ready = 0;
    gis_config_default(&cfg, GIS_SCHEME_DALEMBERT_2D);
    gis_qc_default_config(&qc_cfg);
    if (gis_filter_init(&filter, &cfg) != GIS_OK || gis_lag_init(&lag, &lag_cfg) != GIS_OK ||
        gis_strapdown_init(&front_end, &sd_cfg) != GIS_OK || gis_qc_init(&qc, &qc_cfg) != GIS_OK) {
        return 1;
    }
    if (gis_strapdown_step(&front_end, &inc, &nav, &in, &ready) != GIS_OK || !ready ||
        gis_strapdown_heading_aid(&front_end, &in, NULL) != GIS_OK ||
        gis_lag_step(&lag, &filter, &in, &out, &lag_out) != GIS_OK) {
        return 2;
    }
    gis_strapdown_nav_from(&out, in.lat, &nav);
    (void)gis_qc_epoch(&qc, &out);
    (void)gis_qc_lag(&qc, &lag_out);
    return (int)gis_qc_report_now(&qc, &rep);
}
