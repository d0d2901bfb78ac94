#include "filter_config.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "geodesy.h"
#include "gis/gis_filter.h"
#include "ini.h"
#include "strapdown_feed.h"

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
    REAL_KEY("sensors", "accel_v_coupling", sensors.accel_v_coupling),
    REAL_KEY("sensors", "gyro_sigma", sensors.gyro_sigma),
    REAL_KEY("sensors", "radius_sigma", sensors.radius_sigma),
    REAL_KEY("sensors", "rdot_sigma", sensors.rdot_sigma),
    REAL_KEY("sensors", "rddot_sigma", sensors.rddot_sigma),
    REAL_KEY("sensors", "radius_gm_sigma", sensors.radius_gm_sigma),
    REAL_KEY("sensors", "radius_gm_tau", sensors.radius_gm_tau),
    REAL_KEY("sensors", "gnss_vh_sigma", sensors.gnss_vh_sigma),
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

typedef struct {
    gis_config cfg;
    filter_tuning tune;
    int tune_from_file; /* the auto key was set by this file, not by the caller's profile */
    int per_sample_gyro;  /* this file set gyro_sigma */
    int per_sample_accel; /* this file set accel_h_sigma or accel_v_sigma */
    int manoeuvre_given;  /* this file set gnss_vh_sigma or accel_v_coupling */
} load_state;

#define SHEET_KEYS 7
static const char *const sheet_keys[SHEET_KEYS] = {
    "gyro_arw_deg_per_sqrt_h", "gyro_bias_deg_per_h", "accel_vrw_ug_per_sqrt_hz",
    "accel_bias_ug", "accel_scale_factor_ppm", "accel_bias_instability_ug",
    "accel_bias_instability_s"};

static double *sheet_field(imu_datasheet *sheet, int i)
{
    double *const f[SHEET_KEYS] = {&sheet->gyro_arw_deg_per_sqrt_h, &sheet->gyro_bias_deg_per_h,
                                   &sheet->accel_vrw_ug_per_sqrt_hz, &sheet->accel_bias_ug,
                                   &sheet->accel_scale_factor_ppm,
                                   &sheet->accel_bias_instability_ug,
                                   &sheet->accel_bias_instability_s};
    return f[i];
}

/* sheet_field's value, for a sheet that is not to be changed. */
static double sheet_value(const imu_datasheet *sheet, int i)
{
    imu_datasheet copy = *sheet;
    return *sheet_field(&copy, i);
}

void imu_datasheet_clear(imu_datasheet *sheet)
{
    int i;
    for (i = 0; i < SHEET_KEYS; ++i) {
        *sheet_field(sheet, i) = NAN;
    }
    sheet->per_sample_gyro = 0;
    sheet->per_sample_accel = 0;
    sheet->manoeuvre_given = 0;
}

int imu_datasheet_from_header(imu_datasheet *sheet, const csv_reader *rd, char *err,
                              size_t errlen)
{
    int i;
    for (i = 0; i < SHEET_KEYS; ++i) {
        char text[64];
        double v;
        if (!isnan(*sheet_field(sheet, i)) || !csv_meta(rd, sheet_keys[i], text, sizeof text) ||
            (i == 0 && sheet->per_sample_gyro) || (i == 2 && sheet->per_sample_accel)) {
            continue; /* the configuration file's keys override the log's */
        }
        if ((i == 0 || i == 2) && strcmp(text, "auto") == 0) {
            *sheet_field(sheet, i) = DATASHEET_AUTO;
            continue;
        }
        if (ini_to_double(text, &v) != 0 || !(v >= 0.0)) {
            snprintf(err, errlen, "%s: header %s=%s: expected a finite number >= 0%s", rd->path,
                     sheet_keys[i], text, i == 0 || i == 2 ? " or auto" : "");
            return -1;
        }
        *sheet_field(sheet, i) = v;
    }
    return 0;
}

