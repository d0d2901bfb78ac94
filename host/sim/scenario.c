#define _POSIX_C_SOURCE 200809L
#include "scenario.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ini.h"

/* A PPK solution at 10 Hz: 3 cm white and 3 cm over 300 s on the height, half that on
 * north and east; float intervals at 0.15 m; GPST of t = 0 in week 2345. */
static const scn_solution solution_defaults = {
    .rate = 10.0, .h_white = 0.03, .h_gm_sigma = 0.03, .h_gm_tau = 300.0,
    .ne_white = 0.015, .ne_gm_sigma = 0.015, .ne_gm_tau = 300.0,
    .float_sdu = 0.15, .float_white = 0.08, .float_offset = 0.10,
    .start_week = 2345.0, .start_tow = 345600.0};

void scenario_default(scenario *s)
{
    memset(s, 0, sizeof *s);
    s->duration = 3600.0;
    s->imu_rate = 10.0;
    s->gnss_rate = 10.0;
    s->seed = 1;
    s->lat_deg = 45.0;
    s->lon_deg = 30.0;
    s->heading_deg = 90.0;
    s->speed = 50.0;
    s->alt = 1000.0;
    s->amp = 10.0;
    s->period = 20.0 * 3.14159265358979323846;
    s->accel_h_white = 1e-3;
    s->accel_v_white = 1e-6;
    s->gyro.white = 0.001 * 3.14159265358979323846 / 180.0 / 3600.0;
    s->gyro.gm_tau = 3600.0;
    s->accel.gm_tau = 3600.0;
    s->gnss_model = SCN_GNSS_WHITE;
    s->r_white = 1.0;
    s->rdot_white = 0.01;
    s->rddot_white = 5e-4;
    s->raw_rate = 10.0;
    s->raw_white = 0.03;
    s->raw_gm_sigma = 0.0;
    s->raw_gm_tau = 300.0;
    s->window = 20.0;
    s->outlier_size = 0.05;
    s->sol = solution_defaults;
    s->sd.roll_period = 7.0;
    s->sd.pitch_period = 11.0;
    s->sd.grade = SCN_GRADE_NAVIGATION;
    s->imu_grade = SCN_IMU_PER_SAMPLE;
}

void scenario_default_masses(scenario *s)
{
    /* the same handful as tools/gistools/flight.py: tens of mGal along the line */
    static const double m[5][4] = {{0.20, 2000.0, 9000.0, 2.4e4},
                                   {0.42, -3000.0, 6000.0, -0.9e4},
                                   {0.60, 1000.0, 12000.0, 4.0e4},
                                   {0.78, -1500.0, 5000.0, 0.6e4},
                                   {0.90, 0.0, 15000.0, -3.0e4}};
    int i;
    s->n_masses = 5;
    for (i = 0; i < 5; ++i) {
        s->masses[i].t_along = m[i][0] * s->duration;
        s->masses[i].cross = m[i][1];
        s->masses[i].depth = m[i][2];
        s->masses[i].gm = m[i][3];
    }
}

/* Parse up to n comma-separated finite numbers; returns how many, -1 on a bad one. */
static int parse_list(const char *text, double *out, int n)
{
    char buf[512];
    char *save = NULL;
    char *tok;
    int k = 0;
    snprintf(buf, sizeof buf, "%s", text);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        char *p = tok;
        char *e;
        while (*p == ' ' || *p == '\t') {
            ++p;
        }
        e = p + strlen(p);
        while (e > p && (e[-1] == ' ' || e[-1] == '\t')) {
            *--e = '\0';
        }
        if (k >= n || ini_to_double(p, &out[k]) != 0) {
            return -1;
        }
        ++k;
    }
    return k;
}

typedef struct {
    scenario *s;
    int masses_given;
} load_state;

typedef struct {
    const char *section;
    const char *key;
    size_t offset;
    double min, max; /* accepted range */
} num_key;

