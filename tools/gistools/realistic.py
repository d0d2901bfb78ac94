"""Lines with realistic GNSS: an IMU log and a receiver's GNSS solution (gis sim writes
imu.csv and gnss.pos), scored three ways (docs/design.md §9):

- the default a posteriori path, `gis run imu.csv --gnss gnss.pos --smooth` (g3_rts), and
  its causal column;
- the classic chain on the same positions: the geocentric radius of every fix, its second
  derivative by a local quadratic (Savitzky-Golay, 4 s), the direct observation
  r'' - (w1^2 + w2^2) r - G_up - F3 with the IMU interpolated to the fix times, then a
  zero-phase 4th-order Butterworth at the cut-off (30-900 s) that is best against the
  truth: an oracle baseline;
- the oracle LTI bound: a zero-phase Wiener filter W = S_s/(S_s + S_n) from the true
  signal's spectrum and the noise spectrum of that direct observation averaged over noise
  seeds (not the realisation), on the same line without gaps, jumps and float intervals.

This module reads .pos itself (numpy), independently of the C reader."""
import os
import subprocess

import numpy as np
from scipy.signal import butter, savgol_filter, sosfiltfilt
from scipy.signal.windows import tukey

from gisref import gnss

from . import field, score
from .csvio import read_csv

GPS_WEEK_S = 604800
SG_WINDOW_S = 4.0     # s, local quadratic of the classic chain's second derivative
BOUND_SEEDS = 4       # noise realisations averaged into the bound's noise spectrum
# Both the classic chain and the bound see the series through a Tukey taper over the outer
# 5 % at each end (outside the scored 5-95 % span). Without it the end samples of a
# second-differenced position (a blue noise, thousands of mGal per sample) leak into every
# frequency and, through the filter's response, into the span: measured on the 1 Hz line,
# the Butterworth's best error fell from 2.6 to 1.0 mGal and the Wiener bound's from 5.2
# to 0.42 mGal with the taper.
TAPER_ALPHA = 0.1


def gps_seconds_from_calendar(date, time):
    """GPST 'YYYY/MM/DD', 'HH:MM:SS.SSS' -> GPS seconds since 1980-01-06 (float)."""
    y, mo, d = (int(x) for x in date.split("/"))
    hh, mm, ss = time.split(":")
    days = (np.datetime64(f"{y:04d}-{mo:02d}-{d:02d}") - np.datetime64("1980-01-06")).astype(int)
    return days * 86400.0 + int(hh) * 3600.0 + int(mm) * 60.0 + float(ss)


def read_pos(path):
    """RTKLIB .pos -> dict of arrays: t (GPS seconds), lat, lon (deg), h (m), q, sdu."""
    names, rows = None, []
    with open(path) as fh:
        for line in fh:
            if line.startswith("%"):
                tok = line[1:].split()
                if tok and tok[0] == "GPST":
                    names = tok[1:]
                continue
            tok = line.split()
            if not tok:
                continue
            if "/" in tok[0]:
                t = gps_seconds_from_calendar(tok[0], tok[1])
            else:
                t = int(tok[0]) * GPS_WEEK_S + float(tok[1])
            rows.append([t] + [float(v) for v in tok[2:2 + len(names)]])
    a = np.array(rows)
    col = {n: i + 1 for i, n in enumerate(names)}
    return {"t": a[:, 0], "lat": a[:, col["latitude(deg)"]], "lon": a[:, col["longitude(deg)"]],
            "h": a[:, col["height(m)"]], "q": a[:, col["Q"]], "sdu": a[:, col["sdu(m)"]]}


def imu_time_origin(imu_path):
    """(GPS seconds of the IMU file's t = 0 of its base, sim_t0 in the IMU base)."""
    base, week, t0 = None, None, None
    with open(imu_path) as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            s = line[1:].strip()
            if s.startswith("time="):
                parts = s[5:].split()
                base = parts[0]
                for p in parts[1:]:
                    if p.startswith("week="):
                        week = int(p[5:])
            elif s.startswith("sim_t0="):
                t0 = float(s[7:].split()[0])
    offset = week * GPS_WEEK_S if base == "gps-week-seconds" else 0.0
    return offset, t0


