#include "tcommon.h"

#include <math.h>

void tc_real_vec(const double *in, int n, gis_real *out)
{
    int i;
    for (i = 0; i < n; ++i) {
        out[i] = (gis_real)in[i];
    }
}

gis_time tc_time(double t)
{
    gis_time out;
    double whole;
    if (!isfinite(t)) { /* carried in the fraction, where the library looks for it */
        out.sec = 0;
        out.frac = (gis_real)t;
        return out;
    }
    whole = floor(t);
    out.sec = (int64_t)whole;
    out.frac = (gis_real)(t - whole);
    if (!(out.frac < (gis_real)1.0)) { /* t - whole rounded up to 1 */
        out.sec += 1;
        out.frac = (gis_real)0.0;
    }
    return out;
}

void tc_input(const tflight *fl, double t, gis_input *in)
{
    tflight_state s;
    int i;
    tflight_eval(fl, t, &s);
    in->t = tc_time(t);
    for (i = 0; i < 3; ++i) {
        in->f[i] = s.f[i];
        in->w[i] = s.w[i];
        in->dw[i] = s.dw[i];
    }
    in->has_dw = 1;
    in->has_gnss = 1;
    in->r = s.r;
    in->rdot = s.rdot;
    in->rddot = s.rddot;
    in->lat = s.lat;
    in->r_sigma = 0.0;
    /* the true horizontal velocity, applied only by a configuration with gnss_vh_sigma */
    in->vh[0] = s.p[0];
    in->vh[1] = s.p[1];
    in->has_vh = 1;
}

void tc_sample(const tflight_state *s, gis_ins_sample *out)
{
    int i;
    for (i = 0; i < 3; ++i) {
        out->f[i] = s->f[i];
        out->w[i] = s->w[i];
    }
    out->r = s->r;
    out->rdot = s->rdot;
    out->sin_lat = sin(s->lat);
    out->cos_lat = cos(s->lat);
}

int tc_covariance_ok(const gis_filter *filter)
{
    gis_filter_state st;
    double l[GIS_NX][GIS_NX];
    int idx[GIS_NX];
    int n = 0;
    int i;
    int j;
    int k;
    gis_filter_get_state(filter, &st);
    for (i = 0; i < GIS_NX; ++i) {
        if (st.active[i]) {
            idx[n++] = i;
        }
        for (j = 0; j < GIS_NX; ++j) {
            if (st.p.m[i][j] != st.p.m[j][i]) {
                return 0;
            }
        }
    }
    for (i = 0; i < n; ++i) {
        for (j = 0; j <= i; ++j) {
            double s = st.p.m[idx[i]][idx[j]];
            for (k = 0; k < j; ++k) {
                s -= l[i][k] * l[j][k];
            }
            if (i == j) {
                if (!(s > 0.0)) {
                    return 0;
                }
                l[i][i] = sqrt(s);
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    return 1;
}