#define NK(sec, key, field, lo, hi) {sec, key, offsetof(scenario, field), lo, hi}
static const num_key num_keys[] = {
    NK("scenario", "duration", duration, 1.0, 1e6),
    NK("scenario", "imu_rate", imu_rate, 1.0, 1000.0), /* Hz: strapdown IMUs log 100-400 Hz and more */
    NK("scenario", "gnss_rate", gnss_rate, 0.01, 200.0),
    NK("trajectory", "lat", lat_deg, -85.0, 85.0),
    NK("trajectory", "lon", lon_deg, -360.0, 360.0),
    NK("trajectory", "heading", heading_deg, -360.0, 360.0),
    NK("trajectory", "speed", speed, 0.0, 400.0),
    NK("trajectory", "alt", alt, -3e4, 3e4), /* above the sphere of radius a: −10.7 km is the ellipsoid at 45° */
    NK("trajectory", "vertical_amplitude", amp, 0.0, 1000.0),
    NK("trajectory", "vertical_period", period, 1.0, 1e5),
    NK("trajectory", "legs", legs, 1.0, 64.0),
    NK("trajectory", "leg_time", leg_time, 10.0, 1e5),
    NK("trajectory", "turn_time", turn_time, 10.0, 3600.0),
    NK("trajectory", "turn_ramp", turn_ramp, 0.1, 1800.0),
    NK("imu", "accel_h_white", accel_h_white, 0.0, 1.0),
    NK("imu", "accel_v_white", accel_v_white, 0.0, 1.0),
    NK("imu", "gyro_white", gyro.white, 0.0, 1e-2),
    NK("imu", "accel_gm_sigma", accel.gm_sigma, 0.0, 1.0),
    NK("imu", "accel_gm_tau", accel.gm_tau, 1e-3, 1e7),
    NK("imu", "gyro_gm_sigma", gyro.gm_sigma, 0.0, 1e-2),
    NK("imu", "gyro_gm_tau", gyro.gm_tau, 1e-3, 1e7),
    NK("imu", "accel_rw", accel.rw, 0.0, 1.0),
    NK("imu", "gyro_rw", gyro.rw, 0.0, 1e-2),
    NK("gnss", "r_white", r_white, 0.0, 100.0),
    NK("gnss", "rdot_white", rdot_white, 0.0, 10.0),
    NK("gnss", "rddot_white", rddot_white, 0.0, 10.0),
    NK("gnss", "raw_rate", raw_rate, 1.0, 20.0),
    NK("gnss", "raw_white", raw_white, 0.0, 100.0),
    NK("gnss", "raw_gm_sigma", raw_gm_sigma, 0.0, 100.0),
    NK("gnss", "raw_gm_tau", raw_gm_tau, 1e-3, 1e7),
    NK("gnss", "window", window, 0.5, 600.0),
    NK("gnss", "outlier_size", outlier_size, 0.0, 10.0),
    NK("solution", "rate", sol.rate, 1.0, 20.0),
    NK("solution", "time_offset", sol.time_offset, 0.0, 1.0),
    NK("solution", "h_white", sol.h_white, 0.0, 100.0),
    NK("solution", "h_gm_sigma", sol.h_gm_sigma, 0.0, 100.0),
    NK("solution", "h_gm_tau", sol.h_gm_tau, 1.0, 1e7),
    NK("solution", "h_rw", sol.h_rw, 0.0, 1.0),
    NK("solution", "ne_white", sol.ne_white, 0.0, 100.0),
    NK("solution", "ne_gm_sigma", sol.ne_gm_sigma, 0.0, 100.0),
    NK("solution", "ne_gm_tau", sol.ne_gm_tau, 1.0, 1e7),
    NK("solution", "float_sdu", sol.float_sdu, 0.0, 100.0),
    NK("solution", "float_white", sol.float_white, 0.0, 100.0),
    NK("solution", "float_offset", sol.float_offset, 0.0, 100.0),
    NK("solution", "start_week", sol.start_week, 0.0, 9999.0),
    NK("solution", "start_tow", sol.start_tow, 0.0, 604799.0),
    NK("strapdown", "crab", sd.crab_deg, -30.0, 30.0),
    NK("strapdown", "pitch", sd.pitch_deg, -30.0, 30.0),
    NK("strapdown", "roll_amplitude", sd.roll_amp_deg, 0.0, 30.0),
    NK("strapdown", "pitch_amplitude", sd.pitch_amp_deg, 0.0, 30.0),
    NK("strapdown", "roll_period", sd.roll_period, 1.0, 1e4),
    NK("strapdown", "pitch_period", sd.pitch_period, 1.0, 1e4),
};

/* "a:b, c:d" or "a:b:c, ..." into out (groups of width numbers); count of groups or -1. */
static int parse_groups(const char *value, double *out, int max_groups, int width)
{
    char buf[512];
    char *p;
    int n;
    snprintf(buf, sizeof buf, "%s", value);
    for (p = buf; *p; ++p) {
        if (*p == ':') {
            *p = ',';
        }
    }
    n = parse_list(buf, out, max_groups * width);
    return n < 0 || n % width != 0 ? -1 : n / width;
}

