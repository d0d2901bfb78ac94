#include "truth_sim.h"

#include "track.h"

#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#define GM_EARTH 3.986004418e14
#define A_EARTH 6378137.0
#define J2_EARTH 1.08262998905e-3
#define OMEGA_EARTH 7.292115e-5
#define PI 3.14159265358979323846
/* Autopilot bandwidth: the programme's feedback on the path error, rad/s */
#define PILOT_RATE 0.02

struct truth_sim {
    scenario scn;
    double r0, v_e, phidot, lat0, lon0, k;
    int n_masses;
    double mpos[SCN_MAX_MASSES][3]; /* Earth-fixed, m */
    double mgm[SCN_MAX_MASSES];
    track_pattern pattern; /* the survey pattern's legs (pattern.legs 1: the rhumb line) */
    SUNContext ctx;
    void *cvode;
    N_Vector y;
    N_Vector atol;
    SUNNonlinearSolver nls;
};

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Rotate Earth-fixed to inertial by the Earth's turn Ωt about z (sign +1), or back (−1). */
static void rot_z(double t, int sign, const double in[3], double out[3])
{
    const double a = sign * OMEGA_EARTH * t;
    const double c = cos(a);
    const double s = sin(a);
    const double x = in[0];
    const double y = in[1];
    out[0] = c * x - s * y;
    out[1] = s * x + c * y;
    out[2] = in[2];
}

static void enu_basis(double lat, double lon, double e[3], double n[3], double u[3])
{
    const double sl = sin(lat);
    const double cl = cos(lat);
    const double so = sin(lon);
    const double co = cos(lon);
    e[0] = -so;
    e[1] = co;
    e[2] = 0.0;
    n[0] = -sl * co;
    n[1] = -sl * so;
    n[2] = cl;
    u[0] = cl * co;
    u[1] = cl * so;
    u[2] = sl;
}

/* A path on the sphere in Earth-fixed axes, from its latitude, longitude and radius and their
 * first and second derivatives: x = r u(φ, λ),
 * u̇ = φ̇ N + λ̇ cφ E,  ü = φ̈ N + φ̇ Ṅ + (λ̈ cφ − λ̇ sφ φ̇) E + λ̇ cφ Ė. */
static void sphere_path(double lat, double lon, double phidot, double phiddot, double lamdot,
                        double lamddot, double r, double rd, double rdd, double x[3], double xd[3],
                        double xdd[3])
{
    const double sl = sin(lat);
    const double cl = cos(lat);
    double e[3], n[3], u[3], ud[3], udd[3], nd[3], ed[3];
    int i;
    enu_basis(lat, lon, e, n, u);
    for (i = 0; i < 3; ++i) {
        /* u̇ = φ̇ N + λ̇ cφ E;  Ṅ = −φ̇ U − λ̇ sφ E;  Ė = −λ̇ (cφ U − sφ N) */
        ud[i] = phidot * n[i] + lamdot * cl * e[i];
        nd[i] = -phidot * u[i] - lamdot * sl * e[i];
        ed[i] = -lamdot * (cl * u[i] - sl * n[i]);
    }
    for (i = 0; i < 3; ++i) {
        udd[i] = phiddot * n[i] + phidot * nd[i] + (lamddot * cl - lamdot * sl * phidot) * e[i] +
                 lamdot * cl * ed[i];
        x[i] = r * u[i];
        xd[i] = rd * u[i] + r * ud[i];
        xdd[i] = rdd * u[i] + 2.0 * rd * ud[i] + r * udd[i];
    }
}

/* The prescribed path in Earth-fixed axes: position, velocity and acceleration relative to
 * the Earth, analytically. The radius carries the vertical sinusoid. Horizontally, a rhumb
 * line at the scenario's heading; or the survey pattern of track.h, whose plane east and north
 * displacements map to the sphere as φ = φ0 + n/r0 and λ = λ0 + e/(r0 cos φ0) (exact along
 * meridian legs; a smooth path whatever the legs' heading, which is all the autopilot needs). */