int imu_datasheet_given(const imu_datasheet *sheet)
{
    int i;
    for (i = 0; i < SHEET_KEYS; ++i) {
        if (!isnan(sheet_value(sheet, i))) {
            return 1;
        }
    }
    return 0;
}

const char *imu_datasheet_incomplete(const imu_datasheet *sheet)
{
    const double bi = sheet->accel_bias_instability_ug, tau = sheet->accel_bias_instability_s;
    if (bi > 0.0 && !(tau > 0.0)) {
        return "accel_bias_instability_ug needs accel_bias_instability_s, its correlation time "
               "(s, > 0)";
    }
    if (!isnan(tau) && isnan(bi)) {
        return "accel_bias_instability_s is the correlation time of accel_bias_instability_ug, "
               "which is not given";
    }
    return NULL;
}

void imu_datasheet_bias_drift(const imu_datasheet *sheet, double *sigma, double *tau_s)
{
    const int stated = sheet->accel_bias_instability_ug > 0.0;
    *sigma = stated ? sheet->accel_bias_instability_ug * GEO_STD_GRAVITY * 1e-6 : 0.0;
    *tau_s = stated ? sheet->accel_bias_instability_s : 0.0;
}

/* The per-sample σ of imu_datasheet_apply's formulas. */
static double gyro_sigma_of_arw(double arw_deg_per_sqrt_h, double h)
{
    return arw_deg_per_sqrt_h / GEO_DEG_PER_RAD / 60.0 / sqrt(h);
}

static double accel_sigma_of_vrw(double vrw_ug_per_sqrt_hz, double h)
{
    return vrw_ug_per_sqrt_hz * GEO_STD_GRAVITY * 1e-6 / sqrt(h);
}

int imu_datasheet_is_auto(const imu_datasheet *sheet, filter_tune_key key)
{
    return key == FILTER_TUNE_GYRO_ARW   ? sheet->gyro_arw_deg_per_sqrt_h < 0.0
           : key == FILTER_TUNE_ACCEL_VRW ? sheet->accel_vrw_ug_per_sqrt_hz < 0.0
                                          : 0;
}

int imu_datasheet_auto_unstated(imu_datasheet *sheet)
{
    int changed = 0;
    if (isnan(sheet->gyro_arw_deg_per_sqrt_h) && !sheet->per_sample_gyro) {
        sheet->gyro_arw_deg_per_sqrt_h = DATASHEET_AUTO;
        changed = 1;
    }
    if (isnan(sheet->accel_vrw_ug_per_sqrt_hz) && !sheet->per_sample_accel) {
        sheet->accel_vrw_ug_per_sqrt_hz = DATASHEET_AUTO;
        changed = 1;
    }
    return changed;
}

