/* The estimate file of gis run (gis-estimate/1, README "Output"): its header, with the
 * build, the configuration and a description of every column with its unit, and its
 * rows. */
#ifndef GIS_HOST_ESTIMATE_OUT_H
#define GIS_HOST_ESTIMATE_OUT_H

#include <stdio.h>

#include "filter_config.h"
#include "gis/gis_filter.h"

/* Geodetic position and dg_ref of an output row (--gnss). */
typedef struct {
    int on;
    double lat_deg, lon_deg, h, dg_ref_mgal;
} row_geo;

/* What the header states. */
typedef struct {
    const char *build;          /* the build's description (gis_build_description) */
    const char *in_path;        /* the stream or IMU log */
    const char *cfg_path;       /* --config, or NULL */
    const char *gnss_path;      /* --gnss, or NULL: no GNSS columns */
    const gis_config *cfg;      /* the configuration the filter ran with */
    const filter_tuning *tuning; /* its auto key (FILTER_TUNE_NONE: none) */
    double tuned_value;         /* the key's tuned value, in its unit */
    double tuned_loglik;        /* the innovation log-likelihood at it */
    int tuned_evals;            /* forward passes of the search */
    int profile;                /* 0 flight, 1 postprocess */
    int smooth;                 /* 1: the smoothed columns follow */
    const char *gnss_kind;      /* the solution's kind (gnss_solution.kind) */
    int gnss_gps_time;          /* 1: the solution's times are GPST */
    const char *time_base;      /* the IMU file's time= ("" if none) */
    long week;                  /* its week= (−1 if none) */
    const char *sensor_note;    /* the per-sample σ derived from the IMU's datasheet ("" or
                                   NULL: none) */
    const char *noise_tuned;    /* "# tuned: ..." lines of the noise figures estimated from
                                   the line ("" or NULL: none) */
    double lag_s;               /* s, --lag: the lagged columns follow (0: none) */
    double lag_spacing_s;       /* s, its snapshots' spacing */
} estimate_header;

void estimate_write_header(FILE *fp, const estimate_header *h);

/* The longest row estimate_format_row forms (t's text, 19 reals, the flags, 6 reals). */
#define ESTIMATE_ROW_MAX 1024

/* One row into line, without its newline: t as written in the input, the estimate (NaN
 * when not valid), the flags, and with geo->on the geodetic position, dg_ref, dg and
 * dg_sigma. Returns its length. */
size_t estimate_format_row(char line[ESTIMATE_ROW_MAX], const gis_output *o, const char *t_text,
                           unsigned flags, int valid, const row_geo *geo);

/* One row, estimate_format_row's text and a newline, to fp. */
void estimate_write_row(FILE *fp, const gis_output *o, const char *t_text, unsigned flags,
                        int valid, const row_geo *geo);

#endif