static void reference_ecef(const truth_sim *ts, double t, double x[3], double xd[3], double xdd[3])
{
    const double r = ts->r0 - ts->scn.amp * sin(ts->k * t);
    const double rd = -ts->scn.amp * ts->k * cos(ts->k * t);
    const double rdd = ts->scn.amp * ts->k * ts->k * sin(ts->k * t);
    if (ts->pattern.legs > 1) {
        double en[2], en_dot[2], en_ddot[2];
        const double c0 = cos(ts->lat0);
        track_plane_at(&ts->pattern, &ts->scn, t, en, en_dot, en_ddot);
        sphere_path(ts->lat0 + en[1] / ts->r0, ts->lon0 + en[0] / (ts->r0 * c0),
                    en_dot[1] / ts->r0, en_ddot[1] / ts->r0, en_dot[0] / (ts->r0 * c0),
                    en_ddot[0] / (ts->r0 * c0), r, rd, rdd, x, xd, xdd);
    } else {
        const double lat = ts->lat0 + ts->phidot * t;
        const double cl = cos(lat);
        double lon;
        if (ts->phidot != 0.0) {
            lon = ts->lon0 + ts->v_e / (ts->r0 * ts->phidot) * (asinh(tan(lat)) - asinh(tan(ts->lat0)));
        } else {
            lon = ts->lon0 + ts->v_e * t / (ts->r0 * cos(ts->lat0));
        }
        sphere_path(lat, lon, ts->phidot, 0.0, ts->v_e / (ts->r0 * cl),
                    ts->v_e * sin(lat) * ts->phidot / (ts->r0 * cl * cl), r, rd, rdd, x, xd, xdd);
    }
}

/* The same in inertial axes: X = R x, V = R(ẋ + Ω×x), A = R(ẍ + 2Ω×ẋ + Ω×(Ω×x)). */
static void reference_eci(const truth_sim *ts, double t, double X[3], double V[3], double A[3])
{
    const double om[3] = {0.0, 0.0, OMEGA_EARTH};
    double x[3], xd[3], xdd[3], c1[3], c2[3], c3[3], tmp[3];
    int i;
    reference_ecef(ts, t, x, xd, xdd);
    cross3(om, x, c1);
    cross3(om, xd, c2);
    cross3(om, c1, c3);
    rot_z(t, 1, x, X);
    for (i = 0; i < 3; ++i) {
        tmp[i] = xd[i] + c1[i];
    }
    rot_z(t, 1, tmp, V);
    for (i = 0; i < 3; ++i) {
        tmp[i] = xdd[i] + 2.0 * c2[i] + c3[i];
    }
    rot_z(t, 1, tmp, A);
}

/* True field at inertial X: normal (docs/design.md §4, G_Up U + G_North N at the geocentric
 * latitude) plus the point masses; both in inertial axes. anomaly may be NULL. */
static void true_field(const truth_sim *ts, double t, const double X[3], double G[3],
                       double anomaly[3])
{
    double x[3], e[3], n[3], u[3], ga[3] = {0.0, 0.0, 0.0}, gn[3];
    const double r = sqrt(dot3(X, X));
    double lat, lon, mu_r2, c, p2, g_up, g_north;
    int i, k;
    rot_z(t, -1, X, x);
    lat = asin(x[2] / r);
    lon = atan2(x[1], x[0]);
    enu_basis(lat, lon, e, n, u);
    mu_r2 = GM_EARTH / (r * r);
    c = 3.0 * J2_EARTH * (A_EARTH / r) * (A_EARTH / r);
    p2 = 0.5 * (3.0 * sin(lat) * sin(lat) - 1.0);
    g_up = -mu_r2 * (1.0 - c * p2);
    g_north = -mu_r2 * c * sin(lat) * cos(lat);
    for (k = 0; k < ts->n_masses; ++k) {
        double d[3];
        double dn;
        for (i = 0; i < 3; ++i) {
            d[i] = x[i] - ts->mpos[k][i];
        }
        dn = sqrt(dot3(d, d));
        for (i = 0; i < 3; ++i) {
            ga[i] -= ts->mgm[k] * d[i] / (dn * dn * dn);
        }
    }
    for (i = 0; i < 3; ++i) {
        gn[i] = g_up * u[i] + g_north * n[i] + ga[i];
    }
    rot_z(t, 1, gn, G);
    if (anomaly) {
        rot_z(t, 1, ga, anomaly);
    }
}

