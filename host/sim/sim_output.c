#include "sim_output.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "sim_solution.h"
#include "strapdown_sim.h"
#include "track.h"

#define PI 3.14159265358979323846

static void put(FILE *fp, double v, int last)
{
    if (isnan(v)) {
        fputs(last ? "nan\n" : "nan,", fp);
    } else {
        fprintf(fp, last ? "%.17g\n" : "%.17g,", v);
    }
}

int sim_output_open(sim_output *c, const char *dir, int strapdown, char *err, size_t errlen)
{
    static const char *const names[SIM_N_OUT] = {"stream.csv", "truth.csv", "masses.csv",
                                                 "imu.csv", "gnss.pos", "imu_body.csv",
                                                 "imu_ref.csv", "gnss_imu.pos"};
    c->n_out = strapdown ? SIM_N_OUT : SIM_N_PLATFORM;
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        snprintf(err, errlen, "%s: cannot create directory: %s", dir, strerror(errno));
        return -1;
    }
    for (c->opened = 0; c->opened < c->n_out; ++c->opened) {
        snprintf(c->path[c->opened], sizeof c->path[c->opened], "%s/%s", dir, names[c->opened]);
        if (out_open(&c->of[c->opened], c->path[c->opened], err, errlen) != 0) {
            return -1;
        }
    }
    return 0;
}

/* The time base lines of an IMU log (the same for every log of the line). */
static void time_base(FILE *fp, const scenario *scn, const char *tt)
{
    if (scn->sol.imu_gps_seconds) {
        fputs("# time=gps-seconds\n", fp);
    } else {
        fprintf(fp, "# time=gps-week-seconds week=%.0f\n", scn->sol.start_week);
    }
    fprintf(fp, "# sim_t0=%s (the t of truth.csv's t = 0)\n", tt);
}

/* A grade's figures as the log's datasheet header lines (gis run reads the seven keys;
 * the rest is for the reader), with the axes the errors are drawn in. */
static void datasheet_lines(FILE *fp, int grade, const char *axes)
{
    static const char *const grades[] = {"perfect", "navigation", "tactical"};
    strapdown_grade_figures fig;
    strapdown_grade(grade, &fig);
    fprintf(fp, "# grade=%s\n# gyro_arw_deg_per_sqrt_h=%g\n# gyro_bias_deg_per_h=%g\n"
            "# accel_vrw_ug_per_sqrt_hz=%g\n# accel_bias_ug=%g\n# accel_scale_factor_ppm=%g\n"
            "# accel_bias_instability_ug=%g\n# accel_bias_instability_s=%g\n"
            "# also simulated: gyro bias instability %g deg/h over %g s, scale factor %g ppm,\n"
            "#   non-orthogonality %g rad; accelerometer non-orthogonality %g rad (1 sigma, %s)\n",
            grades[grade], fig.gyro_arw_deg_sqrt_h, fig.gyro_bias_deg_h, fig.accel_vrw_ug_sqrt_hz,
            fig.accel_bias_ug, fig.accel_sf_ppm, fig.accel_gm_ug, fig.accel_gm_tau_s,
            fig.gyro_gm_deg_h, fig.gyro_gm_tau_s, fig.gyro_sf_ppm, fig.gyro_nonorth_rad,
            fig.accel_nonorth_rad, axes);
}

/* The platform IMU's figures on its logs, when [imu] grade sets them. */
static void platform_grade_lines(FILE *fp, const scenario *scn, int noise)
{
    if (scn->imu_grade != SCN_IMU_PER_SAMPLE) {
        datasheet_lines(fp, noise ? scn->imu_grade : SCN_GRADE_PERFECT, "platform axes E N U");
    }
}

