/* Filter configuration files (INI) for `gis run --config FILE`.
 * Every key is optional; absent keys keep gis_config_default() (docs/design.md §5). SI units.
 *
 *   [filter]   scheme = dalembert-2d | radius-3d
 *              gate_sigma, gate_max_rejects, dt_max (s), q_sigma0 (m), p_sigma0 (m/s),
 *              align_s (s, start-up alignment window; 0 = off)
 *   [sensors]  accel_h_sigma, accel_v_sigma (m/s²), gyro_sigma (rad/s),
 *              radius_sigma (m), rdot_sigma (m/s), rddot_sigma (m/s²)   — σ per sample;
 *              or the IMU's datasheet, for any rate: gyro_arw_deg_per_sqrt_h,
 *              gyro_bias_deg_per_h, accel_vrw_ug_per_sqrt_hz, accel_bias_ug,
 *              accel_scale_factor_ppm, accel_bias_instability_ug with its correlation
 *              time accel_bias_instability_s (imu_datasheet_apply; not together with the
 *              per-sample key they set);
 *   [strapdown] lever_arm = x, y, z (m, body axes of the log, IMU to GNSS antenna; over
 *              the log's "# lever_arm=" header line); heading_aid_s (s, window of the
 *              in-flight heading aid, docs/design.md §11c; 0 = off);
 *              radius_gm_sigma (m), radius_gm_tau (s): the correlated (Gauss–Markov) part
 *              of the GNSS radius error, a state of radius-3d when radius_gm_sigma > 0
 *   [anomaly]  model = random_walk | gauss_markov, g3_psd_per_m ((m/s²)²/m),
 *              g3_sigma (m/s²), g3_corr_length (m), g3_sigma0 (m/s²), estimate_g12 (0|1),
 *              g12_psd_per_m, g12_sigma0, f3_sigma0 (m/s²), f3_psd ((m/s²)²/s),
 *              min_speed (m/s);
 *              model = second_order (integrated random walk along track, the slope state of
 *              build/gis): g3_slope_psd_per_m3 ((m/s²)²/m³), g3_slope_sigma0 ((m/s²)/m),
 *              with g3_psd_per_m as an extra random walk on g3 itself (may be 0)
 *
 * "auto" as the value of g3_psd_per_m or g3_slope_psd_per_m3 (one of them) asks gis run to
 * choose it by the innovation likelihood of the whole line (tune.h), searched over
 * filter_tune_range(); for a posteriori runs only: a flight computer has no whole line. */
#ifndef GIS_HOST_FILTER_CONFIG_H
#define GIS_HOST_FILTER_CONFIG_H

#include <stddef.h>
#include <stdio.h>

#include "csv_read.h"
#include "gis/gis_config.h"

/* Parse a scheme name; 0 ok, -1 unknown. */
int filter_scheme_from_name(const char *name, gis_scheme *out);
const char *filter_scheme_name(gis_scheme scheme);

/* A key chosen by the innovation likelihood: the anomaly model's (an "auto" of [anomaly])
 * and the IMU's noise figures (an "auto" datasheet figure, or a strapdown log that states
 * none: README "Sensor noise from the line"). */
typedef enum {
    FILTER_TUNE_NONE,
    FILTER_TUNE_G3_PSD,
    FILTER_TUNE_G3_SLOPE_PSD,
    FILTER_TUNE_ACCEL_VRW, /* accel_vrw_ug_per_sqrt_hz, µg/√Hz: accel_h_sigma, accel_v_sigma */
    FILTER_TUNE_GYRO_ARW   /* gyro_arw_deg_per_sqrt_h, °/√h: gyro_sigma */
} filter_tune_key;

/* A datasheet figure given as "auto": estimated from the line (any value < 0 in a sheet). */
#define DATASHEET_AUTO (-1.0)
/* Where the search of an auto noise figure starts, the other figure still unknown: the
 * middle of its range (filter_tune_range), over-stated for a navigation-grade IMU, which
 * costs little, where an under-stated gyro would hide a Schuler oscillation. */
