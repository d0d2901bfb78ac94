"""Which anomaly model makes the smoothed σ honest: the integrated random walk of the default
path (second order), a twice-integrated one (third order, a spectrum falling as k⁻⁶
instead of k⁻⁴) and the two together, each with its PSD chosen by the innovation
likelihood, compared by NEES and RMS against the truth (docs/results.md §1.6).

A reduced model of the radius-3d vertical channel (docs/design.md §3, §3a), small enough to
run many realisations: the height error δq3 of the INS, driven by the anomaly
(δṗ3 = −g3, the INS carrying normal gravity only), observed through the GNSS height with
its white noise and its first-order Gauss–Markov wander:

.. math::

    \\dot{\\delta q_3} = \\delta p_3, \\quad \\dot{\\delta p_3} = -g_3 + w_a, \\quad
    \\dot g_3 = s, \\quad \\dot s = c + w_s, \\quad \\dot c = w_c, \\quad
    \\dot\\varepsilon = -\\varepsilon/\\tau + w_\\varepsilon, \\qquad
    z = \\delta q_3 + \\varepsilon + v,

with s (and c) in time units, so that for a ground speed V the along-track PSDs of
docs/design.md §3 are q_s = V³ q_s,track and q_c = V⁵ q_c,track. The truth's g3 comes from
`gis sim`; the horizontal channel, the jumps and the float intervals are left out (where
the full path misses its NEES target, the reduced channel's NEES is within 10 % of it:
docs/results.md §1.6)."""
import re

import numpy as np
from scipy.linalg import expm

DQ3, DP3, G3, S, C, EG = range(6)   # δq3, δp3, g3, its slope, its curvature, the wander
ACCEL_PSD = 1e-6 ** 2 / 25.0   # (m/s²)²/s: the realistic lines' f3 white noise, 1e-6 at 25 Hz


def discretise(q_slope, q_curv, dt, gm_sigma, gm_tau):
    """The transition and process noise of the reduced vertical channel over dt, exactly, by
    Van Loan's matrix exponential.

    Parameters
    ----------
    q_slope, q_curv : float
        PSD of the slope's and of the curvature's white noise, in time units
        ((m/s²)²/s³ and (m/s²)²/s⁵); q_curv = 0 removes the curvature state's input, and
        with it the third-order part.
    dt : float
        s, the measurement interval.
    gm_sigma, gm_tau : float
        m and s, the stationary σ and correlation time of the GNSS height's wander.

    Returns
    -------
    phi, q : numpy.ndarray, shape (6, 6)
        Φ = exp(A dt) and Q = ∫ exp(A u) Qc exp(Aᵀ u) du over [0, dt].
    """
    a = np.zeros((6, 6))
    a[DQ3, DP3] = 1.0
    a[DP3, G3] = -1.0
    a[G3, S] = 1.0
    a[S, C] = 1.0
    a[EG, EG] = -1.0 / gm_tau
    qc = np.zeros((6, 6))
    qc[DP3, DP3] = ACCEL_PSD
    qc[S, S] = q_slope
    qc[C, C] = q_curv
    qc[EG, EG] = 2.0 * gm_sigma ** 2 / gm_tau
    m = np.zeros((12, 12))
    m[:6, :6] = -a
    m[:6, 6:] = qc
    m[6:, 6:] = a.T
    e = expm(m * dt)
    phi = e[6:, 6:].T
    return phi, phi @ e[:6, 6:]


def initial_covariance(gm_sigma, third_order):
    """P0 of the reduced channel: loose on the INS errors and on g3 (50 mGal), the slope and
    curvature at a few times their steady spread, the wander at its stationary σ².

    Parameters
    ----------
    gm_sigma : float
        m.
    third_order : bool
        Whether the curvature is a state (else its variance is 0 and it stays 0).

    Returns
    -------
    numpy.ndarray, shape (6, 6)
    """
    return np.diag([1.0, 0.1, 5e-4 ** 2, 1e-6 ** 2, 1e-9 ** 2 if third_order else 0.0, gm_sigma ** 2])


