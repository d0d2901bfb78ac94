"""Accuracy of an estimate against the truth, and the oracle Wiener bound (docs/design.md §9).

RMS errors are taken over the 5-95 % span of the line (the ends are transients of every
method) and reported in mGal (1 mGal = 1e-5 m/s^2)."""
import numpy as np

from . import field
from gisref.csvio import read_csv

MGAL = 1e-5  # m/s^2


def span_mask(t, lo=0.05, hi=0.95):
    """The epochs inside the scored span, the 5–95 % of the line by default (the ends are left
    to the start-up and to the smoother's edge).

    Parameters
    ----------
    t : numpy.ndarray
        s.
    lo, hi : float
        Fractions of the line.

    Returns
    -------
    numpy.ndarray of bool
    """
    t0, t1 = t[0], t[-1]
    return (t >= t0 + lo * (t1 - t0)) & (t <= t0 + hi * (t1 - t0))


def rms(err, mask, about_mean=False):
    r"""The RMS of the finite errors inside a mask.

    .. math:: \sqrt{\overline{e^2}}, \text{ or about the mean } \sqrt{\overline{(e - \bar e)^2}}

    Parameters
    ----------
    err : numpy.ndarray
    mask : numpy.ndarray of bool
    about_mean : bool
        The RMS about the errors' mean: a line's constant offset (the vertical
        accelerometer's bias, which no line separates from gravity and a survey's ties
        remove) apart.

    Returns
    -------
    float
        In err's unit; NaN when no finite value is inside.
    """
    e = err[mask]
    e = e[np.isfinite(e)]
    if about_mean and e.size:
        e = e - np.mean(e)
    return float(np.sqrt(np.mean(e * e))) if e.size else float("nan")


def direct_observation(st):
    """The classic direct observation of g3 at the GNSS epochs (docs/design.md §9): eq. 2 with the
    ideal-platform values q1 = q2 = 0, p1 = ω2 r, p2 = −ω1 r,
    y = r̈ − (ω1² + ω2²) r − G_Up(r, φ) − F3.

    Parameters
    ----------
    st : dict
        The stream.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The indices of the GNSS epochs and y (m/s²).
    """
    have = np.isfinite(st["r"]) & np.isfinite(st["rddot"]) & np.isfinite(st["lat"])
    idx = np.flatnonzero(have)
    r = st["r"][idx]
    lat = np.radians(st["lat"][idx])
    g_up, _ = field.normal_up_north(r, lat)
    y = st["rddot"][idx] - (st["w1"][idx] ** 2 + st["w2"][idx] ** 2) * r - g_up - st["f3"][idx]
    return idx, y


def _uniform(idx, y, s_full, step, seed=0):
    """Series on the GNSS grid (every step-th epoch). Epochs without GNSS (gaps, outliers
    removed) are filled by the oracle with the truth plus white noise of the observed
    noise level, so that the bound is that of a line without the gap: a lower bound for
    the line as flown. s_full is the truth at every epoch."""
    grid = np.arange(0, s_full.size, step)
    out = np.full(grid.size, np.nan)
    pos = np.searchsorted(grid, idx)
    ok = (pos < grid.size) & (grid[np.minimum(pos, grid.size - 1)] == idx)
    out[pos[ok]] = y[ok]
    e = y - s_full[idx]
    sigma = 1.4826 * np.median(np.abs(e - np.median(e)))
    miss = np.isnan(out)
    rng = np.random.default_rng(seed)
    out[miss] = s_full[grid[miss]] + sigma * rng.standard_normal(int(miss.sum()))
    return grid, out


def _smooth(x, width):
    k = np.ones(width) / width
    return np.convolve(np.concatenate([x[width:0:-1], x, x[-2:-width - 2:-1]]), k, "same")[width:-width]


def wiener_oracle(y, s, smooth_bins=33):
    """The best linear time-invariant zero-phase estimate of s from y = s + n, built with the truth
    (docs/design.md §9): W = S_s / (S_s + S_n), S_s the periodogram of s, S_n the smoothed
    periodogram of y − s, both zero-padded to twice the length.

    Parameters
    ----------
    y, s : numpy.ndarray
        The observation and the signal, on one uniform grid.
    smooth_bins : int
        The width of the noise periodogram's moving average, in bins.

    Returns
    -------
    numpy.ndarray
        The estimate of s.
    """
    n = y.size
    m = 2 * n
    ys = np.fft.rfft(y, m)
    ss = np.fft.rfft(s, m)
    ns = np.fft.rfft(y - s, m)
    ps = np.abs(ss) ** 2
    pn = _smooth(np.abs(ns) ** 2, smooth_bins)
    w = ps / (ps + pn + 1e-300)
    return np.fft.irfft(w * ys, m)[:n]


