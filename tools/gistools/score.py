"""Accuracy of an estimate against the truth, and the oracle Wiener bound (docs/design.md §9).

RMS errors are taken over the 5-95 % span of the line (the ends are transients of every
method) and reported in mGal (1 mGal = 1e-5 m/s^2)."""
import numpy as np

from . import field
from gisref.csvio import read_csv

MGAL = 1e-5  # m/s^2


def span_mask(t, lo=0.05, hi=0.95):
    t0, t1 = t[0], t[-1]
    return (t >= t0 + lo * (t1 - t0)) & (t <= t0 + hi * (t1 - t0))


def rms(err, mask):
    e = err[mask]
    e = e[np.isfinite(e)]
    return float(np.sqrt(np.mean(e * e))) if e.size else float("nan")


def direct_observation(st):
    """The classic direct observation of g3 (m/s^2) at the GNSS epochs: eq. 2 with the
    ideal-platform values q1 = q2 = 0, p1 = w2 r, p2 = -w1 r:
        y = r'' - (w1^2 + w2^2) r - G_Up(r, lat) - F3.
    Returns (index of GNSS epochs, y)."""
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
    """Best linear time-invariant zero-phase estimate of s from y = s + n, built with the
    truth: W = S_s/(S_s + S_n), S_s the periodogram of s, S_n the smoothed periodogram of
    y - s (zero-padded to twice the length). Returns the estimate."""
    n = y.size
    m = 2 * n
    ys = np.fft.rfft(y, m)
    ss = np.fft.rfft(s, m)
    ns = np.fft.rfft(y - s, m)
    ps = np.abs(ss) ** 2
    pn = _smooth(np.abs(ns) ** 2, smooth_bins)
    w = ps / (ps + pn + 1e-300)
    return np.fft.irfft(w * ys, m)[:n]


def _drop_gross_errors(idx, y, s, k=8.0):
    """The oracle knows the truth: samples whose error exceeds k robust sigmas (gross r''
    outliers) are removed before the bound is formed, so that the bound is not inflated
    by errors a gated filter rejects. Returns the kept (idx, y)."""
    e = y - s
    sigma = 1.4826 * np.median(np.abs(e - np.median(e)))
    keep = np.abs(e - np.median(e)) <= k * sigma
    return idx[keep], y[keep]


def oracle_bound(st, tr, step):
    """RMS (m/s^2) of the oracle Wiener estimate from the direct observation, 5-95 %."""
    idx, y = direct_observation(st)
    idx, y = _drop_gross_errors(idx, y, tr["g3"][idx])
    grid, yu = _uniform(idx, y, tr["g3"], step)
    s = tr["g3"][grid]
    est = wiener_oracle(yu, s)
    return rms(est - s, span_mask(st["t"][grid]))


def score(est_path, truth_path, stream_path, t_tol=1e-9):
    """t_tol (s): how far the estimate's epochs may be from the truth's (a single-precision
    build carries t in float)."""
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