/* Specific-force programme: the path's acceleration plus a critically damped feedback
 * on the path error, minus gravitation (what an autopilot asks of the airframe). */
static void programme(const truth_sim *ts, double t, const double X[3], const double V[3],
                      double F[3], double G[3])
{
    double Xr[3], Vr[3], Ar[3];
    const double kp = PILOT_RATE * PILOT_RATE;
    const double kd = 2.0 * PILOT_RATE;
    int i;
    reference_eci(ts, t, Xr, Vr, Ar);
    true_field(ts, t, X, G, NULL);
    for (i = 0; i < 3; ++i) {
        F[i] = Ar[i] + kp * (Xr[i] - X[i]) + kd * (Vr[i] - V[i]) - G[i];
    }
}

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    const truth_sim *ts = (const truth_sim *)user;
    const double *s = N_VGetArrayPointer(y);
    double *d = N_VGetArrayPointer(ydot);
    double F[3], G[3];
    int i;
    programme(ts, t, s, s + 3, F, G);
    for (i = 0; i < 3; ++i) {
        d[i] = s[3 + i];
        d[3 + i] = G[i] + F[i];
    }
    return 0;
}

truth_sim *truth_sim_new(const scenario *scn, char *err, size_t errlen)
{
    truth_sim *ts = calloc(1, sizeof *ts);
    const double psi = scn->heading_deg * PI / 180.0;
    double sp = sin(psi), cp = cos(psi);
    double X[3], V[3], A[3];
    double *y;
    double *at;
    int k, i;
    if (!ts) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    ts->scn = *scn;
    if (fabs(sp) < 1e-12) {
        sp = 0.0; /* exact cardinal headings */
    }
    if (fabs(cp) < 1e-12) {
        cp = 0.0;
    }
    ts->r0 = A_EARTH + scn->alt;
    ts->v_e = scn->speed * sp;
    ts->phidot = scn->speed * cp / ts->r0;
    ts->lat0 = scn->lat_deg * PI / 180.0;
    ts->lon0 = scn->lon_deg * PI / 180.0;
    ts->k = 2.0 * PI / scn->period;
    track_pattern_init(&ts->pattern, scn);
    /* point masses: at the reference track point of time t_along, offset across track */
    ts->n_masses = scn->n_masses;
    for (k = 0; k < scn->n_masses; ++k) {
        double x[3], xd[3], xdd[3], e[3], n[3], u[3], cross_dir[3];
        double lat, lon, course;
        track_course tc;
        if (scn->masses[k].geo) {
            /* fixed to the Earth at a geocentric latitude and longitude */
            const double la = scn->masses[k].lat_deg * PI / 180.0;
            const double lo = scn->masses[k].lon_deg * PI / 180.0;
            const double rr = A_EARTH - scn->masses[k].depth;
            ts->mpos[k][0] = rr * cos(la) * cos(lo);
            ts->mpos[k][1] = rr * cos(la) * sin(lo);
            ts->mpos[k][2] = rr * sin(la);
            ts->mgm[k] = scn->masses[k].gm;
            continue;
        }
        reference_ecef(ts, scn->masses[k].t_along, x, xd, xdd);
        lon = atan2(x[1], x[0]);
        lat = ts->lat0 + ts->phidot * scn->masses[k].t_along;
        course = psi;
        if (ts->pattern.legs > 1) {
            track_course_at(scn, scn->masses[k].t_along, &tc);
            lat = asin(x[2] / sqrt(dot3(x, x)));
            course = tc.psi;
        }
        enu_basis(lat, lon, e, n, u);
        for (i = 0; i < 3; ++i) {
            /* course + 90°: to the right of the track */
            cross_dir[i] = cos(course + 0.5 * PI) * n[i] + sin(course + 0.5 * PI) * e[i];
            ts->mpos[k][i] = (A_EARTH - scn->masses[k].depth) * u[i] + scn->masses[k].cross * cross_dir[i];
        }
        ts->mgm[k] = scn->masses[k].gm;
    }
    if (SUNContext_Create(NULL, &ts->ctx) != 0) {
        snprintf(err, errlen, "SUNDIALS: cannot create a context");
        free(ts);
        return NULL;
    }
    ts->y = N_VNew_Serial(6, ts->ctx);
    ts->atol = N_VNew_Serial(6, ts->ctx);
    y = N_VGetArrayPointer(ts->y);
    at = N_VGetArrayPointer(ts->atol);
    reference_eci(ts, 0.0, X, V, A);
    for (i = 0; i < 3; ++i) {
        y[i] = X[i];
        y[3 + i] = V[i];
        at[i] = TRUTH_ATOL_POS;
        at[3 + i] = TRUTH_ATOL_VEL;
    }
    ts->cvode = CVodeCreate(CV_ADAMS, ts->ctx);
    ts->nls = SUNNonlinSol_FixedPoint(ts->y, 0, ts->ctx);
    if (!ts->cvode || !ts->nls || CVodeInit(ts->cvode, rhs, 0.0, ts->y) != CV_SUCCESS ||
        CVodeSVtolerances(ts->cvode, TRUTH_RTOL, ts->atol) != CV_SUCCESS ||
        CVodeSetUserData(ts->cvode, ts) != CV_SUCCESS ||
        CVodeSetNonlinearSolver(ts->cvode, ts->nls) != CV_SUCCESS ||
        CVodeSetMaxNumSteps(ts->cvode, 1000000) != CV_SUCCESS) {
        snprintf(err, errlen, "SUNDIALS: CVODE set-up failed");
        truth_sim_free(ts);
        return NULL;
    }
    return ts;
}

