#include "gis/gis_config.h"

#include <stddef.h>


/* 0.001 °/h in rad/s (docs/design.md §5) */
#define GYRO_SIGMA_PAPER (0.001 * 3.14159265358979323846 / 180.0 / 3600.0)

void gis_config_default(gis_config *cfg, gis_scheme scheme)
{
    int i;
    cfg->scheme = scheme;
    cfg->sensors.accel_h_sigma = GIS_R(1e-3);
    cfg->sensors.accel_v_sigma = GIS_R(1e-6);
    cfg->sensors.accel_v_coupling = GIS_R(0.0);
    cfg->sensors.gnss_vh_sigma = GIS_R(0.0);
    cfg->sensors.gyro_sigma = GIS_R(GYRO_SIGMA_PAPER);
    cfg->sensors.radius_sigma = GIS_R(1.0);
    cfg->sensors.rdot_sigma = GIS_R(0.01);
    cfg->sensors.rddot_sigma = GIS_R(5e-4);
    cfg->sensors.radius_gm_sigma = GIS_R(0.0);
    cfg->sensors.radius_gm_tau = GIS_R(300.0);

    cfg->anomaly.kind = GIS_ANOMALY_RANDOM_WALK;
    /* Random walk along track, (m/s²)²/m. 5e-13 gave the lowest causal RMS on the paper
     * flight (gistools.study), but its g3 NEES over a 50-seed Monte Carlo averaged 1.41,
     * at the upper 95 % chi-square bound; 7e-13 centres it (1.08) for ~1 % more RMS.
     * About (8e-5 m/s²)² per 10 km: anomalies of tens of mGal over tens of km. */
    cfg->anomaly.g3_psd_per_m = GIS_R(7e-13);
    cfg->anomaly.g3_sigma = GIS_R(3e-4);
    cfg->anomaly.g3_corr_length_m = GIS_R(2e4);
    cfg->anomaly.g3_sigma0 = GIS_R(1e-3);
    cfg->anomaly.estimate_g12 = 0;
    cfg->anomaly.g12_psd_per_m = GIS_R(1e-11);
    cfg->anomaly.g12_sigma0 = GIS_R(1e-3);
    /* The paper's f3 is white (σ 1e-6, in the measurement noise); the state is a bias of
     * the same size, which cannot be told from g3 without an external tie. */
    cfg->anomaly.f3_sigma0 = GIS_R(1e-6);
    cfg->anomaly.f3_psd = GIS_R(0.0);
    cfg->anomaly.min_speed = GIS_R(1.0);
    cfg->anomaly.g3s_psd_per_m3 = GIS_R(1e-20);
    cfg->anomaly.g3s_sigma0 = GIS_R(1e-8);

    cfg->q_sigma0 = GIS_R(0.01);
    cfg->p_sigma0 = GIS_R(0.0);
    cfg->gate_sigma = GIS_R(5.0);
    cfg->gate_max_rejects = 200;
    cfg->dt_max = GIS_R(10.0);
    /* The paper initialises p from one gyro sample (σν r ≈ 0.03 m/s, i.e. 0.4 mGal of
     * Schuler-period error in ẑ); holding the same relation as a measurement over the
     * first minute averages it down by √N. */
    cfg->align_s = GIS_R(60.0);
    for (i = 0; i < GIS_NX; ++i) {
        cfg->var_floor[i] = GIS_R(0.0);
        cfg->var_cap[i] = GIS_R(1.0);
    }
    for (i = GIS_DQ1; i <= GIS_DQ3; ++i) {
        cfg->var_floor[i] = GIS_R(1e-10); /* (10 µm)² */
        cfg->var_cap[i] = GIS_R(1e10);    /* (100 km)² */
    }
    for (i = GIS_DP1; i <= GIS_DP3; ++i) {
        cfg->var_floor[i] = GIS_R(1e-16); /* (10 nm/s)² */
        cfg->var_cap[i] = GIS_R(1e6);     /* (1 km/s)² */
    }
    for (i = GIS_G1; i <= GIS_F3; ++i) {
        cfg->var_floor[i] = GIS_R(1e-20); /* (1e-10 m/s² = 1e-5 mGal)² */
        cfg->var_cap[i] = GIS_R(1.0);     /* (1 m/s²)² */
    }
    cfg->var_floor[GIS_EG] = GIS_R(1e-10); /* (10 µm)² */
    cfg->var_cap[GIS_EG] = GIS_R(1e6);     /* (1 km)² */
}

