#include "filter_config.h"

#include <stdio.h>
#include <string.h>

#include "gis/gis_filter.h"
#include "ini.h"

int filter_scheme_from_name(const char *name, gis_scheme *out)
{
    if (strcmp(name, "dalembert-2d") == 0) {
        *out = GIS_SCHEME_DALEMBERT_2D;
        return 0;
    }
    if (strcmp(name, "radius-3d") == 0) {
        *out = GIS_SCHEME_RADIUS_3D;
        return 0;
    }
    return -1;
}

const char *filter_scheme_name(gis_scheme scheme)
{
    return scheme == GIS_SCHEME_RADIUS_3D ? "radius-3d" : "dalembert-2d";
}

typedef struct {
    const char *section;
    const char *key;
    size_t offset; /* of a gis_real in gis_config */
    int non_negative;
} real_key;

#define REAL_KEY(sec, key, field) {sec, key, offsetof(gis_config, field), 1}

static const real_key real_keys[] = {
    REAL_KEY("filter", "gate_sigma", gate_sigma),
    REAL_KEY("filter", "dt_max", dt_max),
    REAL_KEY("filter", "q_sigma0", q_sigma0),
    REAL_KEY("filter", "p_sigma0", p_sigma0),
    REAL_KEY("filter", "align_s", align_s),
    REAL_KEY("sensors", "accel_h_sigma", sensors.accel_h_sigma),
    REAL_KEY("sensors", "accel_v_sigma", sensors.accel_v_sigma),
    REAL_KEY("sensors", "gyro_sigma", sensors.gyro_sigma),
    REAL_KEY("sensors", "radius_sigma", sensors.radius_sigma),
    REAL_KEY("sensors", "rdot_sigma", sensors.rdot_sigma),
    REAL_KEY("sensors", "rddot_sigma", sensors.rddot_sigma),
    REAL_KEY("anomaly", "g3_psd_per_m", anomaly.g3_psd_per_m),
    REAL_KEY("anomaly", "g3_sigma", anomaly.g3_sigma),
    REAL_KEY("anomaly", "g3_corr_length", anomaly.g3_corr_length_m),
    REAL_KEY("anomaly", "g3_sigma0", anomaly.g3_sigma0),
    REAL_KEY("anomaly", "g12_psd_per_m", anomaly.g12_psd_per_m),
    REAL_KEY("anomaly", "g12_sigma0", anomaly.g12_sigma0),
    REAL_KEY("anomaly", "f3_sigma0", anomaly.f3_sigma0),
    REAL_KEY("anomaly", "f3_psd", anomaly.f3_psd),
    REAL_KEY("anomaly", "min_speed", anomaly.min_speed),
    REAL_KEY("anomaly", "g3_slope_psd_per_m3", anomaly.g3s_psd_per_m3),
    REAL_KEY("anomaly", "g3_slope_sigma0", anomaly.g3s_sigma0),
};

static const char *handle(void *user, const char *section, const char *key, const char *value)
{
    gis_config *cfg = (gis_config *)user;
    size_t i;
    double v;
    if (strcmp(section, "filter") == 0 && strcmp(key, "scheme") == 0) {
        return filter_scheme_from_name(value, &cfg->scheme) == 0
                   ? NULL
                   : "unknown scheme (expected dalembert-2d or radius-3d)";
    }
    if (strcmp(section, "anomaly") == 0 && strcmp(key, "model") == 0) {
        if (strcmp(value, "random_walk") == 0) {
            cfg->anomaly.kind = GIS_ANOMALY_RANDOM_WALK;
        } else if (strcmp(value, "gauss_markov") == 0) {
            cfg->anomaly.kind = GIS_ANOMALY_GAUSS_MARKOV;
        } else if (strcmp(value, "second_order") == 0) {
            cfg->anomaly.kind = GIS_ANOMALY_SECOND_ORDER;
        } else {
            return "unknown model (expected random_walk, gauss_markov or second_order)";
        }
        return NULL;
    }
    if (strcmp(section, "anomaly") == 0 && strcmp(key, "estimate_g12") == 0) {
        if (strcmp(value, "0") == 0 || strcmp(value, "1") == 0) {
            cfg->anomaly.estimate_g12 = value[0] - '0';
            return NULL;
        }
        return "expected 0 or 1";
    }
    if (strcmp(section, "filter") == 0 && strcmp(key, "gate_max_rejects") == 0) {
        if (ini_to_double(value, &v) != 0 || v < 0 || v > 1e9 || v != (double)(long)v) {
            return "expected a whole number >= 0";
        }
        cfg->gate_max_rejects = (int)v;
        return NULL;
    }
    for (i = 0; i < sizeof real_keys / sizeof real_keys[0]; ++i) {
        if (strcmp(section, real_keys[i].section) == 0 && strcmp(key, real_keys[i].key) == 0) {
            if (ini_to_double(value, &v) != 0) {
                return "expected a finite number";
            }
            if (real_keys[i].non_negative && v < 0) {
                return "must not be negative";
            }
            *(gis_real *)((char *)cfg + real_keys[i].offset) = (gis_real)v;
            return NULL;
        }
    }
    return "unknown key (see host/filter_config.h for the keys)";
}

int filter_config_load(const char *path, gis_config *cfg, char *err, size_t errlen)
{
    gis_config tmp = *cfg;
    if (ini_parse(path, handle, &tmp, err, errlen) != 0) {
        return -1;
    }
    if (gis_config_check(&tmp) != GIS_OK) {
        snprintf(err, errlen, "%s: configuration out of range (a σ or length is zero or "
                 "negative, or dt_max > %g s)", path, GIS_DT_MAX_S);
        return -1;
    }
    *cfg = tmp;
    return 0;
}