/* ENU platform quantities from the inertial state at time t. */
static void platform(double t, const double X[3], const double V[3],
                     double *lat_out, double *lon_out, double w[3], double e_i[3],
                     double n_i[3], double u_i[3])
{
    double x[3], e[3], n[3], u[3], vrel[3], oxX[3];
    const double om[3] = {0.0, 0.0, OMEGA_EARTH};
    const double r = sqrt(dot3(X, X));
    double lat, lon, ve, vn;
    int i;
    rot_z(t, -1, X, x);
    lat = asin(x[2] / r);
    lon = atan2(x[1], x[0]);
    enu_basis(lat, lon, e, n, u);
    rot_z(t, 1, e, e_i);
    rot_z(t, 1, n, n_i);
    rot_z(t, 1, u, u_i);
    cross3(om, X, oxX);
    for (i = 0; i < 3; ++i) {
        vrel[i] = V[i] - oxX[i];
    }
    ve = dot3(e_i, vrel);
    vn = dot3(n_i, vrel);
    /* ENU frame rate: (−φ̇, (Ω + λ̇) cos φ, (Ω + λ̇) sin φ) with φ̇ = v_N/r, λ̇ = v_E/(r cos φ) */
    w[0] = -vn / r;
    w[1] = ve / r + OMEGA_EARTH * cos(lat);
    w[2] = ve * tan(lat) / r + OMEGA_EARTH * sin(lat);
    *lat_out = lat;
    *lon_out = lon;
}

