#include "sim_solution.h"

#include <math.h>
#include <string.h>

#include "geodesy.h"
#include "gnss_stream.h"
#include "gnss_read.h"
#include "sensor_sim.h"
#include "strapdown_sim.h"
#include "truth_sim.h"

void sim_solution_time_base(const scenario *scn, long long *sec, double *frac)
{
    const double tow_whole = floor(scn->sol.start_tow);
    *sec = (long long)tow_whole;
    *frac = scn->sol.start_tow - tow_whole;
    if (scn->sol.imu_gps_seconds) {
        *sec += (long long)scn->sol.start_week * GEO_GPS_WEEK_S;
    }
}

/* sec + frac, frac in [0, 1), with 3 to 9 decimals (as few as keep every digit). */
static int format_split(char *buf, size_t len, long long sec, double frac, int min_dec)
{
    char fr[16];
    int dec;
    for (dec = min_dec; dec < 9; ++dec) {
        const double scale = pow(10.0, dec);
        if (fabs(frac * scale - floor(frac * scale + 0.5)) < 1e-6) {
            break;
        }
    }
    snprintf(fr, sizeof fr, "%.*f", dec, frac);
    if (fr[0] == '1') { /* rounded up to the next second */
        sec += 1;
        snprintf(fr, sizeof fr, "%.*f", dec, 0.0);
    }
    return snprintf(buf, len, "%lld%s", sec, dec > 0 ? fr + 1 : "");
}

int sim_solution_format_time(char *buf, size_t len, const scenario *scn, double t)
{
    long long sec;
    double frac, whole;
    sim_solution_time_base(scn, &sec, &frac);
    frac += t;
    whole = floor(frac + 1e-12);
    return format_split(buf, len, sec + (long long)whole, fabs(frac - whole) < 1e-12 ? 0.0 : frac - whole, 0);
}

static int in_span(double (*spans)[2], int n, double t)
{
    int k;
    for (k = 0; k < n; ++k) {
        if (t >= spans[k][0] && t < spans[k][1]) {
            return k;
        }
    }
    return -1;
}

typedef struct {
    double white, gm_sigma, gm_tau, rw; /* m, m, s, m/√s */
    double gm, walk;                    /* state, m */
    int started;
} sol_error;

static double sol_error_next(sol_error *e, double dt, sim_rng *rng)
{
    if (!e->started) {
        e->gm = e->gm_sigma * sim_rng_gauss(rng);
        e->walk = 0.0;
        e->started = 1;
    } else {
        const double a = exp(-dt / e->gm_tau);
        e->gm = a * e->gm + e->gm_sigma * sqrt(1.0 - a * a) * sim_rng_gauss(rng);
        e->walk += e->rw * sqrt(dt) * sim_rng_gauss(rng);
    }
    return e->gm + e->walk + e->white * sim_rng_gauss(rng);
}

static void write_header(FILE *fp, const scenario *scn, const char *scn_path, const char *where)
{
    fprintf(fp, "%% position  : %s\n", where);
    fprintf(fp,
            "%% program   : gis sim (simulated GNSS solution; CVODE truth plus the errors of "
            "[solution])\n"
            "%% scenario  : %s\n"
            "%% seed      : %llu\n"
            "%% errors    : h white %g m, Gauss-Markov %g m over %g s, random walk %g m/sqrt(s); "
            "n/e white %g m, Gauss-Markov %g m over %g s\n"
            "%% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,"
            "ns=# of satellites)\n"
            "%%  GPST          %s latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   "
            "sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n",
            scn_path, scn->seed, scn->sol.h_white, scn->sol.h_gm_sigma, scn->sol.h_gm_tau,
            scn->sol.h_rw, scn->sol.ne_white, scn->sol.ne_gm_sigma, scn->sol.ne_gm_tau,
            scn->sol.pos_week_tow ? "" : "        ");
}

static void write_time(FILE *fp, const scenario *scn, double t)
{
    long long sec;
    double frac, whole;
    char buf[48];
    /* GPS seconds since 1980 of the fix */
    const double tow_whole = floor(scn->sol.start_tow);
    sec = (long long)scn->sol.start_week * GEO_GPS_WEEK_S + (long long)tow_whole;
    frac = scn->sol.start_tow - tow_whole + t;
    whole = floor(frac + 1e-12);
    sec += (long long)whole;
    frac = fabs(frac - whole) < 1e-12 ? 0.0 : frac - whole;
    if (scn->sol.pos_week_tow) {
        const long long week = sec / GEO_GPS_WEEK_S;
        format_split(buf, sizeof buf, sec - week * GEO_GPS_WEEK_S, frac, 3);
        fprintf(fp, "%4lld %11s", week, buf);
    } else {
        int y, mo, d, hh, mm;
        double ss;
        char sec_text[24];
        geo_calendar_from_gpst(sec, frac, &y, &mo, &d, &hh, &mm, &ss);
        format_split(sec_text, sizeof sec_text, (long long)floor(ss), ss - floor(ss), 3);
        fprintf(fp, "%04d/%02d/%02d %02d:%02d:%s%s", y, mo, d, hh, mm, ss < 10.0 ? "0" : "",
                sec_text);
    }
}

/* One fix line: the position xyz (m, ECEF) with the solution's errors dn, de, dh (m, north,
 * east, up), quality q and sdu (m). */