void imu_datasheet_apply(const imu_datasheet *sheet, double h, gis_config *cfg, char *note,
                         size_t notelen)
{
    const double ug = GEO_STD_GRAVITY * 1e-6; /* m/s² per µg */
    const double arw = sheet->gyro_arw_deg_per_sqrt_h;
    const double vrw = sheet->accel_vrw_ug_per_sqrt_hz;
    const double bias = sheet->accel_bias_ug;
    const double scale = sheet->accel_scale_factor_ppm;
    const double instab = sheet->accel_bias_instability_ug;
    size_t n = 0;
    note[0] = '\0';
    if (!(h > 0.0)) {
        return;
    }
    if (arw > 0.0 || arw < 0.0) {
        cfg->sensors.gyro_sigma =
            (gis_real)gyro_sigma_of_arw(arw > 0.0 ? arw : DATASHEET_AUTO_START_ARW, h);
    }
    if (arw > 0.0) {
        n += (size_t)snprintf(note + n, notelen - n, "gyro_sigma = %.3g rad/s from %g deg/sqrt(h); ",
                              (double)cfg->sensors.gyro_sigma, arw);
    } else if (arw < 0.0) {
        n += (size_t)snprintf(note + n, notelen - n, "gyro ARW from the line (auto); ");
    }
    if ((vrw > 0.0 || vrw < 0.0) && n < notelen) {
        cfg->sensors.accel_h_sigma =
            (gis_real)accel_sigma_of_vrw(vrw > 0.0 ? vrw : DATASHEET_AUTO_START_VRW, h);
        cfg->sensors.accel_v_sigma = cfg->sensors.accel_h_sigma;
        n += vrw > 0.0
                 ? (size_t)snprintf(note + n, notelen - n, "accel_h_sigma = accel_v_sigma = %.3g "
                                    "m/s^2 from %g ug/sqrt(Hz); ",
                                    (double)cfg->sensors.accel_h_sigma, vrw)
                 : (size_t)snprintf(note + n, notelen - n, "accelerometer VRW from the line "
                                    "(auto); ");
    }
    if ((bias > 0.0 || scale > 0.0) && n < notelen) {
        /* the vertical accelerometer carries 1 g, so 1 ppm of its scale factor is 1 µg of
         * constant error beside the bias, independent of it; the bias instability's value
         * at the start is one more (docs/design.md §7b). An instability alone (a
         * --config-out file, whose f3_sigma0 already holds it) keeps f3_sigma0 */
        const double b = bias > 0.0 ? bias : 0.0, sf = scale > 0.0 ? scale : 0.0;
        const double bi = instab > 0.0 ? instab : 0.0;
        cfg->anomaly.f3_sigma0 = (gis_real)(sqrt(b * b + sf * sf + bi * bi) * ug);
        n += (size_t)snprintf(note + n, notelen - n, "f3_sigma0 = %.3g m/s^2 from %g ug",
                              (double)cfg->anomaly.f3_sigma0, b);
        if (sf > 0.0 && n < notelen) {
            n += (size_t)snprintf(note + n, notelen - n, " and %g ppm of 1 g", sf);
        }
        if (bi > 0.0 && n < notelen) {
            n += (size_t)snprintf(note + n, notelen - n, " and %g ug of instability", bi);
        }
        if (n < notelen) {
            n += (size_t)snprintf(note + n, notelen - n, "; ");
        }
    }
    if (instab > 0.0 && n < notelen) {
        n += (size_t)snprintf(note + n, notelen - n, "the bias instability's wander about the "
                              "line's mean (%g ug over %g s) in sigma given f3; ", instab,
                              sheet->accel_bias_instability_s);
    }
    if (sheet->gyro_bias_deg_per_h >= 0.0 && n < notelen) {
        n += (size_t)snprintf(note + n, notelen - n, "gyro bias %g deg/h recorded, not used (no "
                              "gyro-bias state: the tilts q1, q2 absorb its drift); ",
                              sheet->gyro_bias_deg_per_h);
    }
    if (imu_datasheet_given(sheet) && !sheet->manoeuvre_given && n < notelen) {
        cfg->sensors.gnss_vh_sigma = (gis_real)DATASHEET_GNSS_VH_SIGMA;
        cfg->sensors.accel_v_coupling = (gis_real)DATASHEET_ACCEL_V_COUPLING;
        n += (size_t)snprintf(note + n, notelen - n, "gnss_vh_sigma = %g m/s and "
                              "accel_v_coupling = %g (the defaults with a datasheet); ",
                              DATASHEET_GNSS_VH_SIGMA, DATASHEET_ACCEL_V_COUPLING);
    }
    if (n > 0 && n < notelen) {
        snprintf(note + n, notelen - n, "at the IMU's %.6g s interval", h);
    }
}

/* "auto": the parameter is chosen by gis run (tune.h); a placeholder inside the search
 * range keeps gis_config_check meaningful for the other keys. */