int truth_sim_at(truth_sim *ts, double t, truth_epoch *out, char *err, size_t errlen)
{
    const double *s;
    double F[3], G[3], A[3], ga[3], e[3], n[3], u[3], wp[3], wm[3], ee[3], nn[3], uu[3];
    double Xh[3], Vh[3];
    double latx, lonx;
    sunrealtype tret = 0.0;
    int i;
    if (t > 0.0) {
        int flag = CVode(ts->cvode, t, ts->y, &tret, CV_NORMAL);
        if (flag < 0) {
            snprintf(err, errlen, "CVODE failed at t = %.3f s (flag %d)", (double)tret, flag);
            return -1;
        }
    }
    s = N_VGetArrayPointer(ts->y);
    programme(ts, t, s, s + 3, F, G);
    true_field(ts, t, s, G, ga);
    for (i = 0; i < 3; ++i) {
        A[i] = G[i] + F[i];
    }
    out->t = t;
    out->r = sqrt(dot3(s, s));
    out->rdot = dot3(s, s + 3) / out->r;
    out->rddot = (dot3(s + 3, s + 3) + dot3(s, A)) / out->r - out->rdot * out->rdot / out->r;
    platform(t, s, s + 3, &out->lat, &out->lon, out->w, e, n, u);
    out->q[0] = 0.0;
    out->q[1] = 0.0;
    out->q[2] = out->r;
    out->p[0] = dot3(e, s + 3);
    out->p[1] = dot3(n, s + 3);
    out->p[2] = dot3(u, s + 3);
    out->f[0] = dot3(e, F);
    out->f[1] = dot3(n, F);
    out->f[2] = dot3(u, F);
    out->g[0] = dot3(e, ga);
    out->g[1] = dot3(n, ga);
    out->g[2] = dot3(u, ga);
    out->g_normal[0] = dot3(e, G) - out->g[0];
    out->g_normal[1] = dot3(n, G) - out->g[1];
    out->g_normal[2] = dot3(u, G) - out->g[2];
    /* ω̇ by central differences of ω along the local Taylor expansion of the state
     * (h = 10 ms: truncation ~ h²·jerk/r ≈ 1e-14 rad/s², rounding ~ 1e-18) */
    {
        const double h = 0.01;
        for (i = 0; i < 3; ++i) {
            Xh[i] = s[i] + h * s[3 + i] + 0.5 * h * h * A[i];
            Vh[i] = s[3 + i] + h * A[i];
        }
        platform(t + h, Xh, Vh, &latx, &lonx, wp, ee, nn, uu);
        for (i = 0; i < 3; ++i) {
            Xh[i] = s[i] - h * s[3 + i] + 0.5 * h * h * A[i];
            Vh[i] = s[3 + i] - h * A[i];
        }
        platform(t - h, Xh, Vh, &latx, &lonx, wm, ee, nn, uu);
        for (i = 0; i < 3; ++i) {
            out->dw[i] = (wp[i] - wm[i]) / (2.0 * h);
        }
    }
    return 0;
}

int truth_sim_masses(const truth_sim *ts, double (*pos)[3], double *gm, int max)
{
    int k;
    for (k = 0; k < ts->n_masses && k < max; ++k) {
        pos[k][0] = ts->mpos[k][0];
        pos[k][1] = ts->mpos[k][1];
        pos[k][2] = ts->mpos[k][2];
        gm[k] = ts->mgm[k];
    }
    return ts->n_masses;
}

void truth_sim_track_point(const truth_sim *ts, double t, double *lat, double *lon)
{
    double x[3], xd[3], xdd[3];
    reference_ecef(ts, t, x, xd, xdd);
    *lat = asin(x[2] / sqrt(dot3(x, x)));
    *lon = atan2(x[1], x[0]);
}

void truth_sim_stats(const truth_sim *ts, long *steps, long *rhs_evals)
{
    long ns = 0, nf = 0;
    CVodeGetNumSteps(ts->cvode, &ns);
    CVodeGetNumRhsEvals(ts->cvode, &nf);
    *steps = ns;
    *rhs_evals = nf;
}

void truth_sim_free(truth_sim *ts)
{
    if (!ts) {
        return;
    }
    if (ts->cvode) {
        CVodeFree(&ts->cvode);
    }
    if (ts->nls) {
        SUNNonlinSolFree(ts->nls);
    }
    if (ts->y) {
        N_VDestroy(ts->y);
    }
    if (ts->atol) {
        N_VDestroy(ts->atol);
    }
    if (ts->ctx) {
        SUNContext_Free(&ts->ctx);
    }
    free(ts);
}