/* Rows of width numbers written "a:b[:c], a:b[:c], ..." into rows (at most SCN_MAX_GAPS),
 * each accepted by ok; the count in *count, or an error text (expected: the form; bad: a
 * row that ok refuses). */
static const char *parse_rows(const char *value, double *rows, int width, int *count,
                              int (*ok)(const double *row), const char *expected, const char *bad)
{
    double g[3 * SCN_MAX_GAPS];
    int k;
    const int n = parse_groups(value, g, SCN_MAX_GAPS, width);
    if (n < 0) {
        return expected;
    }
    for (k = 0; k < n; ++k) {
        if (!ok(g + width * k)) {
            return bad;
        }
    }
    memcpy(rows, g, (size_t)(n * width) * sizeof(double));
    *count = n;
    return NULL;
}

static int span_ok(const double *row)
{
    return row[1] > row[0];
}

static int jump_ok(const double *row)
{
    return row[1] > 0.0 && fabs(row[2]) <= 100.0;
}

/* mass = t_along, cross, depth, GM (placed from the track) or, with geo,
 * mass_geo = lat, lon, depth, GM (fixed to the Earth). */
static const char *handle_mass(load_state *ls, const char *value, int geo)
{
    scenario *s = ls->s;
    scn_mass *m = &s->masses[s->n_masses];
    double v[4];
    if (s->n_masses >= SCN_MAX_MASSES) {
        return "too many masses";
    }
    if (parse_list(value, v, 4) != 4) {
        return geo ? "expected lat (deg), lon (deg), depth (m), GM (m^3/s^2)"
                   : "expected t_along (s), cross (m), depth (m), GM (m^3/s^2)";
    }
    if (geo && (fabs(v[0]) > 90.0 || fabs(v[1]) > 360.0)) {
        return "lat must be within ±90°, lon within ±360°";
    }
    if (v[2] <= 0.0) {
        return "depth must be positive";
    }
    memset(m, 0, sizeof *m);
    m->geo = geo;
    if (geo) {
        m->lat_deg = v[0];
        m->lon_deg = v[1];
    } else {
        m->t_along = v[0];
        m->cross = v[1];
    }
    m->depth = v[2];
    m->gm = v[3];
    s->n_masses += 1;
    ls->masses_given = 1;
    return NULL;
}

/* value among two words: *flag = 1 for the second; an error text otherwise. */
static const char *one_of(const char *value, const char *a, const char *b, int *flag,
                          const char *expected)
{
    if (strcmp(value, a) != 0 && strcmp(value, b) != 0) {
        return expected;
    }
    *flag = strcmp(value, b) == 0;
    return NULL;
}

/* A real IMU's grade by name (SCN_GRADE_NAVIGATION or _TACTICAL), −2 for any other. */
static int grade_of(const char *value)
{
    return strcmp(value, "navigation") == 0 ? SCN_GRADE_NAVIGATION
           : strcmp(value, "tactical") == 0 ? SCN_GRADE_TACTICAL
                                            : -2;
}

