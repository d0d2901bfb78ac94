/* Configuration of the flight filter: sensor error specification, anomaly and sensor
 * error models, and numerical safeguards. gis_config_default() gives the paper's
 * experiment (docs/design.md §5), so a stream with those errors needs no configuration.
 *
 * Sensor errors are white per sample with the σ given, whatever the sampling rate, as
 * in the paper; a noise density n (unit/√Hz) corresponds to σ = n/√dt. */
#ifndef GIS_CONFIG_H
#define GIS_CONFIG_H

#include "gis_real.h"
#include "gis_state.h"
#include "gis_status.h"

#define GIS_DT_MAX_S 16.0 /* s, the largest dt_max a configuration may set */

/* White errors of the measured inputs, one σ per sample (docs/design.md §5). */
typedef struct {
    gis_real accel_h_sigma; /* m/s², f1 and f2 (paper: 1e-3) */
    gis_real accel_v_sigma; /* m/s², white part of f3 (paper: 1e-6) */
    gis_real accel_v_coupling; /* 1 (m/s² of f3 per m/s² of horizontal acceleration), the
                                  white part of f3 that grows with |f_h + g_h|: in a turn the bank
                                  projects the horizontal accelerometers' biases and the
                                  frame's tilt into the vertical (docs/design.md §11b);
                                  0: none (the paper) */
    gis_real gyro_sigma;    /* rad/s, ν1 ν2 ν3 (paper: 0.001 °/h) */
    gis_real radius_sigma;  /* m, ε on r̃ (paper: 1) */
    gis_real rdot_sigma;    /* m/s, ε1 on ṙ̃ (our default: 0.01) */
    gis_real rddot_sigma;   /* m/s², ε2 on r̈̃ (paper: 5e-4) */
    gis_real radius_gm_sigma; /* m, stationary σ of the correlated GNSS radius error
                                 (radius-3d; 0: none, the paper's white ε only) */
    gis_real radius_gm_tau;   /* s, its correlation time */
    gis_real gnss_vh_sigma;   /* m/s, σ of the GNSS horizontal velocity vh (docs/design.md
                                 §11b: it holds the horizontal channel, whose velocity error
                                 reaches the vertical through the Coriolis terms); 0: not
                                 used (the paper: the radius only) */
} gis_sensor_spec;

/* How g evolves along track. The anomaly is a function of position, so its model is
 * parametrised per distance travelled; the filter converts with the current speed. */
typedef enum {
    GIS_ANOMALY_RANDOM_WALK = 0, /* dg/ds = w, PSD of w in (m/s²)²/m */
    GIS_ANOMALY_GAUSS_MARKOV = 1, /* dg/ds = −g/L + w, stationary σ, correlation length L */
    GIS_ANOMALY_SECOND_ORDER = 2  /* dg/ds = s + w, ds/ds = w_s (integrated random walk);
                                     needs a build with GIS_G3_SLOPE_STATE (12 states) */
} gis_anomaly_kind;

typedef struct {
    gis_anomaly_kind kind;
    gis_real g3_psd_per_m;     /* (m/s²)²/m, random-walk PSD along track */
    gis_real g3_sigma;         /* m/s², stationary σ (Gauss–Markov) */
    gis_real g3_corr_length_m; /* m, correlation length L (Gauss–Markov) */
    gis_real g3_sigma0;        /* m/s², initial σ of g3 */
    int estimate_g12;          /* 0: g1, g2 frozen at 0 as in the paper; 1: random walks */
    gis_real g12_psd_per_m;    /* (m/s²)²/m, their PSD along track */
    gis_real g12_sigma0;       /* m/s², their initial σ */
    gis_real f3_sigma0;        /* m/s², initial σ of the f3 bias */
    gis_real f3_psd;           /* (m/s²)²/s, random-walk PSD of f3 (0: constant bias) */
    gis_real min_speed;        /* m/s, floor of the speed used for the conversion */
    gis_real g3s_psd_per_m3;   /* (m/s²)²/m³, PSD of the slope's random walk (second order) */
    gis_real g3s_sigma0;       /* (m/s²)/m, initial σ of the slope (second order) */
} gis_anomaly_model;

typedef struct {
    gis_scheme scheme;
    gis_sensor_spec sensors;
    gis_anomaly_model anomaly;
    gis_real q_sigma0;      /* m, initial σ of δq1 δq2 (radius-3d starts δq3 from the first
                               fix's σ, r_sigma or the radius spec) */
    gis_real p_sigma0;      /* m/s, initial σ of δp (0: from the gyro and radius spec) */
    gis_real gate_sigma;    /* innovation gate in σ: reject when y²/S > gate²; 0 = off */
    int gate_max_rejects;   /* consecutive rejections after which one update is forced */
    gis_real dt_max;        /* s, longest accepted interval between epochs */
    gis_real align_s;       /* s, start-up window of the level-platform alignment
                               pseudo-measurement p1 = ω̃2 r̃, p2 = −ω̃1 r̃ (0: off) */
    gis_real var_floor[GIS_NX]; /* variance floors, state units squared */
    gis_real var_cap[GIS_NX];   /* variance caps, state units squared */
} gis_config;

/* Fill cfg with the defaults for scheme (the paper's errors, docs/design.md §5). */
void gis_config_default(gis_config *cfg, gis_scheme scheme);

/* GIS_OK when every field is finite and in range, GIS_ERR_CONFIG otherwise. */
gis_status gis_config_check(const gis_config *cfg);

#endif