static void write_fix(FILE *fp, const scenario *scn, double t, const double xyz[3], double dn,
                      double de, double dh, int q, double sdu)
{
    const scn_solution *so = &scn->sol;
    double lat, lon, h;
    geo_ecef_to_geodetic(xyz, &lat, &lon, &h);
    {
        const double e2 = GEO_WGS84_F * (2.0 - GEO_WGS84_F);
        const double s = sin(lat);
        const double w = sqrt(1.0 - e2 * s * s);
        const double m_rad = GEO_WGS84_A * (1.0 - e2) / (w * w * w); /* meridian radius */
        const double n_rad = GEO_WGS84_A / w;                        /* prime vertical */
        lat += dn / (m_rad + h);
        lon += de / ((n_rad + h) * cos(lat));
        h += dh;
    }
    write_time(fp, scn, t);
    fprintf(fp, " %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f\n",
            lat * 180.0 / 3.14159265358979323846, lon * 180.0 / 3.14159265358979323846, h, q,
            q == GNSS_Q_FIX ? 14 : 9, so->ne_white, so->ne_white, sdu, 0.0, 0.0, 0.0, 0.0,
            q == GNSS_Q_FIX ? 12.5 : 1.8);
}

long sim_solution_write(FILE *fp, FILE *fp_imu, const scenario *scn, int noise,
                        const char *scn_path, char *err, size_t errlen)
{
    const scn_solution *so = &scn->sol;
    truth_sim *ts = truth_sim_new(scn, err, errlen);
    sim_rng rng_h, rng_n, rng_e, rng_f;
    sol_error eh, en, ee;
    double offsets[SCN_MAX_GAPS];
    double t_last = 0.0;
    const double t_end = scn->duration - 1.0 / scn->imu_rate;
    long k;
    long written = 0;
    int i;
    if (!ts) {
        return -1;
    }
    sim_rng_seed(&rng_h, scn->seed, 20);
    sim_rng_seed(&rng_n, scn->seed, 21);
    sim_rng_seed(&rng_e, scn->seed, 22);
    sim_rng_seed(&rng_f, scn->seed, 23);
    memset(&eh, 0, sizeof eh);
    eh.white = so->h_white;
    eh.gm_sigma = so->h_gm_sigma;
    eh.gm_tau = so->h_gm_tau;
    eh.rw = so->h_rw;
    memset(&en, 0, sizeof en);
    en.white = so->ne_white;
    en.gm_sigma = so->ne_gm_sigma;
    en.gm_tau = so->ne_gm_tau;
    ee = en;
    for (i = 0; i < so->n_float; ++i) {
        offsets[i] = so->float_offset * sim_rng_gauss(&rng_f);
    }
    if (fp_imu) {
        const double *l = scn->sd.lever;
        char where[200];
        snprintf(where, sizeof where, "the GNSS antenna, at the lever arm %g, %g, %g m (body "
                 "axes frd) from the IMU", l[0], l[1], l[2]);
        write_header(fp, scn, scn_path, where);
        write_header(fp_imu, scn, scn_path, "the IMU (the same fixes and errors as gnss.pos, "
                     "without the lever arm: a platform run's GNSS)");
    } else {
        write_header(fp, scn, scn_path, "the IMU");
    }
    for (k = 0;; ++k) {
        const double t = (double)k / so->rate + so->time_offset;
        truth_epoch te;
        double xyz[3], dh, dn, de, sdu;
        int q = GNSS_Q_FIX;
        int fl, j;
        if (t > t_end) {
            break;
        }
        if (truth_sim_at(ts, t, &te, err, errlen) != 0) {
            truth_sim_free(ts);
            return -1;
        }
        /* the error processes run through gaps too (the receiver keeps its state) */
        dh = sol_error_next(&eh, t - t_last, &rng_h);
        dn = sol_error_next(&en, t - t_last, &rng_n);
        de = sol_error_next(&ee, t - t_last, &rng_e);
        t_last = t;
        if (scn_in_gap(scn, t)) {
            continue;
        }
        sdu = so->h_white > 0.0 ? so->h_white : 0.001;
        fl = in_span((double (*)[2])so->floats, so->n_float, t);
        if (fl >= 0) {
            q = GNSS_Q_FLOAT;
            sdu = so->float_sdu;
            dh += offsets[fl] + so->float_white * sim_rng_gauss(&rng_f);
        }
        for (j = 0; j < so->n_jumps; ++j) {
            if (t >= so->jumps[j][0] && t < so->jumps[j][0] + so->jumps[j][1]) {
                dh += so->jumps[j][2];
            }
        }
        if (!noise) {
            dh = dn = de = 0.0;
        }
        /* truth: geocentric radius, latitude and longitude → ECEF (the IMU's position) */
        xyz[0] = te.r * cos(te.lat) * cos(te.lon);
        xyz[1] = te.r * cos(te.lat) * sin(te.lon);
        xyz[2] = te.r * sin(te.lat);
        if (fp_imu) {
            write_fix(fp_imu, scn, t, xyz, dn, de, dh, q, sdu);
            {
                /* the antenna: C(q_bp) l_b in E N U at the truth's attitude, to ECEF */
                double q_bp[4], w_pb[3], lp[3], d[3];
                strapdown_attitude(scn, t, q_bp, w_pb);
                quat_rotate(q_bp, scn->sd.lever, lp);
                geo_enu_to_ecef(te.lat, te.lon, lp, d);
                for (j = 0; j < 3; ++j) {
                    xyz[j] += d[j];
                }
            }
        }
        write_fix(fp, scn, t, xyz, dn, de, dh, q, sdu);
        ++written;
    }
    truth_sim_free(ts);
    return written;
}