static void strapdown_headers(sim_output *c, const scenario *scn, const char *scn_path,
                              int noise, const char *tt)
{
    const scn_strapdown *sd = &scn->sd;
    const double sy = sd->flu ? -1.0 : 1.0;
    const int grade = noise ? sd->grade : SCN_GRADE_PERFECT;
    FILE *fp = c->of[5].fp;
    fprintf(fp, "# format=gis-imu/1\n# producer=gis sim (CVODE truth, rtol %g; increments by "
            "Gauss-Legendre quadrature of the truth)\n# scenario=%s\n# seed=%llu\n# noise=%s\n",
            TRUTH_RTOL, scn_path, scn->seed, noise ? "on" : "off");
    time_base(fp, scn, tt);
    fprintf(fp, "# axes=%s\n# lever_arm=%.17g,%.17g,%.17g\n", sd->flu ? "flu" : "frd",
            sd->lever[0], sy * sd->lever[1], sy * sd->lever[2]);
    datasheet_lines(fp, grade, "body axes");
    fprintf(fp, "# truth_heading_deg=%.17g (course %g + crab %g)\n",
            scn->heading_deg + sd->crab_deg, scn->heading_deg, sd->crab_deg);
    if (sd->rates) {
        fprintf(fp, "# units: t s (GPS time base above); wx wy wz rad/s angular rate; ax ay az "
                "m/s^2 specific force; body axes %s\nt,wx,wy,wz,ax,ay,az\n", sd->flu ? "flu" : "frd");
    } else {
        fprintf(fp, "# units: t s (GPS time base above); dthx dthy dthz rad angle increments and "
                "dvx dvy dvz m/s velocity\n#   increments over the interval ending at t; body axes "
                "%s\nt,dthx,dthy,dthz,dvx,dvy,dvz\n", sd->flu ? "flu" : "frd");
    }
    fp = c->of[6].fp;
    fprintf(fp, "# format=gis-stream/1\n# producer=gis sim: a perfect level platform carrying the "
            "sensors of imu_body.csv\n#   (their body-frame errors rotated with the true attitude)\n"
            "# scenario=%s\n# seed=%llu\n# noise=%s\n", scn_path, scn->seed, noise ? "on" : "off");
    time_base(fp, scn, tt);
    datasheet_lines(fp, grade, "body axes, rotated to E N U with the true attitude");
    fprintf(fp, "# units: t s (GPS time base above); f1 f2 f3 m/s^2 specific force, platform E N U;\n"
            "#   w1 w2 w3 rad/s absolute platform rate; dw1 dw2 dw3 rad/s^2\n"
            "t,f1,f2,f3,w1,w2,w3,dw1,dw2,dw3\n");
}

