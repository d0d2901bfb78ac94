/* Simulation scenarios (INI) for `gis sim`. Every key is optional; absent keys keep the
 * paper's experiment (docs/design.md §5) with our stated defaults. SI units, angles in degrees.
 *
 * [scenario]   duration (s), imu_rate (Hz), gnss_rate (Hz, divides imu_rate), seed
 * [trajectory] lat (deg, geocentric), lon (deg), heading (deg from North, clockwise),
 *              speed (m/s, ground), alt (m above a), vertical_amplitude (m),
 *              vertical_period (s) — r = r0 − A sin(2πt/T); amplitude 0: level flight;
 *              a survey pattern (track.h): legs (2–64 straight legs), leg_time (s each),
 *              turn_time (s for each 180° turn), turn_ramp (s of the turn rate's raised-cosine
 *              ramp in and out; default turn_time/6), first_turn = right | left (the turns
 *              alternate); the last leg runs to the end of duration; heading is the first leg's
 * [anomaly]    mass = t_along (s), cross (m, to the right of track), depth (m below a),
 *              GM (m³/s²) — repeat the key for several masses; none = 1 for no anomaly;
 *              mass_geo = lat (deg, geocentric), lon (deg), depth (m below a), GM (m³/s²):
 *              a mass fixed to the Earth, the same for every line of a survey;
 *              without mass keys: the default handful of masses (tens of mGal)
 * [imu]        accel_h_white, accel_v_white (m/s² per sample), gyro_white (rad/s per sample),
 *              accel_bias, gyro_bias (three comma-separated values, E N U),
 *              accel_drift, gyro_drift (the same, per second: a bias growing linearly from t = 0),
 *              accel_gm_sigma (m/s²), accel_gm_tau (s), gyro_gm_sigma (rad/s), gyro_gm_tau (s),
 *              accel_rw (m/s²/√s), gyro_rw (rad/s/√s): the per-sample model ("paper", the
 *              default: the paper's nearly perfect sensors);
 *              or grade = navigation | tactical: a level platform carrying sensors of that
 *              grade, with the figures of strapdown_sim.h in platform axes E N U (turn-on
 *              bias, bias instability, scale factor, non-orthogonality, angle and velocity
 *              random walk), written to the logs' headers as a datasheet; refused beside
 *              the per-sample keys, which it replaces
 * [gnss]       model = white | chain
 *              white: r_white (m), rdot_white (m/s), rddot_white (m/s²) on the exact r, ṙ, r̈
 *              (the paper's assumption)
 *              chain: raw_rate (Hz, 1–20), raw_white (m), raw_gm_sigma (m), raw_gm_tau (s),
 *              window (s): raw radius with white + Gauss–Markov error, smoothed by a centred
 *              least-squares quadratic over the window (post-processed kinematic GNSS),
 *              which gives r̃, ṙ̃, r̈̃ at the stream's GNSS epochs
 *              gaps = t0:t1, t0:t1 (s without GNSS), outliers (count), outlier_size (m/s², on r̈)
 * [solution]   the GNSS solution written beside as gnss.pos (RTKLIB format) with imu.csv,
 *              as a receiver's post-processing delivers it (docs/design.md §7a):
 *              rate (Hz, 1–20), time_offset (s, fix times after the IMU grid, < 1/rate),
 *              h_white (m), h_gm_sigma (m), h_gm_tau (s), h_rw (m/√s) on the ellipsoidal
 *              height; ne_white, ne_gm_sigma (m), ne_gm_tau (s) on north and east;
 *              float = t0:t1, ... (float-ambiguity intervals: Q = 2, sdu = float_sdu (m),
 *              extra white float_white (m) and an offset of σ float_offset (m) each);
 *              jumps = t0:duration:size, ... (s, s, m: cycle-slip-like steps of h);
 *              start_week, start_tow (s): GPST of t = 0; imu_time = gps-week-seconds |
 *              gps-seconds (the IMU file's time base); pos_time = calendar | week.
 *              The [gnss] gaps apply to the solution too.
 * [strapdown]  any key here also writes the line as a strapdown IMU logs it (imu_body.csv,
 *              gis-imu/1, and imu_ref.csv: a perfect platform carrying the same sensors;
 *              strapdown_sim.h): crab (deg, heading − course), pitch (deg, trim),
 *              roll_amplitude, pitch_amplitude (deg), roll_period, pitch_period (s) of the
 *              turbulence, misalignment (three deg: the IMU's roll, pitch, yaw in the
 *              airframe), lever_arm (three m, body axes frd, IMU to antenna),
 *              grade = perfect | navigation | tactical, output = increments | rates,
 *              axes = frd | flu. */