static int positive(gis_real v)
{
    return gis_isfinite(v) && v > GIS_R(0.0);
}

static int non_negative(gis_real v)
{
    return gis_isfinite(v) && v >= GIS_R(0.0);
}

gis_status gis_config_check(const gis_config *cfg)
{
    const gis_sensor_spec *s;
    const gis_anomaly_model *a;
    int i;
    if (cfg == NULL) {
        return GIS_ERR_NULL;
    }
    s = &cfg->sensors;
    a = &cfg->anomaly;
    if (cfg->scheme != GIS_SCHEME_DALEMBERT_2D && cfg->scheme != GIS_SCHEME_RADIUS_3D) {
        return GIS_ERR_CONFIG;
    }
    if (!non_negative(s->accel_h_sigma) || !non_negative(s->accel_v_sigma) ||
        !non_negative(s->accel_v_coupling) || !(s->accel_v_coupling <= GIS_R(1.0)) ||
        !non_negative(s->gnss_vh_sigma) ||
        !non_negative(s->gyro_sigma) || !non_negative(s->radius_sigma) ||
        !non_negative(s->rdot_sigma) || !non_negative(s->rddot_sigma) ||
        !non_negative(s->radius_gm_sigma) || !positive(s->radius_gm_tau)) {
        return GIS_ERR_CONFIG;
    }
    /* the measurement needs some noise, or S can reach 0 */
    if (cfg->scheme == GIS_SCHEME_DALEMBERT_2D ? !positive(s->rddot_sigma)
                                               : !positive(s->radius_sigma)) {
        return GIS_ERR_CONFIG;
    }
    if (a->kind != GIS_ANOMALY_RANDOM_WALK && a->kind != GIS_ANOMALY_GAUSS_MARKOV
#ifdef GIS_G3_SLOPE_STATE
        && a->kind != GIS_ANOMALY_SECOND_ORDER
#endif
    ) {
        return GIS_ERR_CONFIG;
    }
    if (!non_negative(a->g3s_psd_per_m3) || !positive(a->g3s_sigma0)) {
        return GIS_ERR_CONFIG;
    }
    if (!non_negative(a->g3_psd_per_m) || !non_negative(a->g3_sigma) ||
        !positive(a->g3_corr_length_m) || !positive(a->g3_sigma0) ||
        !non_negative(a->g12_psd_per_m) || !positive(a->g12_sigma0) ||
        !positive(a->f3_sigma0) || !non_negative(a->f3_psd) || !positive(a->min_speed)) {
        return GIS_ERR_CONFIG;
    }
    if (a->estimate_g12 != 0 && a->estimate_g12 != 1) {
        return GIS_ERR_CONFIG;
    }
    if (!positive(cfg->q_sigma0) || !non_negative(cfg->p_sigma0) ||
        !non_negative(cfg->gate_sigma) || cfg->gate_max_rejects < 0) {
        return GIS_ERR_CONFIG;
    }
    if (!non_negative(cfg->align_s)) {
        return GIS_ERR_CONFIG;
    }
    if (!positive(cfg->dt_max) || cfg->dt_max > GIS_R(GIS_DT_MAX_S)) {
        return GIS_ERR_CONFIG;
    }
    for (i = 0; i < GIS_NX; ++i) {
        if (!non_negative(cfg->var_floor[i]) || !positive(cfg->var_cap[i]) ||
            cfg->var_floor[i] > cfg->var_cap[i]) {
            return GIS_ERR_CONFIG;
        }
    }
    return GIS_OK;
}