/* The keys that are not one number: 1 and *msg set when key was one of them. */
static int handle_special(load_state *ls, const char *section, const char *key,
                          const char *value, const char **msg)
{
    scenario *s = ls->s;
    double v[3];
    int flag = 0;
#define IS(sec, k) (strcmp(section, sec) == 0 && strcmp(key, k) == 0)
    if (IS("scenario", "seed")) {
        char *end;
        const unsigned long long x = strtoull(value, &end, 10);
        *msg = *value == '\0' || *end != '\0' || value[0] == '-' ? "expected a whole number >= 0" : NULL;
        s->seed = *msg ? s->seed : x;
    } else if (IS("anomaly", "mass")) {
        *msg = handle_mass(ls, value, 0);
    } else if (IS("anomaly", "mass_geo")) {
        *msg = handle_mass(ls, value, 1);
    } else if (IS("anomaly", "none")) {
        *msg = one_of(value, "0", "1", &flag, "expected 0 or 1");
        s->no_anomaly = *msg ? s->no_anomaly : flag;
    } else if (IS("imu", "accel_bias") || IS("imu", "gyro_bias") || IS("imu", "accel_drift") ||
               IS("imu", "gyro_drift")) {
        s->imu_per_sample_keys = 1;
        scn_channel *ch = key[0] == 'a' ? &s->accel : &s->gyro;
        double *b = strstr(key, "drift") ? ch->drift : ch->bias;
        *msg = parse_list(value, v, 3) != 3 ? "expected three comma-separated values (E, N, U)" : NULL;
        if (!*msg) {
            memcpy(b, v, sizeof v);
        }
    } else if (IS("trajectory", "first_turn")) {
        *msg = one_of(value, "right", "left", &flag, "expected right or left");
        s->first_turn_left = *msg ? s->first_turn_left : flag;
    } else if (IS("gnss", "model")) {
        *msg = one_of(value, "white", "chain", &flag, "expected white or chain");
        s->gnss_model = *msg ? s->gnss_model : (flag ? SCN_GNSS_CHAIN : SCN_GNSS_WHITE);
    } else if (IS("gnss", "gaps")) {
        *msg = parse_rows(value, &s->gaps[0][0], 2, &s->n_gaps, span_ok,
                          "expected t0:t1, t0:t1 ... (s)", "each gap needs t1 > t0");
    } else if (IS("solution", "float")) {
        *msg = parse_rows(value, &s->sol.floats[0][0], 2, &s->sol.n_float, span_ok,
                          "expected t0:t1, t0:t1 ... (s)", "each float interval needs t1 > t0");
    } else if (IS("solution", "jumps")) {
        *msg = parse_rows(value, &s->sol.jumps[0][0], 3, &s->sol.n_jumps, jump_ok,
                          "expected t0:duration:size, ... (s, s, m)",
                          "each jump needs a duration > 0 s and a size within 100 m");
    } else if (IS("solution", "imu_time")) {
        *msg = one_of(value, "gps-week-seconds", "gps-seconds", &flag,
                      "expected gps-week-seconds or gps-seconds");
        s->sol.imu_gps_seconds = *msg ? s->sol.imu_gps_seconds : flag;
    } else if (IS("solution", "pos_time")) {
        *msg = one_of(value, "calendar", "week", &flag, "expected calendar or week");
        s->sol.pos_week_tow = *msg ? s->sol.pos_week_tow : flag;
    } else if (IS("strapdown", "misalignment") || IS("strapdown", "lever_arm")) {
        const int lever = key[0] == 'l';
        *msg = parse_list(value, v, 3) != 3 ? "expected three comma-separated values" : NULL;
        if (!*msg && !lever && (fabs(v[0]) > 10.0 || fabs(v[1]) > 10.0 || fabs(v[2]) > 10.0)) {
            *msg = "each misalignment angle must be within 10 deg";
        }
        if (!*msg && lever && (fabs(v[0]) > 100.0 || fabs(v[1]) > 100.0 || fabs(v[2]) > 100.0)) {
            *msg = "each lever-arm component must be within 100 m";
        }
        if (!*msg) {
            memcpy(lever ? s->sd.lever : s->sd.misalign_deg, v, sizeof v);
        }
    } else if (IS("strapdown", "grade")) {
        const int g = strcmp(value, "perfect") == 0 ? SCN_GRADE_PERFECT : grade_of(value);
        *msg = g < 0 ? "expected perfect, navigation or tactical" : NULL;
        s->sd.grade = g < 0 ? s->sd.grade : g;
    } else if (IS("imu", "grade")) {
        const int g = strcmp(value, "paper") == 0 ? SCN_IMU_PER_SAMPLE : grade_of(value);
        *msg = g == -2 ? "expected paper (the per-sample keys), navigation or tactical" : NULL;
        s->imu_grade = g == -2 ? s->imu_grade : g;
    } else if (IS("strapdown", "output")) {
        *msg = one_of(value, "increments", "rates", &flag, "expected increments or rates");
        s->sd.rates = *msg ? s->sd.rates : flag;
    } else if (IS("strapdown", "axes")) {
        *msg = one_of(value, "frd", "flu", &flag, "expected frd or flu");
        s->sd.flu = *msg ? s->sd.flu : flag;
    } else if (IS("gnss", "outliers")) {
        const int bad = ini_to_double(value, &v[0]) != 0 || v[0] < 0 || v[0] > 1e6 || v[0] != floor(v[0]);
        *msg = bad ? "expected a whole number >= 0" : NULL;
        s->outliers = bad ? s->outliers : (int)v[0];
    } else {
        return 0;
    }
#undef IS
    return 1;
}