#ifndef GIS_HOST_SCENARIO_H
#define GIS_HOST_SCENARIO_H

#include <stddef.h>

#define SCN_MAX_MASSES 32
#define SCN_MAX_GAPS 16

typedef struct {
    double t_along; /* s, time at which the track passes closest (geo = 0) */
    double cross;   /* m, cross-track offset, positive to the right (geo = 0) */
    double depth;   /* m, below the sphere of radius a */
    double gm;      /* m³/s², negative for a mass deficit */
    int geo;        /* 1: placed by lat_deg, lon_deg instead of the track */
    double lat_deg; /* deg, geocentric (geo = 1) */
    double lon_deg; /* deg (geo = 1) */
} scn_mass;

typedef struct {
    double white;    /* per-sample σ */
    double bias[3];  /* constant */
    double drift[3]; /* per second: the bias grows by drift·t */
    double gm_sigma; /* first-order Gauss–Markov stationary σ */
    double gm_tau;   /* s, its correlation time */
    double rw;       /* random-walk density, unit/√s */
} scn_channel;

typedef enum { SCN_GNSS_WHITE = 0, SCN_GNSS_CHAIN = 1 } scn_gnss_model;

/* The GNSS solution file's error model (section [solution]). */
typedef struct {
    double rate, time_offset;                    /* Hz, s */
    double h_white, h_gm_sigma, h_gm_tau, h_rw;  /* m, m, s, m/√s */
    double ne_white, ne_gm_sigma, ne_gm_tau;     /* m, m, s */
    int n_float;
    double floats[SCN_MAX_GAPS][2];              /* s, s */
    double float_sdu, float_white, float_offset; /* m */
    int n_jumps;
    double jumps[SCN_MAX_GAPS][3];               /* start s, duration s, size m */
    double start_week, start_tow;                /* GPS week, s of week at t = 0 */
    int imu_gps_seconds;                         /* 1: imu.csv t in GPS seconds */
    int pos_week_tow;                            /* 1: .pos times as WEEK TOW */
} scn_solution;

enum { SCN_GRADE_PERFECT = 0, SCN_GRADE_NAVIGATION = 1, SCN_GRADE_TACTICAL = 2 };
#define SCN_IMU_PER_SAMPLE (-1) /* [imu] without grade: the per-sample model */

/* The strapdown IMU of section [strapdown] (strapdown_sim.h). */
typedef struct {
    int on;                          /* the section is present: write the body-frame log */
    double crab_deg, pitch_deg;      /* deg */
    double roll_amp_deg, pitch_amp_deg; /* deg, turbulence amplitudes */
    double roll_period, pitch_period;   /* s */
    double misalign_deg[3];          /* deg: roll, pitch, yaw of the IMU in the airframe */
    double lever[3];                 /* m, body axes frd, IMU to GNSS antenna */
    int grade;                       /* SCN_GRADE_* */
    int rates;                       /* 1: the log holds rates (rad/s, m/s²), not increments */
    int flu;                         /* 1: the log's axes are x forward, y left, z up */
} scn_strapdown;

typedef struct {
    double duration, imu_rate, gnss_rate;
    unsigned long long seed;
    double lat_deg, lon_deg, heading_deg, speed, alt, amp, period;
    double legs;                     /* survey pattern: straight legs (1: a rhumb line) */
    double leg_time, turn_time, turn_ramp; /* s */
    int first_turn_left;             /* 1: the first 180° turn is to the left */
    int n_masses;
    int no_anomaly;
    scn_mass masses[SCN_MAX_MASSES];
    double accel_h_white, accel_v_white;
    scn_channel accel, gyro; /* white of accel unused: h and v above */
    int imu_grade;           /* SCN_GRADE_* of [imu] grade, or SCN_IMU_PER_SAMPLE */
    int imu_per_sample_keys; /* an [imu] key of the per-sample model was given */
    scn_gnss_model gnss_model;
    double r_white, rdot_white, rddot_white;
    double raw_rate, raw_white, raw_gm_sigma, raw_gm_tau, window;
    int n_gaps;
    double gaps[SCN_MAX_GAPS][2];
    int outliers;
    double outlier_size;
    scn_solution sol;
    scn_strapdown sd;
} scenario;

/* The paper's experiment with our defaults (docs/design.md §5). */
void scenario_default(scenario *s);

/* Load path over the defaults; 0 ok, -1 with a message naming file:line and key. */
int scenario_load(const char *path, scenario *s, char *err, size_t errlen);

/* The default point masses (used when the file names none). */
void scenario_default_masses(scenario *s);

#endif