#define DATASHEET_AUTO_START_ARW 3e-3  /* °/√h */
#define DATASHEET_AUTO_START_VRW 10.0  /* µg/√Hz */

/* The IMU's noise as a datasheet gives it, for any sampling rate ([sensors] keys of
 * --config, or "# key=value" header lines of the IMU log; NAN where not given). */
typedef struct {
    /* each figure: NAN not given, DATASHEET_AUTO to be estimated from the line */
    double gyro_arw_deg_per_sqrt_h;  /* °/√h, gyro angle random walk */
    double gyro_bias_deg_per_h;      /* °/h, gyro bias (no state: recorded only) */
    double accel_vrw_ug_per_sqrt_hz; /* µg/√Hz, accelerometer velocity random walk */
    double accel_bias_ug;            /* µg, accelerometer bias */
    double accel_scale_factor_ppm;   /* ppm, accelerometer scale factor: on the vertical,
                                        which carries 1 g, a constant error of as many µg */
    double accel_bias_instability_ug; /* µg, σ of the accelerometer bias's in-run wander, a
                                         first-order Gauss–Markov process */
    double accel_bias_instability_s;  /* s, its correlation time */
    int per_sample_gyro;  /* 1: the configuration file set gyro_sigma itself, which a log
                             header's ARW then does not replace */
    int per_sample_accel; /* 1: it set accel_h_sigma or accel_v_sigma (likewise the VRW) */
    int manoeuvre_given;  /* 1: it set gnss_vh_sigma or accel_v_coupling, which the
                             datasheet's defaults for them then do not replace */
} imu_datasheet;

/* What a datasheet brings besides its figures (docs/design.md §11b): a log that states its
 * IMU is a real one, flown with manoeuvres, so the GNSS horizontal velocity holds the
 * horizontal channel (σ for a velocity from the ±1 s fit of gnss_feed_navigation, whose
 * successive values share fixes) and the turns' vertical counts for less. */
#define DATASHEET_GNSS_VH_SIGMA 0.05     /* m/s */
#define DATASHEET_ACCEL_V_COUPLING 0.02  /* 1 */

typedef struct {
    filter_tune_key key; /* the key given as auto, or FILTER_TUNE_NONE */
    imu_datasheet sheet; /* the datasheet keys of the file (NAN: not given) */
    int has_lever_arm;   /* 1: [strapdown] lever_arm was given */
    double heading_aid_s; /* s, [strapdown] heading_aid_s: the in-flight heading aid's
                             window (0: off); NAN: not given (the front end's 10 s) */
    double lever_arm[3]; /* m, IMU to GNSS antenna in the log's body axes (over its header) */
} filter_tuning;

/* An empty datasheet (every figure NAN). */
void imu_datasheet_clear(imu_datasheet *sheet);

/* The figures of "# key=value" header lines of an IMU log (the same seven key names) for
 * those sheet does not have: the configuration file's keys override the log's. 0 ok; −1
 * with the message in err for a header value that is not a finite number ≥ 0. */
int imu_datasheet_from_header(imu_datasheet *sheet, const csv_reader *rd, char *err,
                              size_t errlen);

/* 1 when the sheet holds any figure (an auto one included). */
int imu_datasheet_given(const imu_datasheet *sheet);

/* The reason a sheet cannot be used (a bias instability without its correlation time, or
 * a correlation time alone), or NULL when it can. */
const char *imu_datasheet_incomplete(const imu_datasheet *sheet);

/* The accelerometer bias instability in SI for the smoother's σ given f3 (bias_drift.h):
 * sigma (m/s²) and tau_s (s), both 0 when none is stated. */
void imu_datasheet_bias_drift(const imu_datasheet *sheet, double *sigma, double *tau_s);

/* 1 when the noise figure of key (FILTER_TUNE_ACCEL_VRW or FILTER_TUNE_GYRO_ARW) is auto. */
int imu_datasheet_is_auto(const imu_datasheet *sheet, filter_tune_key key);