static const char *handle_auto(load_state *ls, const char *key)
{
    if (ls->tune.key != FILTER_TUNE_NONE && ls->tune_from_file) {
        return "only one key may be auto (the search is one-dimensional)";
    }
    ls->tune_from_file = 1;
    if (strcmp(key, "g3_psd_per_m") == 0) {
        ls->tune.key = FILTER_TUNE_G3_PSD;
        ls->cfg.anomaly.g3_psd_per_m = (gis_real)1e-12;
    } else if (strcmp(key, "g3_slope_psd_per_m3") == 0) {
        ls->tune.key = FILTER_TUNE_G3_SLOPE_PSD;
        ls->cfg.anomaly.g3s_psd_per_m3 = (gis_real)1e-20;
    } else {
        return "auto is supported for g3_psd_per_m and g3_slope_psd_per_m3 only";
    }
    return NULL;
}

static const char *handle(void *user, const char *section, const char *key, const char *value)
{
    load_state *ls = (load_state *)user;
    gis_config *cfg = &ls->cfg;
    size_t i;
    double v;
    if (strcmp(section, "anomaly") == 0 && strcmp(value, "auto") == 0) {
        return handle_auto(ls, key);
    }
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
    if (strcmp(section, "strapdown") == 0 && strcmp(key, "heading_aid_s") == 0) {
        if (ini_to_double(value, &v) != 0 || !(v >= 0.0) || !(v <= GIS_SD_MAX_AID_WINDOW_S)) {
            return "expected the heading aid's window in s, 0 (off) to 600";
        }
        ls->tune.heading_aid_s = v;
        return NULL;
    }
    if (strcmp(section, "strapdown") == 0) {
        if (strcmp(key, "lever_arm") != 0) {
            return "unknown key (the [strapdown] section has lever_arm = x, y, z and "
                   "heading_aid_s)";
        }
        if (strapdown_parse_lever(value, ls->tune.lever_arm) != 0) {
            return "expected three numbers x, y, z (m, body axes, IMU to antenna), each within "
                   "100 m";
        }
        ls->tune.has_lever_arm = 1;
        return NULL;
    }
    if (strcmp(section, "sensors") == 0) {
        int j;
        for (j = 0; j < SHEET_KEYS; ++j) {
            if (strcmp(key, sheet_keys[j]) == 0) {
                if ((j == 0 || j == 2) && strcmp(value, "auto") == 0) {
                    v = DATASHEET_AUTO; /* estimated from the line by gis run */
                } else if (ini_to_double(value, &v) != 0 || !(v >= 0.0)) {
                    return j == 0 || j == 2 ? "expected a finite number >= 0 or auto"
                                            : "expected a finite number >= 0";
                }
                if ((j == 0 && ls->per_sample_gyro) || (j == 2 && ls->per_sample_accel)) {
                    return "a datasheet figure and the per-sample sigma it sets are both given: "
                           "keep one";
                }
                *sheet_field(&ls->tune.sheet, j) = v;
                return NULL;
            }
        }
        if (strcmp(key, "gyro_sigma") == 0 || strcmp(key, "accel_h_sigma") == 0 ||
            strcmp(key, "accel_v_sigma") == 0) {
            const int gyro = key[0] == 'g';
            if ((gyro && !isnan(ls->tune.sheet.gyro_arw_deg_per_sqrt_h)) ||
                (!gyro && !isnan(ls->tune.sheet.accel_vrw_ug_per_sqrt_hz))) {
                return "a datasheet figure and the per-sample sigma it sets are both given: "
                       "keep one";
            }
            *(gyro ? &ls->per_sample_gyro : &ls->per_sample_accel) = 1;
        }
        if (strcmp(key, "gnss_vh_sigma") == 0 || strcmp(key, "accel_v_coupling") == 0) {
            ls->manoeuvre_given = 1;
        }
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
            if (ls->tune.key != FILTER_TUNE_NONE && strcmp(key, filter_tune_name(ls->tune.key)) == 0) {
                ls->tune.key = FILTER_TUNE_NONE; /* a value given here replaces a profile's auto */
            }
            return NULL;
        }
    }
    return "unknown key (the keys are described in host/io/filter_config.h; every output of gis run lists them with their values in its header)";
}

