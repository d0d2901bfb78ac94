/* Maximum-likelihood tuning of one filter parameter for a posteriori runs (gis run with
 * "auto" in its configuration, README "Tuning the anomaly model"). The objective is the
 * log-likelihood of the innovation sequence of a whole forward pass (docs/design.md §7,
 * innovation y with variance S): a quantity the filter computes from the measurements
 * alone, so the choice never sees the truth. */
#ifndef GIS_HOST_TUNE_H
#define GIS_HOST_TUNE_H

/* Objective to maximise at x; NAN aborts the search (an I/O or numeric failure). */
typedef double (*tune_objective)(void *user, double x);

typedef struct {
    double x;      /* argument of the largest value found */
    double value;  /* that value */
    int evals;     /* objective evaluations spent */
    int at_edge;   /* 1 if x ended within tol of lo or hi: the maximum may lie outside */
} tune_result;

/* Maximise f over [lo, hi]: n_grid equally spaced points (n_grid >= 3), then golden-section
 * search inside the two grid intervals around the best point until the bracket is narrower
 * than tol (> 0). Assumes f unimodal near its grid maximum. 0 ok, -1 if f returned NAN or
 * the arguments are invalid. */
int tune_maximise(tune_objective f, void *user, double lo, double hi, int n_grid, double tol,
                  tune_result *res);

/* Contribution of one epoch to the innovation log-likelihood (natural log): innovation
 * y and its standard deviation s (same unit) of an applied update; for an update rejected
 * by the gate, the value at the gate |y| = gate_sigma·s, so that candidates which gate
 * different epochs stay comparable (a Huber-type bound on the outliers' influence). */
double tune_epoch_loglik(double y, double s, int gated, double gate_sigma);

#endif
