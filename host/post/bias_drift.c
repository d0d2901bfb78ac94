#include "bias_drift.h"

#include <math.h>

double bias_drift_about_mean_var(double sigma, double tau_s, double t, double t0, double t1)
{
    double u, w, len, v;
    if (!(sigma > 0.0) || !(tau_s > 0.0) || !(t1 > t0)) {
        return 0.0;
    }
    u = (t - t0) / tau_s;
    w = (t1 - t) / tau_s;
    len = (t1 - t0) / tau_s;
    /* expm1 keeps the bracket's cancellation small on a line much shorter than τ */
    v = sigma * sigma * (1.0 + (2.0 / len) * (1.0 + expm1(-u) + expm1(-w) + expm1(-len) / len));
    return v > 0.0 ? v : 0.0;
}
