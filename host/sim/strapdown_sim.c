#include "strapdown_sim.h"

#include "geodesy.h"
#include "track.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define UG (GEO_STD_GRAVITY * 1e-6) /* m/s² per µg */
/* second turbulence line: period ratio and amplitude ratio to the first */
#define TURB_RATIO 0.37
#define TURB_SECOND 0.5

void strapdown_grade(int grade, strapdown_grade_figures *f)
{
    memset(f, 0, sizeof *f);
    f->gyro_gm_tau_s = 3600.0;
    f->accel_gm_tau_s = 3600.0;
    if (grade == SCN_GRADE_NAVIGATION) {
        /* ring-laser class (HG9900, iMAR RQH): 0.0018 °/√h and 0.002 °/h, 10 µg/√Hz and 25 µg,
         * with the instability, scale factor and non-orthogonality of that class */
        f->gyro_arw_deg_sqrt_h = 0.0018;
        f->gyro_bias_deg_h = 0.002;
        f->gyro_gm_deg_h = 0.0005;
        f->gyro_sf_ppm = 5.0;
        f->gyro_nonorth_rad = 1e-5;
        f->accel_vrw_ug_sqrt_hz = 10.0;
        f->accel_bias_ug = 25.0;
        f->accel_gm_ug = 2.0;
        f->accel_sf_ppm = 50.0;
        f->accel_nonorth_rad = 5e-5;
    } else if (grade == SCN_GRADE_TACTICAL) {
        /* fibre-optic or MEMS tactical class */
        f->gyro_arw_deg_sqrt_h = 0.1;
        f->gyro_bias_deg_h = 1.0;
        f->gyro_gm_deg_h = 0.5;
        f->gyro_gm_tau_s = 600.0;
        f->gyro_sf_ppm = 300.0;
        f->gyro_nonorth_rad = 5e-4;
        f->accel_vrw_ug_sqrt_hz = 100.0;
        f->accel_bias_ug = 1000.0;
        f->accel_gm_ug = 200.0;
        f->accel_gm_tau_s = 600.0;
        f->accel_sf_ppm = 300.0;
        f->accel_nonorth_rad = 5e-4;
    }
}

/* A turbulence angle (rad) and its rate (rad/s). */
static void turbulence(double amp_deg, double period, double pa, double pb, double t,
                       double *a, double *ad)
{
    const double w1 = 2.0 * PI / period;
    const double w2 = w1 / TURB_RATIO;
    const double amp = amp_deg * DEG;
    *a = amp * (sin(w1 * t + pa) + TURB_SECOND * sin(w2 * t + pb));
    *ad = amp * (w1 * cos(w1 * t + pa) + TURB_SECOND * w2 * cos(w2 * t + pb));
}