def line_series(d):
    """Truth, IMU and GNSS of a simulated line in DIR d, on the simulation's time (s)."""
    imu_path = os.path.join(d, "imu.csv")
    offset, t0 = imu_time_origin(imu_path)
    imu = read_csv(imu_path)
    pos = read_pos(os.path.join(d, "gnss.pos"))
    tr = read_csv(os.path.join(d, "truth.csv"))
    t_imu = imu["t"] - t0
    t_fix = pos["t"] - offset - t0
    return tr, imu, t_imu, pos, t_fix


def direct_observation(imu, t_imu, pos, t_fix):
    """Classic direct observation of g3 (m/s^2) at the fix times, on a uniform grid
    (gaps filled linearly, as a naive chain does). Returns (t, y)."""
    r, lat_gc = gnss.geocentric(pos["lat"], pos["lon"], pos["h"])
    dt = float(np.median(np.diff(t_fix)))
    grid = np.arange(t_fix[0], t_fix[-1] + 0.5 * dt, dt)
    r_u = np.interp(grid, t_fix, r)
    lat_u = np.interp(grid, t_fix, lat_gc)
    win = max(5, int(round(SG_WINDOW_S / dt)) | 1)
    rdd = savgol_filter(r_u, win, 2, deriv=2, delta=dt)
    w1, w2, f3 = (np.interp(grid, t_imu, imu[c]) for c in ("w1", "w2", "f3"))
    g_up, _ = field.normal_up_north(r_u, lat_u)
    return grid, rdd - (w1 ** 2 + w2 ** 2) * r_u - g_up - f3


def lowpass(y, dt, cutoff):
    """The classic chain's zero-phase 4th-order Butterworth of the tapered series.

    Parameters
    ----------
    y : numpy.ndarray
        Direct observation on a uniform grid, m/s^2.
    dt : float
        Grid step, s.
    cutoff : float
        Cut-off period, s.

    Returns
    -------
    numpy.ndarray
        The filtered series, m/s^2. Second-order sections: a 4th-order filter at 1e-3 of
        Nyquist is ill-conditioned as (b, a).
    """
    sos = butter(4, 2.0 * dt / cutoff, output="sos")
    return sosfiltfilt(sos, y * tukey(y.size, TAPER_ALPHA), padlen=min(len(y) - 1, int(3 * cutoff / dt)))


def classic_chain(t, y, s, cutoffs=range(30, 910, 10)):
    """Best zero-phase Butterworth of y against the truth s (an oracle baseline).

    Parameters
    ----------
    t, y, s : numpy.ndarray
        Uniform time (s), direct observation and truth (m/s^2).
    cutoffs : iterable of float
        Cut-off periods tried, s.

    Returns
    -------
    tuple
        (RMS error over the 5-95 % span, m/s^2; the best cut-off, s).
    """
    dt = float(np.median(np.diff(t)))
    mask = score.span_mask(t)
    best = (np.inf, None)
    for c in cutoffs:
        r = score.rms(lowpass(y, dt, c) - s, mask)
        if r < best[0]:
            best = (r, c)
    return best


def clean_scenario(scn_path, out_path):
    """The same scenario without GNSS gaps, float intervals and jumps (for the bound)."""
    with open(scn_path) as fh:
        text = fh.read()
    with open(out_path, "w") as fh:
        fh.write(text + "\n[gnss]\ngaps =\n[solution]\nfloat =\njumps =\n")


