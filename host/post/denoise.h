/* The post-processing methods of gis post on a regularly sampled line (docs/design.md §6):
 * wavelet (db10) threshold estimators with the paper's Φ criterion and its search, the
 * discrepancy rule, the level-wise universal, SURE and BayesShrink thresholds from each
 * level's MAD noise σ, and the classic zero-phase Butterworth low-pass. */
#ifndef GIS_HOST_DENOISE_H
#define GIS_HOST_DENOISE_H

#include <stddef.h>

#include "wavelet.h"

#define DENOISE_PHI_GRID 40  /* thresholds tried per level in the Φ search */
#define DENOISE_PHI_SWEEPS 8 /* coordinate sweeps over the levels */

typedef enum { DENOISE_HARD, DENOISE_SOFT } denoise_threshold;

/* The level-wise rules of denoise_levelwise. */
typedef enum { DENOISE_UNIVERSAL, DENOISE_SURE, DENOISE_BAYES } denoise_rule;

/* One line to denoise: its decomposition and what the searches compare with. */
typedef struct {
    const wv_coeffs *w;     /* wv_wavedec of z to levels */
    const double *z;        /* m samples (m/s²) */
    const double *sig;      /* m per-sample σ of z (m/s²; the discrepancy rule only) */
    size_t m;
    int levels;
    denoise_threshold kind; /* hard or soft thresholds */
    wv_mode mode;           /* the transform's boundary mode */
} denoise_job;

/* z̃ = P(z): details of level k (1 = finest) thresholded at lam[k], reconstructed into out
 * (the length of the decomposed series). 0, or −1 out of memory. */
int denoise_reconstruct(const wv_coeffs *c, const double *lam, denoise_threshold kind,
                        wv_mode mode, double *out);

/* The paper's criterion Φ = |⟨z − z̃, z̃⟩| / (‖z − z̃‖ ‖z‖) (docs/design.md §6); 0 when z̃ = z
 * or z = 0. */
double denoise_phi(const double *z, const double *zt, size_t n);

/* Median absolute deviation / 0.6745: the robust noise σ of a detail level. */
double denoise_mad_sigma(const double *d, size_t n);

/* The SURE threshold of unit-variance data x (n values) for soft thresholding: the λ that
 * minimises Stein's unbiased risk n − 2 #{|x| ≤ λ} + Σ min(x², λ²). */
double denoise_sure_threshold(const double *x, size_t n);

/* 4th-order Butterworth low-pass of cut-off period cutoff_s (s) on x (n samples, dt s
 * apart) into y: bilinear transform, two biquads, applied forward and backward (zero
 * phase) over odd-reflection padding. 0, or −1 out of memory. */
int denoise_butterworth(const double *x, size_t n, double dt, double cutoff_s, double *y);

/* The paper's search: from λ_k = max|H_k| (all details removed), each level in turn tries
 * DENOISE_PHI_GRID thresholds from max|H_k| down to max|H_k|/1000 (geometric), keeping the
 * one that minimises Φ, until a sweep changes nothing. lam[1..levels] and *phi_value get
 * the result; zt is scratch of m values. 0, or −1 out of memory. */
int denoise_phi_search(const denoise_job *j, double *lam, double *zt, double *phi_value);

/* λ_k = κ max|H_k|, κ by bisection so that ‖z − z̃‖² = Σ σ_i² (the filter's own error
 * budget). zt is scratch of m values. 0, or −1 out of memory. */
int denoise_discrepancy(const denoise_job *j, double *lam, double *zt);

/* Level-wise thresholds from the MAD σ of each level: universal σ √(2 ln m), SURE, or
 * BayesShrink σ²/σ_x. 0, or −1 out of memory. */
int denoise_levelwise(const denoise_job *j, denoise_rule rule, double *lam);

#endif