def smooth(z, phi, q, p0, h, r, backward=True):
    """Kalman filter and Rauch–Tung–Striebel smoother over equally spaced scalar
    measurements z = h·x + v (docs/design.md §6).

    Parameters
    ----------
    z : numpy.ndarray, shape (N,)
        m, the measured height minus the INS height.
    phi, q, p0 : numpy.ndarray, shape (n, n)
    h : numpy.ndarray, shape (n,)
    r : float
        m², the white noise's variance.
    backward : bool
        False: the forward pass only, for the likelihood (xs and ps are then None).

    Returns
    -------
    loglik : float
        The innovations' Gaussian log-likelihood, up to a constant: −½ Σ (ln S + ν²/S).
    xs : numpy.ndarray, shape (N, n)
        The smoothed states.
    ps : numpy.ndarray, shape (N, n, n)
        Their covariance.
    """
    n, nx = len(z), len(h)
    xf, pf = np.zeros((n, nx)), np.zeros((n, nx, nx))
    xp, pp = np.zeros((n, nx)), np.zeros((n, nx, nx))
    x, p, loglik = np.zeros(nx), p0.copy(), 0.0
    for k in range(n):
        if k:
            x, p = phi @ x, phi @ p @ phi.T + q
        xp[k], pp[k] = x, p
        ph = p @ h
        s = h @ ph + r
        nu = z[k] - h @ x
        loglik -= 0.5 * (np.log(s) + nu * nu / s)
        x, p = x + ph * (nu / s), p - np.outer(ph, ph) / s
        xf[k], pf[k] = x, p
    if not backward:
        return loglik, None, None
    xs, ps = xf.copy(), pf.copy()
    for k in range(n - 2, -1, -1):
        gain = np.linalg.solve(pp[k + 1], phi @ pf[k]).T
        xs[k] = xf[k] + gain @ (xs[k + 1] - xp[k + 1])
        ps[k] = pf[k] + gain @ (ps[k + 1] - pp[k + 1]) @ gain.T
    return loglik, xs, ps


# The searched PSDs (time units), in quarter decades: the second-order optimum of the six
# realistic lines lies at 3e-15..3e-14, the third-order one at 1e-18..1e-17. The grid of
# both holds the second order's points around its optimum with no curvature noise, so it
# can only differ from it where the likelihood prefers some.
GRIDS = {
    "second": [(qs, 0.0) for qs in np.logspace(-18, -12, 25)],
    "third": [(0.0, qc) for qc in np.logspace(-24, -16, 33)],
    "both": [(qs, qc) for qs in np.logspace(-16, -12, 17) for qc in [0.0] + list(np.logspace(-22, -17, 6))],
}


def wander(n, dt, sigma, tau, rng):
    """A first-order Gauss–Markov sequence, stationary from its first sample.

    Parameters
    ----------
    n : int
    dt, sigma, tau : float
        s, m, s.
    rng : numpy.random.Generator

    Returns
    -------
    numpy.ndarray, shape (n,)
        m.
    """
    a = np.exp(-dt / tau)
    out = np.empty(n)
    out[0] = sigma * rng.standard_normal()
    for k in range(1, n):
        out[k] = a * out[k - 1] + sigma * np.sqrt(1.0 - a * a) * rng.standard_normal()
    return out


def height_error(t, g3):
    """The INS height error that the anomaly alone drives: δq3 = −∬ g3, by the trapezoid rule
    on the truth's own grid (docs/design.md §3: the INS carries normal gravity only).

    Parameters
    ----------
    t, g3 : numpy.ndarray
        s and m/s².

    Returns
    -------
    numpy.ndarray
        m, zero at t[0] with zero rate.
    """
    dt = np.diff(t)
    p3 = -np.concatenate([[0.0], np.cumsum(0.5 * (g3[1:] + g3[:-1]) * dt)])
    return np.concatenate([[0.0], np.cumsum(0.5 * (p3[1:] + p3[:-1]) * dt)])


# The height errors gis sim drew, as the header of its .pos states them (host/sim/sim_solution.c)
POS_HEIGHT_ERRORS = re.compile(r"^% errors\s*: h white (\S+) m, Gauss-Markov (\S+) m over (\S+) s, "
                               r"random walk (\S+) m/sqrt\(s\)", re.M)


