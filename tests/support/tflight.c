#include "tflight.h"

#include <math.h>

#define T_GM 3.986004418e14
#define T_A 6378137.0
#define T_J2 1.08262998905e-3
#define T_OMEGA 7.292115e-5
#define T_PI 3.14159265358979323846

void tflight_paper(tflight *fl)
{
    fl->lat0 = 45.0 * T_PI / 180.0;
    fl->heading = 0.5 * T_PI;
    fl->speed = 50.0;
    fl->alt = 1000.0;
    fl->amp = 10.0;
    fl->period = 20.0 * T_PI;
    fl->g3_const = 0.0;
}

void tflight_eval(const tflight *fl, double t, tflight_state *s)
{
    const double r0 = T_A + fl->alt;
    const double sh = sin(fl->heading);
    const double ch = cos(fl->heading);
    const double v_e = fl->speed * (fabs(sh) < 1e-12 ? 0.0 : sh);
    const double phidot = fl->speed * (fabs(ch) < 1e-12 ? 0.0 : ch) / r0;
    const double lat = fl->lat0 + phidot * t;
    const double sl = sin(lat);
    const double cl = cos(lat);
    const double k = 2.0 * T_PI / fl->period;
    const double r = r0 - fl->amp * sin(k * t);
    const double rdot = -fl->amp * k * cos(k * t);
    const double rddot = fl->amp * k * k * sin(k * t);
    double pdot[3];
    double wxp[3];
    double g_up;
    double g_north;
    int i;
    s->lat = lat;
    s->r = r;
    s->rdot = rdot;
    s->rddot = rddot;
    /* ENU frame rate: (−φ̇, (Ω + λ̇) cos φ, (Ω + λ̇) sin φ), λ̇ = v_E/(r0 cos φ) */
    s->w[0] = -phidot;
    s->w[1] = T_OMEGA * cl + v_e / r0;
    s->w[2] = T_OMEGA * sl + v_e * sl / (cl * r0);
    s->dw[0] = 0.0;
    s->dw[1] = -T_OMEGA * sl * phidot;
    s->dw[2] = T_OMEGA * cl * phidot + v_e * phidot / (r0 * cl * cl);
    s->q[0] = 0.0;
    s->q[1] = 0.0;
    s->q[2] = r;
    s->p[0] = s->w[1] * r;
    s->p[1] = -s->w[0] * r;
    s->p[2] = rdot;
    pdot[0] = s->dw[1] * r + s->w[1] * rdot;
    pdot[1] = -s->dw[0] * r - s->w[0] * rdot;
    pdot[2] = rddot;
    wxp[0] = s->w[1] * s->p[2] - s->w[2] * s->p[1];
    wxp[1] = s->w[2] * s->p[0] - s->w[0] * s->p[2];
    wxp[2] = s->w[0] * s->p[1] - s->w[1] * s->p[0];
    {
        /* WGS84 GM + J2 in local Up and North (docs/design.md §4) */
        const double mu_r2 = T_GM / (r * r);
        const double c = 3.0 * T_J2 * (T_A / r) * (T_A / r);
        const double p2 = 0.5 * (3.0 * sl * sl - 1.0);
        g_up = -mu_r2 * (1.0 - c * p2) + fl->g3_const;
        g_north = -mu_r2 * c * sl * cl;
    }
    s->g_up = g_up;
    for (i = 0; i < 3; ++i) {
        s->f[i] = pdot[i] + wxp[i];
    }
    s->f[1] -= g_north;
    s->f[2] -= g_up;
}

double tflight_gauss(unsigned long long *state)
{
    double u1;
    double u2;
    unsigned long long x;
    do {
        x = *state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        *state = x;
        u1 = (double)((x * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
    } while (u1 <= 0.0);
    x = *state;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *state = x;
    u2 = (double)((x * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * T_PI * u2);
}
