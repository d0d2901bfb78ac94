#include "estimate_out.h"

#include <math.h>
#include <string.h>

#include "out_file.h"

static const char *const out_header =
    "# format=gis-estimate/1\n"
    "# producer=gis run (flight library, causal Kalman filter)\n"
    "# sign: g = G_true - G_normal (gravitational anomaly, platform axes E N U); the geodetic\n"
    "#   gravity disturbance is about -g3. Only g3 - f3 is observed: a constant offset\n"
    "#   between g3 and f3 is not observable without an external tie.\n"
    "# columns:\n"
    "#   t                 s      epoch time, as written in the input (its time base)\n"
    "#   g3, g3_sigma      m/s^2  vertical anomaly estimate and its standard deviation\n"
    "#   f3, f3_sigma      m/s^2  vertical accelerometer error estimate and sigma\n"
    "#   g1, g2            m/s^2  horizontal anomaly estimates (0 when frozen, the default)\n"
    "#   q1, q2            m      corrected INS horizontal position: offset of the\n"
    "#                            platform's y3 axis from the radius (ideal: 0)\n"
    "#   q1_sigma..q3_sigma m     sigma of the position errors (0: state inhibited)\n"
    "#   p1_sigma..p3_sigma m/s   sigma of the specific-momentum errors\n"
    "#   tilt1, tilt2      rad    platform tilts q1/r, q2/r\n"
    "#   innovation        m/s^2 (dalembert-2d) or m (radius-3d); 0 without GNSS\n"
    "#   innovation_sigma  same unit, sqrt of the innovation variance\n"
    "#   nis               1      normalised innovation squared, -1 when no update\n"
    "#   flags             bits   1 GNSS, 2 updated, 4 gated, 8 refused, 16 forced,\n"
    "#                            32 (re)initialised, 64 epoch skipped (input refused)\n"
    "t,g3,g3_sigma,f3,f3_sigma,g1,g2,q1,q2,q1_sigma,q2_sigma,q3_sigma,p1_sigma,p2_sigma,"
    "p3_sigma,tilt1,tilt2,innovation,innovation_sigma,nis,flags\n";

/* Columns added with --gnss (docs/design.md §7a). */
static const char *const gnss_header =
    "#   lat_gd, lon       deg    geodetic WGS84 latitude and longitude (GNSS, interpolated)\n"
    "#   h                 m      ellipsoidal height (GNSS, interpolated)\n"
    "#   dg_ref            mGal   normal gravity of the library's field (GM + J2 + rotation)\n"
    "#                            minus WGS84 normal gravity (level ellipsoid), at lat_gd, h\n"
    "#   dg, dg_sigma      mGal   gravity disturbance dg = dg_ref - 1e5 g3: positive where\n"
    "#                            gravity is stronger, relative to WGS84 normal gravity at the\n"
    "#                            point's ellipsoidal height (the convention of boule)\n";
static const char *const gnss_columns = ",lat_gd,lon,h,dg_ref,dg,dg_sigma";

size_t estimate_format_row(char line[ESTIMATE_ROW_MAX], const gis_output *o, const char *t_text,
                           unsigned flags, int valid, const row_geo *geo)
{
    char *p = line;
    const double vals[] = {o->g[2], o->g_sigma[2], o->f3, o->f3_sigma, o->g[0], o->g[1],
                           o->q[0], o->q[1], o->q_sigma[0], o->q_sigma[1], o->q_sigma[2],
                           o->p_sigma[0], o->p_sigma[1], o->p_sigma[2], o->tilt[0],
                           o->tilt[1], o->innovation, o->innovation_sigma, o->nis};
    size_t i;
    {
        const size_t n = strlen(t_text);
        memcpy(p, t_text, n);
        p += n;
    }
    for (i = 0; i < sizeof vals / sizeof vals[0]; ++i) {
        *p++ = ',';
        p += out_format_real(p, valid ? vals[i] : NAN);
    }
    *p++ = ',';
    p += out_format_count(p, flags);
    if (geo->on) {
        const double gv[6] = {geo->lat_deg, geo->lon_deg, geo->h, geo->dg_ref_mgal,
                              valid ? geo->dg_ref_mgal - 1e5 * o->g[2] : NAN,
                              valid ? 1e5 * o->g_sigma[2] : NAN};
        for (i = 0; i < 6; ++i) {
            *p++ = ',';
            p += out_format_real(p, gv[i]);
        }
    }
    return (size_t)(p - line);
}

