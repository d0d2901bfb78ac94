#include "track.h"

#include <math.h>

#define PI 3.14159265358979323846
/* Gauss–Legendre sub-intervals per ramp of a turn: with 3 nodes each the error is of order
 * (ramp/8)^7 ψ̇^7 V — below 1e-12 m for any turn the scenario keys accept */
#define RAMP_PIECES 8

static int pattern_legs(const scenario *scn)
{
    return scn->legs > 1.0 ? (int)scn->legs : 1;
}

static double ramp_of(const scenario *scn)
{
    return scn->turn_ramp > 0.0 ? scn->turn_ramp : scn->turn_time / 6.0;
}

void track_leg_span(const scenario *scn, int k, double *t0, double *t1)
{
    const double cycle = scn->leg_time + scn->turn_time;
    if (pattern_legs(scn) == 1) {
        *t0 = 0.0;
        *t1 = scn->duration;
        return;
    }
    *t0 = k * cycle;
    *t1 = k == pattern_legs(scn) - 1 ? scn->duration : *t0 + scn->leg_time;
}

/* Turn j's side: +1 right, −1 left; the serpentine alternates them. */
static double turn_side(const scenario *scn, int j)
{
    const double first = scn->first_turn_left ? -1.0 : 1.0;
    return j % 2 == 0 ? first : -first;
}

int track_leg_at(const scenario *scn, double t)
{
    const double cycle = scn->leg_time + scn->turn_time;
    int k;
    if (pattern_legs(scn) == 1) {
        return 0;
    }
    k = (int)floor(t / cycle);
    if (k >= pattern_legs(scn) - 1) {
        return pattern_legs(scn) - 1;
    }
    if (k < 0) {
        return 0;
    }
    return t - k * cycle <= scn->leg_time ? k : -1;
}

/* The turn-rate profile r(u) ∈ [0, 1] over a turn of length T with ramps τ (raised cosine in
 * and out), its integral R(u) and derivative r'(u). R(T) = T − τ, so the turn rate
 * Ω = π/(T − τ) turns the course by exactly π. */
static void turn_profile(double u, double T, double tau, double *R, double *r, double *rd)
{
    if (u <= tau) {
        *r = 0.5 * (1.0 - cos(PI * u / tau));
        *rd = 0.5 * PI / tau * sin(PI * u / tau);
        *R = 0.5 * u - 0.5 * tau / PI * sin(PI * u / tau);
    } else if (u < T - tau) {
        *r = 1.0;
        *rd = 0.0;
        *R = 0.5 * tau + (u - tau);
    } else {
        const double v = T - u;
        *r = 0.5 * (1.0 - cos(PI * v / tau));
        *rd = -0.5 * PI / tau * sin(PI * v / tau);
        *R = (T - tau) - (0.5 * v - 0.5 * tau / PI * sin(PI * v / tau));
    }
}

/* Within turn j at time u after its start: the course, as track_course. */
static void turn_course(const scenario *scn, int j, double psi_start, double u, track_course *c)
{
    const double T = scn->turn_time;
    const double tau = ramp_of(scn);
    const double omega = turn_side(scn, j) * PI / (T - tau);
    double R, r, rd;
    turn_profile(u, T, tau, &R, &r, &rd);
    c->psi = psi_start + omega * R;
    c->psi_dot = omega * r;
    c->psi_ddot = omega * rd;
}

/* Leg k's course: the first leg's heading, reversed on every other leg. */
static double leg_course(const scenario *scn, int k)
{
    return scn->heading_deg * PI / 180.0 + (k % 2 == 0 ? 0.0 : turn_side(scn, 0) * PI);
}

void track_course_at(const scenario *scn, double t, track_course *c)
{
    const double cycle = scn->leg_time + scn->turn_time;
    const int leg = track_leg_at(scn, t);
    c->psi_dot = 0.0;
    c->psi_ddot = 0.0;
    if (leg >= 0) {
        c->psi = leg_course(scn, leg);
        return;
    }
    {
        const int j = (int)floor(t / cycle);
        turn_course(scn, j, leg_course(scn, j), t - j * cycle - scn->leg_time, c);
    }
}