def simulated_height_noise(pos_path, truth):
    """What a `gis sim` line's GNSS height carries: its rate and its errors.

    Parameters
    ----------
    pos_path : str
        The line's gnss.pos, whose ``% errors :`` header line states the errors drawn.
    truth : dict of str to numpy.ndarray
        The line's truth.csv (``t`` s, ``gnss`` 1 at the epochs with a fix).

    Returns
    -------
    tuple of float
        The solution's rate (Hz, from the median spacing of the fixes), the height's white σ
        (m), its Gauss–Markov σ (m) and τ (s), and its random walk (m/√s).

    Raises
    ------
    ValueError
        When the header line is missing.
    """
    with open(pos_path) as f:
        m = POS_HEIGHT_ERRORS.search(f.read(4096))
    if m is None:
        raise ValueError(f"{pos_path}: no '% errors : h white ...' header line (not written by gis sim)")
    rate = 1.0 / float(np.median(np.diff(truth["t"][truth["gnss"] > 0])))
    return (rate,) + tuple(float(v) for v in m.groups())


def averaged_white_sigma(white, sol_rate, rate):
    """σ of a white noise sampled at sol_rate once averaged down to rate (the reduced channel
    runs at most at 2 Hz): σ / √(sol_rate / rate).

    Parameters
    ----------
    white : float
        m, σ per sample at sol_rate.
    sol_rate, rate : float
        Hz; rate ≤ sol_rate.

    Returns
    -------
    float
        m, σ per sample at rate.
    """
    return white / np.sqrt(sol_rate / rate)


# The wander model of the default path (gis run --gnss: 3 cm over 300 s), told to the
# reduced filter whatever the line's own wander is, as gis run is
MODEL_GM_SIGMA_M, MODEL_GM_TAU_S = 0.03, 300.0


def line_scores(t, g3, rate, noise, seeds, models=("second", "third", "both")):
    """NEES and RMS of the smoothed g3 for each anomaly model over noise realisations, each
    model's PSD chosen per realisation by the likelihood over its grid.

    Parameters
    ----------
    t, g3 : numpy.ndarray
        The truth's time (s) and anomaly (m/s²).
    rate : float
        Hz, the measurement rate (a multiple of the truth's, which is resampled).
    noise : tuple of float
        (white σ m, wander σ m, wander τ s, random walk m/√s) of the GNSS height. The filter
        is told the white σ (as a .pos gives it) and the default wander model
        (MODEL_GM_SIGMA_M, MODEL_GM_TAU_S), not the line's wander nor its walk.
    seeds : sequence of int
    models : sequence of str
        Keys of GRIDS.

    Returns
    -------
    dict
        Per model, an array (len(seeds), 4): the chosen slope PSD, curvature PSD, NEES and
        RMS (mGal) of g3 over the 5–95 % span.
    """
    step = max(1, int(round(1.0 / rate / (t[1] - t[0]))))
    tg, gg, qg = t[::step], g3[::step], height_error(t, g3)[::step]
    dt = tg[1] - tg[0]
    span = slice(int(0.05 * len(tg)), int(0.95 * len(tg)))
    white, gm_sigma, gm_tau, walk = noise
    out = {m: [] for m in models}

    def run(z, psd, backward):
        # without curvature noise the curvature stays 0 and is left out (its zero variance
        # would make the smoother's predicted covariance singular)
        keep = np.array([i for i in range(6) if psd[1] > 0 or i != C])
        phi, q = discretise(psd[0], psd[1], dt, MODEL_GM_SIGMA_M, MODEL_GM_TAU_S)
        p0 = initial_covariance(MODEL_GM_SIGMA_M, psd[1] > 0)
        h = np.isin(keep, (DQ3, EG)).astype(float)
        sel = np.ix_(keep, keep)
        return smooth(z, phi[sel], q[sel], p0[sel], h, white ** 2, backward)
    for seed in seeds:
        rng = np.random.default_rng(seed)
        z = (qg + wander(len(tg), dt, gm_sigma, gm_tau, rng) + white * rng.standard_normal(len(tg)) +
             np.cumsum(walk * np.sqrt(dt) * rng.standard_normal(len(tg))))
        for m in models:
            best = max(GRIDS[m], key=lambda psd: run(z, psd, False)[0])
            _, xs, ps = run(z, best, True)
            err = xs[span, G3] - gg[span]
            out[m].append((best[0], best[1], float(np.mean(err ** 2 / ps[span, G3, G3])),
                           float(np.sqrt(np.mean(err ** 2)) * 1e5)))
    return {m: np.array(v) for m, v in out.items()}