void sim_output_strapdown(sim_output *c, const scenario *scn, double t, const double body[6],
                          const truth_epoch *te, const double ef[3], const double ew[3])
{
    char tt[48];
    const double sy = scn->sd.flu ? -1.0 : 1.0;
    const double axis[6] = {1.0, sy, sy, 1.0, sy, sy};
    int i;
    sim_solution_format_time(tt, sizeof tt, scn, t);
    fprintf(c->of[5].fp, "%s,", tt);
    for (i = 0; i < 6; ++i) {
        put(c->of[5].fp, axis[i] * body[i], i == 5);
    }
    fprintf(c->of[6].fp, "%s,", tt);
    for (i = 0; i < 3; ++i) {
        put(c->of[6].fp, te->f[i] + ef[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[6].fp, te->w[i] + ew[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[6].fp, te->dw[i], i == 2);
    }
}

/* Headers (units and the scenario), the masses, and the GNSS solution file. */
int sim_output_headers(sim_output *c, const scenario *scn, const char *scn_path, int noise,
                       const truth_sim *ts, long *n_fixes, char *err, size_t errlen)
{
    char tt[48];
    int i;
    fprintf(c->of[0].fp,
            "# format=gis-stream/1\n# producer=gis sim (CVODE truth, rtol %g)\n# scenario=%s\n"
            "# seed=%llu\n# noise=%s\n# gnss_model=%s\n",
            TRUTH_RTOL, scn_path, scn->seed, noise ? "on" : "off",
            scn->gnss_model == SCN_GNSS_CHAIN ? "chain" : "white");
    platform_grade_lines(c->of[0].fp, scn, noise);
    fputs("# units: t s; f1 f2 f3 m/s^2 specific force, platform E N U; w1 w2 w3 rad/s absolute\n"
          "#   platform rate; r m, rdot m/s, rddot m/s^2 GNSS radius and derivatives (nan: no\n"
          "#   GNSS); lat deg geocentric; dw1 dw2 dw3 rad/s^2 (exact: the paper's Delta = 0)\n"
          "t,f1,f2,f3,w1,w2,w3,r,rdot,rddot,lat,dw1,dw2,dw3\n", c->of[0].fp);
    fprintf(c->of[1].fp,
            "# format=gis-truth/1\n# producer=gis sim: CVODE (Adams), rtol %g, atol %g m / %g m/s\n"
            "# scenario=%s\n# seed=%llu\n",
            TRUTH_RTOL, TRUTH_ATOL_POS, TRUTH_ATOL_VEL, scn_path, scn->seed);
    if (scn->legs > 1.0) {
        /* the survey pattern's legs, for scoring on the legs: times as truth.csv's t */
        fprintf(c->of[1].fp, "# pattern: %.0f legs of %g s joined by 180-degree turns of %g s\n"
                "# leg columns: k, t0 s, t1 s, course deg, geocentric lat deg and lon deg of the\n"
                "#   prescribed track at t0\n", scn->legs, scn->leg_time, scn->turn_time);
        for (i = 0; i < (int)scn->legs; ++i) {
            double t0, t1, lat, lon;
            track_course tc;
            track_leg_span(scn, i, &t0, &t1);
            track_course_at(scn, t0, &tc);
            truth_sim_track_point(ts, t0, &lat, &lon);
            fprintf(c->of[1].fp, "# leg=%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", i, t0, t1,
                    fmod(tc.psi * 180.0 / PI + 720.0, 360.0), lat * 180.0 / PI, lon * 180.0 / PI);
        }
    }
    fputs("# units: t s; g1 g2 g3 m/s^2 anomaly G_true - G_normal, platform E N U; r m; lat lon deg\n"
          "#   geocentric; q m; p m/s; w rad/s; dw rad/s^2; F m/s^2 true specific force; rdot m/s;\n"
          "#   rddot m/s^2; gn1 gn2 gn3 m/s^2 normal field; gnss 1 where the stream has GNSS\n"
          "t,g1,g2,g3,r,lat,lon,q1,q2,q3,p1,p2,p3,w1,w2,w3,dw1,dw2,dw3,F1,F2,F3,rdot,rddot,"
          "gn1,gn2,gn3,gnss\n", c->of[1].fp);
    sim_solution_format_time(tt, sizeof tt, scn, 0.0);
    fprintf(c->of[3].fp,
            "# format=gis-stream/1\n# producer=gis sim (CVODE truth, rtol %g)\n"
            "# scenario=%s\n# seed=%llu\n# noise=%s\n",
            TRUTH_RTOL, scn_path, scn->seed, noise ? "on" : "off");
    if (scn->sol.imu_gps_seconds) {
        fputs("# time=gps-seconds\n", c->of[3].fp);
    } else {
        fprintf(c->of[3].fp, "# time=gps-week-seconds week=%.0f\n", scn->sol.start_week);
    }
    platform_grade_lines(c->of[3].fp, scn, noise);
    fprintf(c->of[3].fp,
            "# sim_t0=%s (the t of truth.csv's t = 0)\n"
            "# units: t s (GPS time base above); f1 f2 f3 m/s^2 specific force, platform E N U;\n"
            "#   w1 w2 w3 rad/s absolute platform rate; dw1 dw2 dw3 rad/s^2\n"
            "t,f1,f2,f3,w1,w2,w3,dw1,dw2,dw3\n", tt);
    if (c->n_out > SIM_N_PLATFORM) {
        strapdown_headers(c, scn, scn_path, noise, tt);
    }
    *n_fixes = sim_solution_write(c->of[4].fp, c->n_out > SIM_N_PLATFORM ? c->of[7].fp : NULL,
                                  scn, noise, scn_path, err, errlen);
    if (*n_fixes < 0) {
        return -1;
    }
    {
        double pos[SCN_MAX_MASSES][3], gm[SCN_MAX_MASSES];
        const int nm = truth_sim_masses(ts, pos, gm, SCN_MAX_MASSES);
        fprintf(c->of[2].fp, "# point masses fixed to the Earth: Earth-fixed Cartesian x y z (m), "
                "geocentric lon lat (deg), radius (m), GM (m^3/s^2)\nx,y,z,lon,lat,radius,gm\n");
        for (i = 0; i < nm; ++i) {
            const double rr = sqrt(pos[i][0] * pos[i][0] + pos[i][1] * pos[i][1] + pos[i][2] * pos[i][2]);
            fprintf(c->of[2].fp, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", pos[i][0], pos[i][1],
                    pos[i][2], atan2(pos[i][1], pos[i][0]) * 180.0 / PI,
                    asin(pos[i][2] / rr) * 180.0 / PI, rr, gm[i]);
        }
    }
    return 0;
}

void sim_output_epoch(sim_output *c, const scenario *scn, double t, const truth_epoch *te,
                      const double ea[3], const double eg[3], const double gnss[3], int have)
{
    char tt[48];
    int i;
    put(c->of[0].fp, t, 0);
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, te->f[i] + ea[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, te->w[i] + eg[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, gnss[i], 0);
    }
    put(c->of[0].fp, have ? te->lat * 180.0 / PI : NAN, 0);
    for (i = 0; i < 3; ++i) {
        put(c->of[0].fp, te->dw[i], i == 2);
    }
    /* the IMU log: the same samples, t in the GPS time base of [solution] */
    sim_solution_format_time(tt, sizeof tt, scn, t);
    fprintf(c->of[3].fp, "%s,", tt);
    for (i = 0; i < 3; ++i) {
        put(c->of[3].fp, te->f[i] + ea[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[3].fp, te->w[i] + eg[i], 0);
    }
    for (i = 0; i < 3; ++i) {
        put(c->of[3].fp, te->dw[i], i == 2);
    }
    {
        const double row[] = {t, te->g[0], te->g[1], te->g[2], te->r, te->lat * 180.0 / PI,
                              te->lon * 180.0 / PI, te->q[0], te->q[1], te->q[2], te->p[0],
                              te->p[1], te->p[2], te->w[0], te->w[1], te->w[2], te->dw[0],
                              te->dw[1], te->dw[2], te->f[0], te->f[1], te->f[2], te->rdot,
                              te->rddot, te->g_normal[0], te->g_normal[1], te->g_normal[2],
                              (double)have};
        const size_t nr = sizeof row / sizeof row[0];
        size_t j;
        for (j = 0; j < nr; ++j) {
            put(c->of[1].fp, row[j], j + 1 == nr);
        }
    }
}

int sim_output_commit(sim_output *c, char *err, size_t errlen)
{
    int i;
    for (i = 0; i < c->n_out; ++i) {
        if (out_commit(&c->of[i], err, errlen) != 0) {
            for (++i; i < c->n_out; ++i) {
                out_abort(&c->of[i]);
            }
            c->opened = 0;
            return -1;
        }
    }
    c->opened = 0;
    return 0;
}

void sim_output_abort(sim_output *c)
{
    int i;
    for (i = 0; i < c->opened; ++i) {
        out_abort(&c->of[i]);
    }
    c->opened = 0;
}