void strapdown_attitude(const scenario *scn, double t, double q_bp[4], double w_pb_b[3])
{
    const scn_strapdown *sd = &scn->sd;
    track_course tc;
    double psi, th, thd, ph, phd, bank, bank_dot, a_lat;
    double qz[4], qy[4], qx[4], a[4], b[4], qa[4], qm[4];
    /* NED → ENU: the rotation of π about (1, 1, 0)/√2 */
    const double qt[4] = {0.0, sqrt(0.5), sqrt(0.5), 0.0};
    double wa[3];
    track_course_at(scn, t, &tc);
    psi = tc.psi + sd->crab_deg * DEG;
    turbulence(sd->pitch_amp_deg, sd->pitch_period, 0.3, 1.7, t, &th, &thd);
    turbulence(sd->roll_amp_deg, sd->roll_period, 2.1, 0.4, t, &ph, &phd);
    th += sd->pitch_deg * DEG;
    /* a coordinated turn banks the airframe into the centripetal acceleration V ψ̇:
     * tan(bank) = V ψ̇ / g, positive (right wing down) turning right; its rate follows ψ̈ */
    a_lat = scn->speed * tc.psi_dot / GEO_STD_GRAVITY;
    bank = atan(a_lat);
    bank_dot = scn->speed * tc.psi_ddot / GEO_STD_GRAVITY / (1.0 + a_lat * a_lat);
    ph += bank;
    phd += bank_dot;
    qz[0] = cos(psi / 2); qz[1] = 0; qz[2] = 0; qz[3] = sin(psi / 2);
    qy[0] = cos(th / 2); qy[1] = 0; qy[2] = sin(th / 2); qy[3] = 0;
    qx[0] = cos(ph / 2); qx[1] = sin(ph / 2); qx[2] = 0; qx[3] = 0;
    quat_mul(qz, qy, a);
    quat_mul(a, qx, b);
    quat_mul(qt, b, qa); /* airframe → ENU */
    /* airframe rate relative to the level frame, airframe axes, of the yaw-pitch-roll angles:
     * (φ̇ − ψ̇ sin θ, θ̇ cos φ + ψ̇ cos θ sin φ, −θ̇ sin φ + ψ̇ cos θ cos φ) */
    wa[0] = phd - tc.psi_dot * sin(th);
    wa[1] = thd * cos(ph) + tc.psi_dot * cos(th) * sin(ph);
    wa[2] = -thd * sin(ph) + tc.psi_dot * cos(th) * cos(ph);
    {
        /* the IMU's axes in the airframe: roll, pitch, yaw of the misalignment */
        const double mr = sd->misalign_deg[0] * DEG, mp = sd->misalign_deg[1] * DEG;
        const double my = sd->misalign_deg[2] * DEG;
        const double mz[4] = {cos(my / 2), 0, 0, sin(my / 2)};
        const double myy[4] = {cos(mp / 2), 0, sin(mp / 2), 0};
        const double mx[4] = {cos(mr / 2), sin(mr / 2), 0, 0};
        double c[4];
        quat_mul(mz, myy, c);
        quat_mul(c, mx, qm); /* IMU → airframe */
    }
    quat_mul(qa, qm, q_bp);
    quat_rotate_inv(qm, wa, w_pb_b);
}

static double gauss(sim_rng *r)
{
    return sim_rng_gauss(r);
}

void strapdown_sensors_init(strapdown_sensors *s, int grade, unsigned long long seed,
                            unsigned stream0, int noise)
{
    sim_rng turn_on;
    int i, j;
    memset(s, 0, sizeof *s);
    strapdown_grade(noise ? grade : SCN_GRADE_PERFECT, &s->fig);
    s->noise = noise;
    sim_rng_seed(&turn_on, seed, stream0);
    sim_rng_seed(&s->rng_g, seed, stream0 + 1u);
    sim_rng_seed(&s->rng_a, seed, stream0 + 2u);
    sim_rng_seed(&s->rng_gm, seed, stream0 + 3u);
    for (i = 0; i < 3; ++i) {
        s->gyro_bias[i] = s->fig.gyro_bias_deg_h * DEG / 3600.0 * gauss(&turn_on);
        s->accel_bias[i] = s->fig.accel_bias_ug * UG * gauss(&turn_on);
        s->gyro_gm[i] = s->fig.gyro_gm_deg_h * DEG / 3600.0 * gauss(&turn_on);
        s->accel_gm[i] = s->fig.accel_gm_ug * UG * gauss(&turn_on);
        for (j = 0; j < 3; ++j) {
            s->gyro_m[i][j] = i == j ? s->fig.gyro_sf_ppm * 1e-6 * gauss(&turn_on)
                                     : s->fig.gyro_nonorth_rad * gauss(&turn_on);
            s->accel_m[i][j] = i == j ? s->fig.accel_sf_ppm * 1e-6 * gauss(&turn_on)
                                      : s->fig.accel_nonorth_rad * gauss(&turn_on);
        }
    }
}