int filter_config_load(const char *path, gis_config *cfg, filter_tuning *tune, char *err,
                       size_t errlen)
{
    load_state ls;
    ls.cfg = *cfg;
    ls.tune = *tune; /* a profile's auto key stays unless the file sets that key */
    ls.tune_from_file = 0;
    ls.per_sample_gyro = 0;
    ls.per_sample_accel = 0;
    ls.manoeuvre_given = 0;
    if (ini_parse(path, handle, &ls, err, errlen) != 0) {
        return -1;
    }
    if (gis_config_check(&ls.cfg) != GIS_OK) {
        snprintf(err, errlen, "%s: configuration out of range (a σ or length is zero or "
                 "negative, or dt_max > %g s)", path, GIS_DT_MAX_S);
        return -1;
    }
    if (ls.tune.key == FILTER_TUNE_G3_SLOPE_PSD &&
        ls.cfg.anomaly.kind != GIS_ANOMALY_SECOND_ORDER) {
        snprintf(err, errlen, "%s: g3_slope_psd_per_m3 = auto needs model = second_order", path);
        return -1;
    }
    if (ls.tune.key == FILTER_TUNE_G3_PSD && ls.cfg.anomaly.kind == GIS_ANOMALY_GAUSS_MARKOV) {
        snprintf(err, errlen, "%s: g3_psd_per_m = auto needs model = random_walk or second_order",
                 path);
        return -1;
    }
    ls.tune.sheet.per_sample_gyro |= ls.per_sample_gyro;
    ls.tune.sheet.per_sample_accel |= ls.per_sample_accel;
    ls.tune.sheet.manoeuvre_given |= ls.manoeuvre_given;
    *cfg = ls.cfg;
    *tune = ls.tune;
    return 0;
}

void filter_profile_apply(int gnss_input, int postprocess, gis_config *cfg,
                          filter_tuning *tune)
{
    if (gnss_input) {
        cfg->scheme = GIS_SCHEME_RADIUS_3D;
        cfg->sensors.radius_sigma = (gis_real)0.03;
        cfg->sensors.radius_gm_sigma = (gis_real)0.03;
        cfg->sensors.radius_gm_tau = (gis_real)300.0;
        cfg->sensors.rdot_sigma = (gis_real)0.5;
    }
    if (postprocess) {
        cfg->align_s = (gis_real)1e9;
        cfg->anomaly.kind = GIS_ANOMALY_SECOND_ORDER;
        cfg->anomaly.g3_psd_per_m = (gis_real)0.0;
        cfg->anomaly.g3s_sigma0 = (gis_real)1e-8;
        tune->key = FILTER_TUNE_G3_SLOPE_PSD;
        cfg->anomaly.g3s_psd_per_m3 = (gis_real)1e-20; /* placeholder inside the range */
    }
}

void filter_tune_range(filter_tune_key key, double *log10_lo, double *log10_hi)
{
    if (key == FILTER_TUNE_ACCEL_VRW) {
        *log10_lo = -1.0; /* µg/√Hz: 0.1 (better than any navigation grade) to 1000 */
        *log10_hi = 3.0;
    } else if (key == FILTER_TUNE_GYRO_ARW) {
        *log10_lo = -5.0; /* °/√h: 1e-5 (a cold-atom or the paper's platform) to 1 */
        *log10_hi = 0.0;
    } else if (key == FILTER_TUNE_G3_SLOPE_PSD) {
        *log10_lo = -24.0; /* (m/s²)²/m³ */
        *log10_hi = -16.0;
    } else {
        *log10_lo = -16.0; /* (m/s²)²/m */
        *log10_hi = -9.0;
    }
}

const char *filter_tune_name(filter_tune_key key)
{
    return key == FILTER_TUNE_G3_SLOPE_PSD ? "g3_slope_psd_per_m3"
           : key == FILTER_TUNE_ACCEL_VRW  ? "accel_vrw_ug_per_sqrt_hz"
           : key == FILTER_TUNE_GYRO_ARW   ? "gyro_arw_deg_per_sqrt_h"
                                           : "g3_psd_per_m";
}