/* A strapdown log that states no noise (no figure in its header or the configuration, no
 * per-sample σ in the configuration): its gyro ARW and accelerometer VRW become auto, as a
 * real IMU's noise is not the paper's. Returns 1 if it changed the sheet. */
int imu_datasheet_auto_unstated(imu_datasheet *sheet);

/* The per-sample σ of the filter from the datasheet and the IMU's sampling interval h (s):
 *   gyro_sigma = ARW·(π/180)/60 / √h   (rad/s; ARW in °/√h is (π/180)/60 rad/√s per unit)
 *   accel_h_sigma = accel_v_sigma = VRW·9.80665e-6 / √h   (m/s²)
 *   f3_sigma0 = √(bias² + SF² + BI²)·9.80665e-6   (m/s², the initial σ of the vertical
 *              bias state: bias in µg, the scale factor SF in ppm of the 1 g the vertical
 *              accelerometer carries, independent of the bias, and the bias instability
 *              BI's value at the start)
 * The bias instability's wander during the line is not a filter state: gis run --smooth
 * adds it to σ given f3 (bias_drift.h).
 * A figure of 0 (a perfect sensor) keeps the configuration's σ: the filter needs σ > 0.
 * Writes what it did into note ("" when the sheet is empty). */
void imu_datasheet_apply(const imu_datasheet *sheet, double h, gis_config *cfg, char *note,
                         size_t notelen);

/* Apply the keys of path on top of cfg; 0 ok, -1 with a message naming file:line:key.
 * tune comes in with the caller's (a profile's) auto key, FILTER_TUNE_NONE for none, and
 * receives the key that is auto after the file: the file's own auto key, else the
 * caller's unless the file gives that key a value (cfg then holds a placeholder). */
int filter_config_load(const char *path, gis_config *cfg, filter_tuning *tune, char *err,
                       size_t errlen);

/* Built-in starting points of gis run, before a --config file (docs/design.md §7a); the
 * flight profile is gis_config_default() (with gnss_solution its GNSS part), the
 * postprocess profile is the default of gis run --smooth (--profile chooses):
 *   gnss_solution = 1 (--gnss): radius-3d, the GNSS radius measured directly with the
 *     solution's per-epoch σ and its correlated error as a Gauss–Markov state
 *     (radius_gm_sigma 0.03 m, radius_gm_tau 300 s, a PPK/PPP height's minutes-long wander),
 *     rdot_sigma 0.5 m/s for the start (ṙ from fix differences);
 *   postprocess = 1 (--smooth, or --profile postprocess): level-platform aiding over the whole line
 *     (align_s = 1e9), the second-order along-track anomaly model with
 *     g3_slope_psd_per_m3 = auto and no extra random walk on g3 — what
 *     host/configs/postprocess.ini sets for streams. */
void filter_profile_apply(int gnss_solution, int postprocess, gis_config *cfg,
                          filter_tuning *tune);

/* Write every key of cfg, defaults included, each line led by prefix (section headers,
 * then "key = value"; the auto key, if any, marked with its chosen value): with prefix ""
 * a --config file that reproduces the run (gis run --config-out), with "# config: " the
 * estimate header's lines. */
void filter_config_write(FILE *fp, const char *prefix, const gis_config *cfg,
                         const filter_tuning *tune);

/* Search range of an auto key, log10 of its unit ((m/s²)²/m, (m/s²)²/m³, µg/√Hz, °/√h). */
void filter_tune_range(filter_tune_key key, double *log10_lo, double *log10_hi);
const char *filter_tune_name(filter_tune_key key);
/* Set the auto key's value in cfg; h (s) is the IMU's sampling interval, which turns a noise
 * figure into the per-sample σ (imu_datasheet_apply's formulas). */
void filter_tune_apply(filter_tune_key key, double value, double h, gis_config *cfg);

#endif