void estimate_write_row(FILE *fp, const gis_output *o, const char *t_text, unsigned flags,
                        int valid, const row_geo *geo)
{
    char line[ESTIMATE_ROW_MAX + 1];
    const size_t n = estimate_format_row(line, o, t_text, flags, valid, geo);
    line[n] = '\n';
    fwrite(line, 1, n + 1, fp);
}

void estimate_write_header(FILE *fp, const estimate_header *c)
{
    const int gnss = c->gnss_path != NULL;
    const char *names = strrchr(out_header, '\n');
    fprintf(fp, "# %s\n# source=%s\n# scheme=%s\n# profile=%s%s\n", c->build,
            c->in_path, filter_scheme_name(c->cfg->scheme),
            c->profile ? "postprocess" : "flight", c->cfg_path ? ", then the keys of --config" : "");
    if (c->cfg_path) {
        fprintf(fp, "# config_file=%s\n", c->cfg_path);
    }
    if (c->sensor_note && c->sensor_note[0]) {
        fprintf(fp, "# sensors from the IMU's datasheet: %s\n", c->sensor_note);
    }
    filter_config_write(fp, "# config: ", c->cfg, c->tuning);
    if (c->tuning->key != FILTER_TUNE_NONE) {
        fprintf(fp, "# tuned: %s=%.6g (maximum of the innovation log-likelihood %.10g, "
                "%d forward passes)\n", filter_tune_name(c->tuning->key), c->tuned_value,
                c->tuned_loglik, c->tuned_evals);
    }
    if (c->noise_tuned && c->noise_tuned[0]) {
        fputs(c->noise_tuned, fp);
    }
    if (gnss) {
        fprintf(fp, "# gnss=%s (%s; %s)\n# time=%s", c->gnss_path, c->gnss_kind,
                c->gnss_gps_time ? "GPST" : "t in the IMU time base",
                c->time_base[0] ? c->time_base : "unspecified");
        if (c->week >= 0) {
            fprintf(fp, " week=%ld", c->week);
        }
        fputc('\n', fp);
    }
    /* comments, the --gnss, --smooth and --lag column notes, then the column line */
    while (names > out_header && names[-1] != '\n') {
        --names;
    }
    fwrite(out_header, 1, (size_t)(names - out_header), fp);
    if (gnss) {
        fputs(gnss_header, fp);
    }
    if (c->smooth) {
        fputs("#   g3_rts, g3_rts_sigma m/s^2 fixed-interval Rauch-Tung-Striebel smoothed g3\n"
              "#   g3_rts_sigma_tied m/s^2 its sigma given f3, the line's constant offset that a\n"
              "#                     survey's ties remove (with the accelerometer bias\n"
              "#                     instability's wander about the line's mean, when stated)\n", fp);
        if (gnss) {
            fputs("#   dg_rts, dg_rts_sigma, dg_rts_sigma_tied mGal the same as a gravity disturbance\n",
                  fp);
        }
    }
    if (c->lag_s > 0.0) {
        fprintf(fp, "#   g3_lag, g3_lag_sigma m/s^2 fixed-lag smoothed g3 of this epoch, as the flight\n"
                "#                            library gives it on board (gis_lag) %g s later: one\n"
                "#                            snapshot every %g s, nan at the rows between\n"
                "#   g3_lag_age        s      how long after this epoch it was given out: the lag,\n"
                "#                            or less for the last snapshots before a restart and\n"
                "#                            at the end of the line\n"
                "#   g3_lag_sigma_tied m/s^2  its sigma given the filter's f3, the line's constant\n"
                "#                            offset that a survey's ties remove\n", c->lag_s,
                c->lag_spacing_s);
        if (gnss) {
            fputs("#   dg_lag, dg_lag_sigma, dg_lag_sigma_tied mGal the same as a gravity disturbance\n",
                  fp);
        }
    }
    fwrite(names, 1, strlen(names) - 1, fp);
    if (gnss) {
        fputs(gnss_columns, fp);
    }
    if (c->smooth) {
        fputs(gnss ? ",g3_rts,g3_rts_sigma,g3_rts_sigma_tied,dg_rts,dg_rts_sigma,dg_rts_sigma_tied"
                   : ",g3_rts,g3_rts_sigma,g3_rts_sigma_tied", fp);
    }
    if (c->lag_s > 0.0) {
        fputs(gnss ? ",g3_lag,g3_lag_sigma,g3_lag_age,g3_lag_sigma_tied,dg_lag,dg_lag_sigma,"
                     "dg_lag_sigma_tied"
                   : ",g3_lag,g3_lag_sigma,g3_lag_age,g3_lag_sigma_tied", fp);
    }
    fputc('\n', fp);
}