static const char *handle(void *user, const char *section, const char *key, const char *value)
{
    load_state *ls = (load_state *)user;
    const char *msg = NULL;
    double v;
    size_t i;
    if (strcmp(section, "strapdown") == 0) {
        ls->s->sd.on = 1;
    }
    if (handle_special(ls, section, key, value, &msg)) {
        return msg;
    }
    for (i = 0; i < sizeof num_keys / sizeof num_keys[0]; ++i) {
        if (strcmp(section, num_keys[i].section) == 0 && strcmp(key, num_keys[i].key) == 0) {
            static char range_msg[128];
            if (ini_to_double(value, &v) != 0) {
                return "expected a finite number";
            }
            if (v < num_keys[i].min || v > num_keys[i].max) {
                snprintf(range_msg, sizeof range_msg, "%g is outside [%g, %g]", v, num_keys[i].min,
                         num_keys[i].max);
                return range_msg;
            }
            *(double *)((char *)ls->s + num_keys[i].offset) = v;
            ls->s->imu_per_sample_keys |= strcmp(section, "imu") == 0;
            return NULL;
        }
    }
    return "unknown key (see host/sim/scenario.h for the keys)";
}

/* A survey pattern's keys hold together: whole legs, each turn's ramps within it, and time
 * left for the last leg. */
static int check_pattern(const char *path, const scenario *s, char *err, size_t errlen)
{
    const double ramp = s->turn_ramp > 0.0 ? s->turn_ramp : s->turn_time / 6.0;
    if (s->legs != floor(s->legs)) {
        snprintf(err, errlen, "%s: [trajectory] legs: %g is not a whole number", path, s->legs);
        return -1;
    }
    if (s->legs < 2.0) {
        if (s->leg_time > 0.0 || s->turn_time > 0.0 || s->turn_ramp > 0.0) {
            snprintf(err, errlen, "%s: [trajectory] leg_time, turn_time and turn_ramp need "
                     "legs >= 2 (a survey pattern)", path);
            return -1;
        }
        return 0;
    }
    if (s->leg_time <= 0.0 || s->turn_time <= 0.0) {
        snprintf(err, errlen, "%s: [trajectory] legs = %g needs leg_time and turn_time (s)", path,
                 s->legs);
        return -1;
    }
    if (ramp > 0.5 * s->turn_time) {
        snprintf(err, errlen, "%s: [trajectory] turn_ramp %g s must be at most half of turn_time "
                 "%g s (a ramp in and a ramp out)", path, ramp, s->turn_time);
        return -1;
    }
    if (s->speed <= 0.0) {
        snprintf(err, errlen, "%s: [trajectory] a survey pattern needs a speed > 0", path);
        return -1;
    }
    if (s->duration <= (s->legs - 1.0) * (s->leg_time + s->turn_time)) {
        snprintf(err, errlen, "%s: [scenario] duration %g s ends before the last leg starts at "
                 "%g s ((legs - 1) x (leg_time + turn_time))", path, s->duration,
                 (s->legs - 1.0) * (s->leg_time + s->turn_time));
        return -1;
    }
    return 0;
}

int scenario_load(const char *path, scenario *s, char *err, size_t errlen)
{
    load_state ls;
    double ratio;
    ls.s = s;
    ls.masses_given = 0;
    s->n_masses = 0;
    if (ini_parse(path, handle, &ls, err, errlen) != 0) {
        return -1;
    }
    ratio = s->imu_rate / s->gnss_rate;
    if (s->gnss_rate > s->imu_rate || fabs(ratio - floor(ratio + 0.5)) > 1e-9) {
        snprintf(err, errlen, "%s: [scenario] gnss_rate: %g Hz must divide imu_rate %g Hz", path,
                 s->gnss_rate, s->imu_rate);
        return -1;
    }
    if (check_pattern(path, s, err, errlen) != 0) {
        return -1;
    }
    if (s->imu_grade != SCN_IMU_PER_SAMPLE && s->imu_per_sample_keys) {
        snprintf(err, errlen, "%s: [imu] grade sets every sensor error of the platform IMU; "
                 "give it or the per-sample keys (accel_h_white, gyro_white, ...), not both", path);
        return -1;
    }
    if (!ls.masses_given && !s->no_anomaly) {
        scenario_default_masses(s);
    }
    if (s->no_anomaly) {
        s->n_masses = 0;
    }
    return 0;
}