/* ∫ V (sin ψ, cos ψ) du over [a, b] of turn j: composite three-node Gauss–Legendre. */
static void turn_displacement(const scenario *scn, int j, double psi_start, double a, double b,
                              double en[2])
{
    const double c = 0.5 * sqrt(0.6);
    const double nodes[3] = {0.5 - c, 0.5, 0.5 + c};
    const double weights[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
    const double h = (b - a) / RAMP_PIECES;
    int m, i;
    en[0] = 0.0;
    en[1] = 0.0;
    for (m = 0; m < RAMP_PIECES; ++m) {
        for (i = 0; i < 3; ++i) {
            track_course tc;
            turn_course(scn, j, psi_start, a + (m + nodes[i]) * h, &tc);
            en[0] += weights[i] * h * scn->speed * sin(tc.psi);
            en[1] += weights[i] * h * scn->speed * cos(tc.psi);
        }
    }
}

/* Displacement over the first u seconds of turn j: the ramps by quadrature, the steady part
 * (a linear course) in closed form. */
static void turn_partial(const scenario *scn, int j, double u, double en[2])
{
    const double T = scn->turn_time;
    const double tau = ramp_of(scn);
    const double psi0 = leg_course(scn, j);
    double part[2];
    en[0] = 0.0;
    en[1] = 0.0;
    turn_displacement(scn, j, psi0, 0.0, fmin(u, tau), part);
    en[0] += part[0];
    en[1] += part[1];
    if (u > tau) {
        const double u1 = fmin(u, T - tau);
        track_course c0, c1;
        turn_course(scn, j, psi0, tau, &c0);
        turn_course(scn, j, psi0, u1, &c1);
        /* ψ = ψ(τ) + ψ̇ (u − τ): ∫ sin ψ = (cos ψ(τ) − cos ψ(u1))/ψ̇, ∫ cos ψ = (sin ψ(u1) − sin ψ(τ))/ψ̇ */
        en[0] += scn->speed * (cos(c0.psi) - cos(c1.psi)) / c0.psi_dot;
        en[1] += scn->speed * (sin(c1.psi) - sin(c0.psi)) / c0.psi_dot;
    }
    if (u > T - tau) {
        turn_displacement(scn, j, psi0, T - tau, u, part);
        en[0] += part[0];
        en[1] += part[1];
    }
}

void track_pattern_init(track_pattern *p, const scenario *scn)
{
    int k;
    p->legs = pattern_legs(scn);
    p->east0[0] = 0.0;
    p->north0[0] = 0.0;
    for (k = 1; k < p->legs && k < TRACK_MAX_LEGS; ++k) {
        const double psi = leg_course(scn, k - 1);
        double turn[2];
        turn_partial(scn, k - 1, scn->turn_time, turn);
        p->east0[k] = p->east0[k - 1] + scn->speed * scn->leg_time * sin(psi) + turn[0];
        p->north0[k] = p->north0[k - 1] + scn->speed * scn->leg_time * cos(psi) + turn[1];
    }
}

void track_plane_at(const track_pattern *p, const scenario *scn, double t, double en[2],
                    double en_dot[2], double en_ddot[2])
{
    const double cycle = scn->leg_time + scn->turn_time;
    const int leg = track_leg_at(scn, t);
    track_course c;
    track_course_at(scn, t, &c);
    en_dot[0] = scn->speed * sin(c.psi);
    en_dot[1] = scn->speed * cos(c.psi);
    /* d/dt V (sin ψ, cos ψ) = V ψ̇ (cos ψ, −sin ψ) */
    en_ddot[0] = scn->speed * c.psi_dot * cos(c.psi);
    en_ddot[1] = -scn->speed * c.psi_dot * sin(c.psi);
    if (leg >= 0) {
        double t0, t1;
        track_leg_span(scn, leg, &t0, &t1);
        en[0] = p->east0[leg] + en_dot[0] * (t - t0);
        en[1] = p->north0[leg] + en_dot[1] * (t - t0);
    } else {
        const int j = (int)floor(t / cycle);
        const double psi = leg_course(scn, j);
        double turn[2];
        turn_partial(scn, j, t - j * cycle - scn->leg_time, turn);
        en[0] = p->east0[j] + scn->speed * scn->leg_time * sin(psi) + turn[0];
        en[1] = p->north0[j] + scn->speed * scn->leg_time * cos(psi) + turn[1];
    }
}
