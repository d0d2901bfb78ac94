/* The vertical accelerometer's bias instability in the smoothed σ given f3.
 *
 * The filter's f3 is a random constant: the vertical channel sees g3 − f3 (docs/design.md
 * §3), so an accelerometer bias that wanders slowly during the line passes into g3 with
 * unit gain, and no line can tell it from gravity. A survey's ties remove the line's mean
 * offset; what is left of the wander is its departure from the line's mean, which σ given
 * f3 must include to say what the error about the mean is. For a first-order Gauss–Markov
 * bias b(t) of σ_b and correlation time τ (a datasheet's "bias instability" with its
 * correlation time), over a line [t0, t1] of T = t1 − t0 (docs/design.md §6):
 *
 *   E[(b(t) − b̄)²] = σ_b² {1 + (2/L) [1 + expm1(−u) + expm1(−w) + expm1(−L)/L]},
 *   u = (t − t0)/τ, w = (t1 − t)/τ, L = T/τ,
 *
 * from E[b(t)b(s)] = σ_b² e^{−|t−s|/τ}: σ_b² − 2 Cov(b(t), b̄) + Var(b̄), with
 * Cov(b(t), b̄) = (σ_b² τ/T)(2 − e^{−u} − e^{−w}) and
 * Var(b̄) = (2 σ_b² τ/T)(1 − (τ/T)(1 − e^{−L})). */
#ifndef GIS_HOST_BIAS_DRIFT_H
#define GIS_HOST_BIAS_DRIFT_H

/* The variance (in sigma's unit, squared) of the bias's departure from its mean over
 * [t0, t1] at t (s), as above; 0 when sigma is 0, the line has no length or tau_s is not
 * > 0 (no instability stated). Never negative. */
double bias_drift_about_mean_var(double sigma, double tau_s, double t, double t0, double t1);

#endif