def causal_wiener_response(ps, pn, memory):
    r"""The causal Wiener filter (Wiener-Hopf) for s from y = s + n with s and n
    uncorrelated, from their spectra on an rfft grid of length m = 2(len(ps) - 1), as a
    causal FIR of ``memory`` taps (docs/design.md §9): the spectral factorisation
    S_y = ps + pn = |G|^2 with G minimum phase (Kolmogorov: the cepstrum of ln S_y folded
    onto its causal half), then

    .. math:: H = \frac{1}{G} \left[ \frac{S_s}{G^*} \right]_+

    with [.]_+ the causal part (lags 0 ... m/2 - 1), and H's impulse response cut to
    lags 0 ... memory - 1. The estimate at k uses y up to k and no later.

    Parameters
    ----------
    ps, pn : numpy.ndarray
        The signal's and the noise's spectra (any common scale), bins 0 ... m/2.
    memory : int
        Taps of the FIR, 1 ... m/2.

    Returns
    -------
    numpy.ndarray
        The filter's frequency response on the same rfft grid (complex).
    """
    m = 2 * (ps.size - 1)
    if not 1 <= memory <= m // 2:
        raise ValueError(f"memory {memory} outside 1 ... {m // 2} taps")
    sy = ps + pn
    floor = 1e-300 + 1e-15 * float(np.max(sy))  # ln of a spectrum that touches zero
    cep = np.fft.irfft(np.log(np.maximum(sy, floor)), m)
    fold = np.zeros(m)
    fold[0] = 0.5 * cep[0]
    fold[1:m // 2] = cep[1:m // 2]
    fold[m // 2] = 0.5 * cep[m // 2]
    g = np.exp(np.fft.rfft(fold, m))                    # minimum phase, |G|^2 = S_y
    x = np.fft.irfft(ps / np.conj(g), m)
    x[m // 2:] = 0.0                                    # [.]_+: the causal lags
    h = np.fft.irfft(np.fft.rfft(x, m) / g, m)
    h[memory:] = 0.0                                    # the FIR's memory
    return np.fft.rfft(h, m)


def wiener_error_variance(ps, pn, resp):
    r"""The error variance of the estimate H y of s (s, n uncorrelated, on an rfft grid of
    even length m), by Parseval:

    .. math:: \sigma_e^2 = \frac{1}{m} \sum_k |1 - H_k|^2 S_{s,k} + |H_k|^2 S_{n,k}

    over the full grid (the rfft bins weighted twice except 0 and m/2).

    Parameters
    ----------
    ps, pn : numpy.ndarray
        The spectra as DTFT values (variance = mean over the full grid).
    resp : numpy.ndarray
        The filter's response on the same grid.

    Returns
    -------
    float
    """
    w = np.full(ps.size, 2.0)
    w[0] = w[-1] = 1.0
    e = np.abs(1.0 - resp) ** 2 * ps + np.abs(resp) ** 2 * pn
    return float(np.sum(w * e) / (2 * (ps.size - 1)))


def _drop_gross_errors(idx, y, s, k=8.0):
    """The oracle knows the truth: samples whose error exceeds k robust sigmas (gross r''
    outliers) are removed before the bound is formed, so that the bound is not inflated
    by errors a gated filter rejects. Returns the kept (idx, y)."""
    e = y - s
    sigma = 1.4826 * np.median(np.abs(e - np.median(e)))
    keep = np.abs(e - np.median(e)) <= k * sigma
    return idx[keep], y[keep]


def oracle_bound(st, tr, step):
    """The oracle Wiener bound of a line (docs/design.md §9): the RMS of the zero-phase Wiener
    estimate of g3 from the direct observation, with the true signal and noise spectra.

    Parameters
    ----------
    st, tr : dict
        The stream and the truth.
    step : int
        Epochs between the GNSS samples used.

    Returns
    -------
    float
        m/s², over the 5–95 % span.
    """
    idx, y = direct_observation(st)
    idx, y = _drop_gross_errors(idx, y, tr["g3"][idx])
    grid, yu = _uniform(idx, y, tr["g3"], step)
    s = tr["g3"][grid]
    est = wiener_oracle(yu, s)
    return rms(est - s, span_mask(st["t"][grid]))


def score(est_path, truth_path, stream_path, t_tol=1e-9):
    """The causal estimate of a line against its truth and its oracle bound.

    Parameters
    ----------
    est_path, truth_path, stream_path : str
    t_tol : float
        s, how far the estimate's epochs may be from the truth's (a single-precision build
        carries t in float).

    Returns
    -------
    dict
        causal_rms_mgal and wiener_bound_mgal (mGal over the 5–95 % span), their ratio, and
        mean_sigma_mgal when the estimate has g3_sigma.

    Raises
    ------
    ValueError
        When the estimate and the truth are not on the same epochs.
    """
    est = read_csv(est_path)
    tr = read_csv(truth_path)
    st = read_csv(stream_path)
    if est["t"].size != tr["t"].size or np.max(np.abs(est["t"] - tr["t"])) > t_tol:
        raise ValueError("estimate and truth are not on the same epochs")
    mask = span_mask(tr["t"])
    causal = rms(est["g3"] - tr["g3"], mask)
    dt = np.median(np.diff(st["t"]))
    have = np.isfinite(st["r"])
    gnss_dt = np.median(np.diff(st["t"][have]))
    step = max(1, int(round(gnss_dt / dt)))
    bound = oracle_bound(st, tr, step)
    out = {"causal_rms_mgal": causal / MGAL, "wiener_bound_mgal": bound / MGAL,
           "ratio": causal / bound}
    if "g3_sigma" in est:
        out["mean_sigma_mgal"] = float(np.nanmean(est["g3_sigma"][mask])) / MGAL
    return out