int strapdown_body_rates(truth_sim *ts, const scenario *scn, double t, double w_b[3], double f_b[3],
                      char *err, size_t errlen)
{
    truth_epoch te;
    double q[4], w_pb[3], w_ip_b[3];
    int i;
    if (truth_sim_at(ts, t, &te, err, errlen) != 0) {
        return -1;
    }
    strapdown_attitude(scn, t, q, w_pb);
    quat_rotate_inv(q, te.w, w_ip_b);
    quat_rotate_inv(q, te.f, f_b);
    for (i = 0; i < 3; ++i) {
        w_b[i] = w_ip_b[i] + w_pb[i];
    }
    return 0;
}

int strapdown_true_increments(truth_sim *ts, const scenario *scn, double t0, double t1,
                              double dtheta[3], double dv[3], char *err, size_t errlen)
{
    /* Gauss–Legendre, three nodes on [0, 1]: ½ ∓ √(3/5)/2 and ½, weights 5/18, 8/18, 5/18 */
    const double c = 0.5 * sqrt(0.6);
    const double nodes[3] = {0.5 - c, 0.5, 0.5 + c};
    const double weights[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
    const double h = t1 - t0;
    int k, i;
    for (i = 0; i < 3; ++i) {
        dtheta[i] = 0.0;
        dv[i] = 0.0;
    }
    for (k = 0; k < 3; ++k) {
        double w_b[3], f_b[3];
        if (strapdown_body_rates(ts, scn, t0 + nodes[k] * h, w_b, f_b, err, errlen) != 0) {
            return -1;
        }
        for (i = 0; i < 3; ++i) {
            dtheta[i] += weights[k] * h * w_b[i];
            dv[i] += weights[k] * h * f_b[i];
        }
    }
    return 0;
}

void strapdown_measure(strapdown_sensors *s, double h, const double dtheta[3],
                       const double dv[3], double dtheta_m[3], double dv_m[3])
{
    const double arw = s->fig.gyro_arw_deg_sqrt_h * DEG / 60.0;   /* rad/√s */
    const double vrw = s->fig.accel_vrw_ug_sqrt_hz * UG;          /* m/s/√s */
    const double ag = exp(-h / s->fig.gyro_gm_tau_s);
    const double aa = exp(-h / s->fig.accel_gm_tau_s);
    const double sg = s->fig.gyro_gm_deg_h * DEG / 3600.0 * sqrt(1.0 - ag * ag);
    const double sa = s->fig.accel_gm_ug * UG * sqrt(1.0 - aa * aa);
    int i, j;
    for (i = 0; i < 3; ++i) {
        double eg = (s->gyro_bias[i] + s->gyro_gm[i]) * h;
        double ea = (s->accel_bias[i] + s->accel_gm[i]) * h;
        for (j = 0; j < 3; ++j) {
            eg += s->gyro_m[i][j] * dtheta[j];
            ea += s->accel_m[i][j] * dv[j];
        }
        if (s->noise) {
            eg += arw * sqrt(h) * gauss(&s->rng_g);
            ea += vrw * sqrt(h) * gauss(&s->rng_a);
        }
        dtheta_m[i] = dtheta[i] + eg;
        dv_m[i] = dv[i] + ea;
    }
    for (i = 0; i < 3; ++i) {
        /* the bias instability moves on to the next sample */
        s->gyro_gm[i] = ag * s->gyro_gm[i] + (s->noise ? sg * gauss(&s->rng_gm) : 0.0);
        s->accel_gm[i] = aa * s->accel_gm[i] + (s->noise ? sa * gauss(&s->rng_gm) : 0.0);
    }
}

void strapdown_platform_errors(strapdown_sensors *s, double h, const double w[3],
                               const double f[3], double ew[3], double ef[3])
{
    double dth[3], dv[3], dth_m[3], dv_m[3];
    int i;
    for (i = 0; i < 3; ++i) {
        dth[i] = h * w[i];
        dv[i] = h * f[i];
    }
    strapdown_measure(s, h, dth, dv, dth_m, dv_m);
    for (i = 0; i < 3; ++i) {
        ew[i] = (dth_m[i] - dth[i]) / h;
        ef[i] = (dv_m[i] - dv[i]) / h;
    }
}
