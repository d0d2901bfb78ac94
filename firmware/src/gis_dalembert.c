#include "gis_dalembert.h"

gis_real gis_dalembert_residual(const gis_dalembert_in *in)
{
    const gis_real *w = in->w;
    const gis_real *dw = in->dw;
    const gis_real *q = in->q;
    const gis_real *p = in->p;
    return in->rddot - (dw[1] + w[0] * w[2]) * q[0] - (w[1] * w[2] - dw[0]) * q[1] +
           (w[0] * w[0] + w[1] * w[1]) * q[2] - GIS_R(2.0) * w[1] * p[0] +
           GIS_R(2.0) * w[0] * p[1] - in->g3 - in->f3;
}

void gis_dalembert_h_row(const gis_real w[3], const gis_real dw[3], const gis_real gamma3[3],
                         gis_real h[GIS_NX])
{
    int i;
    for (i = 0; i < GIS_NX; ++i) {
        h[i] = GIS_R(0.0);
    }
    h[GIS_DQ1] = -(dw[1] + w[0] * w[2] + gamma3[0]);
    h[GIS_DQ2] = -(w[1] * w[2] - dw[0] + gamma3[1]);
    h[GIS_DP1] = GIS_R(-2.0) * w[1];
    h[GIS_DP2] = GIS_R(2.0) * w[0];
    h[GIS_G3] = GIS_R(1.0);
    h[GIS_F3] = GIS_R(-1.0);
}