def oracle_bound(gis, scn_path, work, seeds=BOUND_SEEDS, base_seed=None):
    """RMS (m/s^2) of the Wiener estimate with the seed-averaged noise spectrum."""
    clean = os.path.join(work, "clean.ini")
    clean_scenario(scn_path, clean)
    ys, s, t = [], None, None
    for k in range(seeds):
        d = os.path.join(work, f"bound{k}")
        cmd = [gis, "sim", clean, "-o", d]
        if base_seed is not None:
            cmd += ["--seed", str(base_seed + 1000 * (k + 1))]
        elif k > 0:
            cmd += ["--seed", str(7919 * k)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(r.stderr)
        tr, imu, t_imu, pos, t_fix = line_series(d)
        t, y = direct_observation(imu, t_imu, pos, t_fix)
        s = np.interp(t, tr["t"], tr["g3"])
        ys.append(y)
    n = s.size
    m = 2 * n
    taper = tukey(n, TAPER_ALPHA)
    pn = np.mean([np.abs(np.fft.rfft((y - s) * taper, m)) ** 2 for y in ys], axis=0)
    pn = score._smooth(pn, 9)
    ps = np.abs(np.fft.rfft(s * taper, m)) ** 2
    w = ps / (ps + pn + 1e-300)
    est = np.fft.irfft(w * np.fft.rfft(ys[0] * taper, m), m)[:n]
    return score.rms(est - s, score.span_mask(t))


def evaluate(gis, scn_path, work, config=None):
    """Simulate the scenario in work/line, run the default a posteriori path, the classic
    chain and the bound. Returns a dict of RMS values in mGal."""
    os.makedirs(work, exist_ok=True)
    d = os.path.join(work, "line")
    r = subprocess.run([gis, "sim", scn_path, "-o", d], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    est_path = os.path.join(d, "est.csv")
    cmd = [gis, "run", os.path.join(d, "imu.csv"), "--gnss", os.path.join(d, "gnss.pos"),
           "-o", est_path, "--smooth"] + (["--config", config] if config else [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    tr, imu, t_imu, pos, t_fix = line_series(d)
    est = read_csv(est_path)
    offset, t0 = imu_time_origin(os.path.join(d, "imu.csv"))
    te = est["t"] - t0
    g = np.interp(te, tr["t"], tr["g3"])
    mask = score.span_mask(te)
    out = {"rts": score.rms(est["g3_rts"] - g, mask) / score.MGAL,
           "causal": score.rms(est["g3"] - g, mask) / score.MGAL}
    t, y = direct_observation(imu, t_imu, pos, t_fix)
    c_rms, c_cut = classic_chain(t, y, np.interp(t, tr["t"], tr["g3"]))
    out["classic"] = c_rms / score.MGAL
    out["classic_cutoff_s"] = c_cut
    out["bound"] = oracle_bound(gis, scn_path, work) / score.MGAL
    out["tuned"] = next((ln.split("tuned: ")[1].split(" ")[0] for ln in open(est_path)
                         if ln.startswith("# tuned:")), "")
    return out


def figures(work, out_dir, dpi=72):
    """The two pictures of the README (make demo): true g3 against the final estimate, and
    the errors of the causal, final and classic estimates, for the line in work/line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d = os.path.join(work, "line")
    tr, imu, t_imu, pos, t_fix = line_series(d)
    est = read_csv(os.path.join(d, "est.csv"))
    _offset, t0 = imu_time_origin(os.path.join(d, "imu.csv"))
    te = est["t"] - t0
    g = np.interp(te, tr["t"], tr["g3"]) / score.MGAL
    t, y = direct_observation(imu, t_imu, pos, t_fix)
    s = np.interp(t, tr["t"], tr["g3"])
    _rms, cut = classic_chain(t, y, s)
    classic = lowpass(y, float(np.median(np.diff(t))), cut) / score.MGAL
    os.makedirs(out_dir, exist_ok=True)
    tm = te / 60.0
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(tm, g, lw=1.6, color="k", label="true g3")
    ax.plot(tm, est["g3_rts"] / score.MGAL, lw=1.0, label="final estimate (gis run --gnss --smooth)")
    ax.set(xlabel="time (min)", ylabel="g3 (mGal)", title="Realistic GNSS line (90 s gap, float interval): g3")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "demo_g3.png"), dpi=dpi)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(tm, est["g3"] / score.MGAL - g, lw=0.5, color="0.6", label="causal - true")
    ax.plot(t / 60.0, classic - s / score.MGAL, lw=0.8, label=f"classic chain ({cut} s, oracle) - true")
    ax.plot(tm, est["g3_rts"] / score.MGAL - g, lw=1.0, label="final - true")
    ax.fill_between(tm, -est["g3_rts_sigma"] / score.MGAL, est["g3_rts_sigma"] / score.MGAL,
                    color="C1", alpha=0.2, label="final ±1σ")
    ax.set(xlabel="time (min)", ylabel="error (mGal)", ylim=(-8, 8), title="Errors against the truth")
    ax.legend(ncol=2, fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "demo_errors.png"), dpi=dpi)
    plt.close(fig)
