/* Exact analytic kinematics of a survey flight for the C tests (docs/design.md §3, §5),
 * written independently of the flight library: its own normal-field formulas, its own
 * algebra for F = ṗ + ω×p − G. Rhumb line at constant ground speed and heading over an
 * ideal level (East-North-Up) platform, vertical sinusoid r = r0 − A sin(2πt/T), and an
 * optional constant vertical anomaly. */
#ifndef TFLIGHT_H
#define TFLIGHT_H

typedef struct {
    double lat0;     /* rad, geocentric start latitude */
    double heading;  /* rad, clockwise from North */
    double speed;    /* m/s, ground speed */
    double alt;      /* m, start height above a */
    double amp;      /* m, vertical sinusoid amplitude A */
    double period;   /* s, its period T */
    double g3_const; /* m/s², constant vertical anomaly (G3_true − G3_normal) */
} tflight;

typedef struct {
    double q[3], p[3];   /* m, m/s */
    double w[3], dw[3];  /* rad/s, rad/s² */
    double f[3];         /* m/s², true specific force */
    double r, rdot, rddot; /* m, m/s, m/s² */
    double lat;          /* rad */
    double g_up;         /* m/s², true vertical field (normal + anomaly) */
} tflight_state;

/* The paper's experiment: East along 45°, 50 m/s, 1000 m, A = 10 m, T = 20π s. */
void tflight_paper(tflight *fl);

void tflight_eval(const tflight *fl, double t, tflight_state *s);

/* Deterministic standard normal numbers (xorshift64* and Box–Muller). */
double tflight_gauss(unsigned long long *state);

#endif
