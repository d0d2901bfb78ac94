#include "tune.h"

#include <math.h>

#define GOLDEN 0.61803398874989484820 /* (√5 − 1)/2 */
#define MAX_GRID 64
#define MAX_GOLDEN_STEPS 100

static void keep_best(tune_result *res, double x, double value)
{
    if (value > res->value) {
        res->x = x;
        res->value = value;
    }
}

int tune_maximise(tune_objective f, void *user, double lo, double hi, int n_grid, double tol,
                  tune_result *res)
{
    double grid_f[MAX_GRID] = {0}; /* every entry is written before it is read */
    double step, a, b, c, d, fc, fd;
    int i, best = 0, k;
    if (!(hi > lo) || n_grid < 3 || n_grid > MAX_GRID || !(tol > 0.0)) {
        return -1;
    }
    step = (hi - lo) / (double)(n_grid - 1);
    res->evals = 0;
    for (i = 0; i < n_grid; ++i) {
        grid_f[i] = f(user, lo + step * (double)i);
        res->evals += 1;
        if (isnan(grid_f[i])) {
            return -1;
        }
        if (grid_f[i] > grid_f[best]) {
            best = i;
        }
    }
    res->x = lo + step * (double)best;
    res->value = grid_f[best];
    /* golden section on the bracket [best − 1, best + 1] of the grid */
    a = lo + step * (double)(best > 0 ? best - 1 : 0);
    b = lo + step * (double)(best < n_grid - 1 ? best + 1 : n_grid - 1);
    c = b - GOLDEN * (b - a);
    d = a + GOLDEN * (b - a);
    fc = f(user, c);
    fd = f(user, d);
    res->evals += 2;
    if (isnan(fc) || isnan(fd)) {
        return -1;
    }
    keep_best(res, c, fc);
    keep_best(res, d, fd);
    for (k = 0; k < MAX_GOLDEN_STEPS && b - a > tol; ++k) {
        double x_new, f_new;
        if (fc >= fd) { /* the maximum lies in [a, d] */
            b = d;
            d = c;
            fd = fc;
            c = b - GOLDEN * (b - a);
            fc = f(user, c);
            x_new = c;
            f_new = fc;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + GOLDEN * (b - a);
            fd = f(user, d);
            x_new = d;
            f_new = fd;
        }
        res->evals += 1;
        if (isnan(f_new)) {
            return -1;
        }
        keep_best(res, x_new, f_new);
    }
    res->at_edge = res->x - lo <= tol || hi - res->x <= tol;
    return 0;
}

double tune_epoch_loglik(double y, double s, int gated, double gate_sigma)
{
    const double two_pi = 6.28318530717958647692;
    double u2 = gated ? gate_sigma * gate_sigma : (y / s) * (y / s);
    return -0.5 * (log(two_pi * s * s) + u2);
}