void filter_tune_apply(filter_tune_key key, double value, double h, gis_config *cfg)
{
    if (key == FILTER_TUNE_ACCEL_VRW) {
        cfg->sensors.accel_h_sigma = (gis_real)accel_sigma_of_vrw(value, h);
        cfg->sensors.accel_v_sigma = cfg->sensors.accel_h_sigma;
    } else if (key == FILTER_TUNE_GYRO_ARW) {
        cfg->sensors.gyro_sigma = (gis_real)gyro_sigma_of_arw(value, h);
    } else if (key == FILTER_TUNE_G3_SLOPE_PSD) {
        cfg->anomaly.g3s_psd_per_m3 = (gis_real)value;
    } else if (key == FILTER_TUNE_G3_PSD) {
        cfg->anomaly.g3_psd_per_m = (gis_real)value;
    }
}

void filter_config_write(FILE *fp, const char *prefix, const gis_config *cfg,
                         const filter_tuning *tune)
{
    static const char *const models[] = {"random_walk", "gauss_markov", "second_order"};
    static const char *const sections[] = {"filter", "sensors", "anomaly"};
    size_t s;
    size_t i;
    for (s = 0; s < sizeof sections / sizeof sections[0]; ++s) {
        fprintf(fp, "%s[%s]\n", prefix, sections[s]);
        if (s == 0) {
            fprintf(fp, "%sscheme = %s\n", prefix, filter_scheme_name(cfg->scheme));
            fprintf(fp, "%sgate_max_rejects = %d\n", prefix, cfg->gate_max_rejects);
        } else if (s == 2) {
            fprintf(fp, "%smodel = %s\n", prefix, models[cfg->anomaly.kind]);
            fprintf(fp, "%sestimate_g12 = %d\n", prefix, cfg->anomaly.estimate_g12);
        }
        for (i = 0; i < sizeof real_keys / sizeof real_keys[0]; ++i) {
            const double v = (double)*(const gis_real *)((const char *)cfg + real_keys[i].offset);
            const char *k = real_keys[i].key;
            const int is_auto =
                tune && ((tune->key != FILTER_TUNE_NONE && strcmp(k, filter_tune_name(tune->key)) == 0) ||
                         (imu_datasheet_is_auto(&tune->sheet, FILTER_TUNE_GYRO_ARW) &&
                          strcmp(k, "gyro_sigma") == 0) ||
                         (imu_datasheet_is_auto(&tune->sheet, FILTER_TUNE_ACCEL_VRW) &&
                          (strcmp(k, "accel_h_sigma") == 0 || strcmp(k, "accel_v_sigma") == 0)));
            if (strcmp(real_keys[i].section, sections[s]) == 0) {
                fprintf(fp, "%s%s = %.15g%s\n", prefix, real_keys[i].key, v,
                        is_auto ? "   ; chosen by the innovation likelihood (auto)" : "");
            }
        }
    }
    if (tune && tune->sheet.accel_bias_instability_ug > 0.0) {
        /* not a per-sample σ of the sections above: the smoother's σ given f3 needs it */
        fprintf(fp, "%s[sensors]\n%saccel_bias_instability_ug = %.15g\n"
                "%saccel_bias_instability_s = %.15g\n", prefix, prefix,
                tune->sheet.accel_bias_instability_ug, prefix, tune->sheet.accel_bias_instability_s);
    }
    if (tune && (tune->has_lever_arm || !isnan(tune->heading_aid_s))) {
        fprintf(fp, "%s[strapdown]\n", prefix);
    }
    if (tune && tune->has_lever_arm) {
        fprintf(fp, "%slever_arm = %.15g, %.15g, %.15g\n", prefix, tune->lever_arm[0],
                tune->lever_arm[1], tune->lever_arm[2]);
    }
    if (tune && !isnan(tune->heading_aid_s)) {
        fprintf(fp, "%sheading_aid_s = %.15g\n", prefix, tune->heading_aid_s);
    }
}
