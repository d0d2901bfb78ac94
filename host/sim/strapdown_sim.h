/* A strapdown IMU on the simulated line (docs/design.md §11): the airframe's attitude
 * history, the IMU's body-frame increments integrated from the CVODE truth, and the sensor
 * errors of a named grade in body axes.
 *
 * Attitude (body axes x forward, y right, z down; ENU platform axes):
 *   heading ψ = the track's course + crab; pitch θ = trim + turbulence; roll φ = turbulence;
 *   turbulence per axis A [sin(2πt/T + a) + ½ sin(2πt/(0.37 T) + b)] (a two-line spectrum:
 *   the period T and a shorter one, phases fixed), then the IMU's mounting misalignment (a
 *   fixed small rotation of its axes in the airframe's). The line is a rhumb line, so the
 *   heading is constant: there are no turns in this path model.
 *
 * Increments over (t(k−1), t(k)]: Δθ = ∫ ω_ib^b dt and Δv = ∫ f^b dt by three-point
 * Gauss–Legendre quadrature of the truth at the nodes (exact to degree 5: with turbulence
 * periods of seconds and 100 Hz sampling the rule's error is ~1e-14 of the increment), with
 * ω_ib^b = C_pb ω_ip^p + ω_pb^b (ω_pb^b from the Euler-angle rates) and f^b = C_pb F^p.
 *
 * Sensor errors, per body axis (grade names and figures in strapdown_grade_figures):
 * a turn-on bias drawn once (σ the datasheet bias), a first-order Gauss–Markov bias
 * instability, a scale factor and a non-orthogonality drawn once, and angle or velocity
 * random walk (σ = density · √h per sample). */
#ifndef GIS_HOST_STRAPDOWN_SIM_H
#define GIS_HOST_STRAPDOWN_SIM_H

#include "quat.h"
#include "scenario.h"
#include "sensor_sim.h"
#include "truth_sim.h"

typedef struct {
    double gyro_arw_deg_sqrt_h;    /* °/√h */
    double gyro_bias_deg_h;        /* °/h, σ of the turn-on bias */
    double gyro_gm_deg_h;          /* °/h, σ of the bias instability */
    double gyro_gm_tau_s;          /* s */
    double gyro_sf_ppm;            /* σ of the scale factor */
    double gyro_nonorth_rad;       /* σ of each non-orthogonality angle */
    double accel_vrw_ug_sqrt_hz;   /* µg/√Hz */
    double accel_bias_ug;          /* µg, σ of the turn-on bias */
    double accel_gm_ug;            /* µg, σ of the bias instability */
    double accel_gm_tau_s;         /* s */
    double accel_sf_ppm;
    double accel_nonorth_rad;
} strapdown_grade_figures;

/* The figures of a grade (SCN_GRADE_*). */
void strapdown_grade(int grade, strapdown_grade_figures *fig);

/* Attitude of the IMU's body axes at t: body→platform quaternion (w x y z) and the body's
 * rate relative to the platform in body axes (rad/s). */
void strapdown_attitude(const scenario *scn, double t, double q_bp[4], double w_pb_b[3]);


typedef struct {
    strapdown_grade_figures fig;
    double gyro_bias[3], accel_bias[3];   /* rad/s, m/s² */
    double gyro_m[3][3], accel_m[3][3];   /* scale factor and non-orthogonality (1) */
    double gyro_gm[3], accel_gm[3];       /* rad/s, m/s², bias instability states */
    sim_rng rng_g, rng_a, rng_gm;
    int noise;
} strapdown_sensors;

/* Draw the turn-on errors of a grade (SCN_GRADE_*) from seed streams stream0 to stream0 + 3
 * (the strapdown IMU of [strapdown] takes 20–23, the platform IMU of [imu] grade 30–33);
 * noise 0: none. */
void strapdown_sensors_init(strapdown_sensors *s, int grade, unsigned long long seed,
                            unsigned stream0, int noise);

/* A level platform carrying these sensors in its own axes E N U: the rate errors (rad/s)
 * and specific-force errors (m/s²) of the sample over h (s) ending at true rate w (rad/s)
 * and force f (m/s²), the errors of strapdown_measure on the increments h·w and h·f. */
void strapdown_platform_errors(strapdown_sensors *s, double h, const double w[3],
                               const double f[3], double ew[3], double ef[3]);

/* The body's rate ω_ib^b (rad/s) and specific force f^b (m/s²) at t, from the truth
 * (advanced to t). 0 ok, −1 with the message in err. */
int strapdown_body_rates(truth_sim *ts, const scenario *scn, double t, double w_b[3],
                         double f_b[3], char *err, size_t errlen);

/* The true increments over (t0, t1] from the truth (which must not have passed t0's
 * nodes: the caller advances in time). 0 ok, −1 with the message in err. */
int strapdown_true_increments(truth_sim *ts, const scenario *scn, double t0, double t1,
                              double dtheta[3], double dv[3], char *err, size_t errlen);

/* The measured increments: the true ones through the sensor errors over h (s). */
void strapdown_measure(strapdown_sensors *s, double h, const double dtheta[3],
                       const double dv[3], double dtheta_m[3], double dv_m[3]);

#endif
