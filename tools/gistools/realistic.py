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
import shutil
import subprocess

import boule
import numpy as np
import pymap3d
from scipy.signal import butter, savgol_filter, sosfiltfilt
from scipy.signal.windows import tukey

from gisref import field as normal_field
from gisref import gnss

from . import field, score
from gisref.csvio import read_csv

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
# s: the memory of the causal bound's FIR (the causal Wiener filter, docs/design.md §9):
# 25 minutes, beyond which the filter's taps have decayed on these lines
CAUSAL_MEMORY_S = 1500.0
# bins of the signal spectrum's moving average for the causal bound: the noise spectrum's
# width. The bound depends on it (real_1hz.ini: 4.11 mGal raw, 2.26 with 9 bins, 3.91 with
# 65, which smears the signal's lowest bins into the noise's band): docs/design.md §9
CAUSAL_SMOOTH_BINS = 9
NEES_SEED_BASE = 100  # seeds of the extra noise realisations: 101, 102, ...


def gps_seconds_from_calendar(date, time):
    """GPS seconds since 1980-01-06 00:00:00 GPST of an RTKLIB calendar time.

    Parameters
    ----------
    date : str
        'YYYY/MM/DD'.
    time : str
        'HH:MM:SS.SSS' (GPST).

    Returns
    -------
    float
        s.
    """
    y, mo, d = (int(x) for x in date.split("/"))
    hh, mm, ss = time.split(":")
    days = (np.datetime64(f"{y:04d}-{mo:02d}-{d:02d}") - np.datetime64("1980-01-06")).astype(int)
    return days * 86400.0 + int(hh) * 3600.0 + int(mm) * 60.0 + float(ss)


def read_pos(path):
    """An RTKLIB .pos solution (blank-separated, calendar or week/TOW times).

    Parameters
    ----------
    path : str
        The solution file as RTKLIB writes it.

    Returns
    -------
    dict of str to numpy.ndarray
        t (GPS seconds), lat and lon (deg, geodetic), h (m, ellipsoidal), q (quality), sdu (m).
    """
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
    """Where an IMU log's time base starts (docs/design.md §7a).

    Parameters
    ----------
    imu_path : str
        The log, with its '# time=' and '# sim_t0=' header comments.

    Returns
    -------
    (float, float)
        The GPS seconds of the base's t = 0, and the log's t of the simulation's t = 0.
    """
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


def line_series(d, imu_name="imu.csv"):
    """The truth, the IMU log and the GNSS solution of a simulated line, on the simulation's time.

    Parameters
    ----------
    d : str
        The line's directory (gis sim's output).
    imu_name : str
        The platform log in it: imu.csv, or imu_ref.csv (a strapdown line's sensors on a
        physical platform).

    Returns
    -------
    tr : dict
        truth.csv.
    imu : dict
        imu.csv.
    t_imu : numpy.ndarray
        s, the IMU epochs on the simulation's time.
    pos : dict
        gnss.pos (``read_pos``), or on a strapdown line gnss_imu.pos: the same fixes at the
        IMU, since a platform log carries no attitude to take the antenna's lever arm off.
    t_fix : numpy.ndarray
        s, the fixes on the simulation's time.
    """
    imu_path = os.path.join(d, imu_name)
    offset, t0 = imu_time_origin(imu_path)
    imu = read_csv(imu_path)
    at_imu = os.path.join(d, "gnss_imu.pos")
    pos = read_pos(at_imu if os.path.exists(at_imu) else os.path.join(d, "gnss.pos"))
    tr = read_csv(os.path.join(d, "truth.csv"))
    t_imu = imu["t"] - t0
    t_fix = pos["t"] - offset - t0
    return tr, imu, t_imu, pos, t_fix


def direct_observation(imu, t_imu, pos, t_fix, average_f3=False):
    """The classic direct observation of g3 at the fix times, on a uniform grid (gaps filled
    linearly, as a naive chain does): eq. 2 with the ideal platform,
    y = r̈ − (ω1² + ω2²) r − G_Up(r, φ) − F3 (docs/design.md §9), r̈ by a Savitzky–Golay
    derivative of the solution's heights.

    Parameters
    ----------
    imu : dict
        The IMU log.
    t_imu : numpy.ndarray
        s, its epochs on the simulation's time.
    pos : dict
        The solution (``read_pos``).
    t_fix : numpy.ndarray
        s, the fixes on the simulation's time.
    average_f3 : bool
        F3 as its mean over each grid interval rather than its value at the grid point: for an
        IMU whose white noise per sample is not negligible (a real IMU at 100 Hz), where a
        point sample would keep the noise of one sample instead of the interval's.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The grid's times (s) and y (m/s²).
    """
    r, lat_gc = gnss.geocentric(pos["lat"], pos["lon"], pos["h"])
    dt = float(np.median(np.diff(t_fix)))
    grid = np.arange(t_fix[0], t_fix[-1] + 0.5 * dt, dt)
    r_u = np.interp(grid, t_fix, r)
    lat_u = np.interp(grid, t_fix, lat_gc)
    win = max(5, int(round(SG_WINDOW_S / dt)) | 1)
    rdd = savgol_filter(r_u, win, 2, deriv=2, delta=dt)
    w1, w2, f3 = (np.interp(grid, t_imu, imu[c]) for c in ("w1", "w2", "f3"))
    if average_f3:
        # the running integral of F3 (trapezoid), differenced over [grid − dt/2, grid + dt/2]
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (imu["f3"][1:] + imu["f3"][:-1]) *
                                                     np.diff(t_imu))])
        lo = np.interp(grid - 0.5 * dt, t_imu, integral)
        hi = np.interp(grid + 0.5 * dt, t_imu, integral)
        inside = (grid - 0.5 * dt >= t_imu[0]) & (grid + 0.5 * dt <= t_imu[-1])
        f3 = np.where(inside, (hi - lo) / dt, f3)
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


def classic_chain(t, y, s, cutoffs=range(30, 910, 10), about_mean=False):
    """Best zero-phase Butterworth of y against the truth s (an oracle baseline).

    Parameters
    ----------
    t, y, s : numpy.ndarray
        Uniform time (s), direct observation and truth (m/s^2).
    cutoffs : iterable of float
        Cut-off periods tried, s.
    about_mean : bool
        Scored as the RMS about the error's mean (a line's constant offset, an
        accelerometer's bias, apart), as the estimates are.

    Returns
    -------
    tuple
        (RMS error over the 5-95 % span, m/s^2; the best cut-off, s).
    """
    dt = float(np.median(np.diff(t)))
    mask = score.span_mask(t)
    best = (np.inf, None)
    for c in cutoffs:
        r = score.rms(lowpass(y, dt, c) - s, mask, about_mean)
        if r < best[0]:
            best = (r, c)
    return best


def classic_observation(d, imu_name="imu.csv"):
    """The classic chain's direct observation of the line in d, as a classic processing forms
    it from a real IMU: F3 averaged over each fix interval (a point sample would keep one
    sample's white noise, 69 mGal at 10 µg/√Hz and 50 Hz), and the centripetal term's
    platform rates from the truth (a classic chain takes its Eötvös correction from the
    GNSS velocity, not from the gyros, whose white noise would enter as 2 ω δω r).

    Parameters
    ----------
    d : str
        The line's directory (gis sim's output).
    imu_name : str
        The platform log (line_series).

    Returns
    -------
    tr : dict
        truth.csv.
    t, y, s : numpy.ndarray
        The uniform grid (s), the observation and the truth's g3 on it (m/s²).
    """
    tr, imu, t_imu, pos, t_fix = line_series(d, imu_name)
    for c in ("w1", "w2"):
        imu[c] = np.interp(t_imu, tr["t"], tr[c])
    t, y = direct_observation(imu, t_imu, pos, t_fix, average_f3=True)
    return tr, t, y, np.interp(t, tr["t"], tr["g3"])


# What sets a neighbouring line apart from the line: its own sensor and GNSS noise
NEIGHBOUR_SEED_OFFSET = 1000


def scenario_seed(scn_path):
    """The noise seed a scenario states (its ``seed =`` line).

    Parameters
    ----------
    scn_path : str

    Returns
    -------
    int

    Raises
    ------
    ValueError
        For a scenario with no seed line, or more than one.
    """
    with open(scn_path) as fh:
        seeds = [int(v.split(";")[0]) for k, _, v in (ln.partition("=") for ln in fh.read().splitlines())
                 if k.strip() == "seed"]
    if len(seeds) != 1:
        raise ValueError(f"{scn_path}: {len(seeds)} seed = lines (one expected)")
    return seeds[0]


def neighbour_scenario(scn_path, out_path, spacing_m):
    """Write the line flown spacing_m to the side over the same field: every mass placed
    from the track (``mass = t_along, cross, depth, GM``) has its cross-track offset
    shifted by spacing_m, and the noise seed is another, so that the neighbour shares the
    field and nothing else (the previous line of a survey, whose configuration the next
    line may fly with).

    Parameters
    ----------
    scn_path, out_path : str
    spacing_m : float
        m, the line spacing.

    Raises
    ------
    ValueError
        For a scenario with masses fixed to the Earth (``mass_geo``), which a shift across
        the track does not move, or with no seed to change.
    """
    with open(scn_path) as fh:
        lines = fh.read().splitlines()
    out, seeded = [], False
    for ln in lines:
        key, _, value = ln.partition("=")
        key = key.strip()
        if key == "mass_geo":
            raise ValueError(f"{scn_path}: masses fixed to the Earth (mass_geo): no neighbour by a shift across the track")
        if key == "mass":
            v = [float(x) for x in value.split(";")[0].split(",")]
            v[1] += spacing_m
            ln = "mass = " + ", ".join(f"{x:.10g}" for x in v)
        elif key == "seed":
            ln = f"seed = {int(value.split(';')[0]) + NEIGHBOUR_SEED_OFFSET}"
            seeded = True
        out.append(ln)
    if not seeded:
        raise ValueError(f"{scn_path}: no seed = line to give the neighbour noise of its own")
    with open(out_path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def clean_scenario(scn_path, out_path):
    """Write the same scenario without its GNSS gaps, float intervals and jumps: the line whose
    oracle bound is the reference of the real one.

    Parameters
    ----------
    scn_path, out_path : str
    """
    with open(scn_path) as fh:
        text = fh.read()
    with open(out_path, "w") as fh:
        fh.write(text + "\n[gnss]\ngaps =\n[solution]\nfloat =\njumps =\n")


def steady_mask(t, memory_s):
    """The span over which a causal estimate is scored against the causal bound: the
    5–95 % span without its first memory_s after the line's start, where a stationary
    causal filter does not yet have its memory of the past (the filter's transient, which
    the bound, a time-invariant filter, would otherwise be charged with).

    Parameters
    ----------
    t : numpy.ndarray
        s, the epochs.
    memory_s : float

    Returns
    -------
    numpy.ndarray of bool
    """
    return score.span_mask(t) & (t - t[0] >= memory_s)


def oracle_bound(gis, scn_path, work, seeds=BOUND_SEEDS, seed=None, imu_name="imu.csv",
                 about_mean=False, memory_s=None):
    """The oracle Wiener bound of a realistic line (docs/design.md §9): the RMS of the zero-phase
    Wiener estimate of g3 from the direct observation formed from the solution's heights and
    the log's F3 (classic_observation: with the IMU's noise in it), the noise spectrum averaged
    over noise seeds of the clean line.

    Parameters
    ----------
    gis : str
    scn_path : str
    work : str
        Scratch directory.
    seeds : int
        Noise realisations averaged.
    seed : int, optional
        The line's noise seed (``gis sim --seed``; None: the scenario's own). The bound is
        that of the realisation flown with it: the first realisation of the clean line has
        this seed, the others seed + 7919 k.
    imu_name : str
        The platform log the direct observation takes F3 from (line_series).
    about_mean : bool
        Each realisation's constant offset (y − g3's mean: an accelerometer's turn-on bias)
        taken out of its observation before the spectra, and the RMS about the error's mean:
        a line's constant offset apart, as the strapdown study scores.
    memory_s : float, optional
        Also the causal bound: the causal Wiener filter from the same spectra
        (score.causal_wiener_response), an FIR of this memory in s, scored where it has its
        whole memory behind it (steady_mask).

    Returns
    -------
    float or tuple of float
        m/s²: the zero-phase bound over the 5–95 % span, or with memory_s that and the
        causal bound over the steady span.
    """
    clean = os.path.join(work, "clean.ini")
    clean_scenario(scn_path, clean)
    ys, s, t = [], None, None
    for k in range(seeds):
        d = os.path.join(work, f"bound{k}")
        cmd = [gis, "sim", clean, "-o", d]
        if seed is not None:
            cmd += ["--seed", str(seed + 7919 * k)]
        elif k > 0:
            cmd += ["--seed", str(7919 * k)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(r.stderr)
        _tr, t, y, s = classic_observation(d, imu_name)
        if about_mean:
            y = y - np.nanmean(y - s)  # the oracle knows each line's constant offset
        ys.append(y)
        for name in os.listdir(d):
            if name.startswith(("imu_body", "stream")):
                os.remove(os.path.join(d, name))  # not needed: keep the disk
    n = s.size
    m = 2 * n
    taper = tukey(n, TAPER_ALPHA)
    pn = np.mean([np.abs(np.fft.rfft((y - s) * taper, m)) ** 2 for y in ys], axis=0)
    pn = score._smooth(pn, 9)
    ps = np.abs(np.fft.rfft(s * taper, m)) ** 2
    w = ps / (ps + pn + 1e-300)
    y0 = np.fft.rfft(ys[0] * taper, m)
    mask = score.span_mask(t)

    def scored(resp, keep):
        return score.rms(np.fft.irfft(resp * y0, m)[:n] - s, keep, about_mean)
    if memory_s is None:
        return scored(w, mask)
    taps = min(n, max(1, int(round(memory_s / float(np.median(np.diff(t)))))))
    # the causal filter from a smoothed signal spectrum, as the noise's: the factorisation
    # needs a spectrum's shape, which one realisation's raw periodogram (its nulls and
    # peaks) does not give
    return scored(w, mask), scored(score.causal_wiener_response(score._smooth(ps, CAUSAL_SMOOTH_BINS),
                                                                pn, taps),
                                   steady_mask(t, memory_s))


def truth_disturbance(tr):
    """The truth's gravity disturbance at its own epochs, independently of the code that
    estimates it: the truth's geocentric position to geodetic by pymap3d, the normal
    gravity of the WGS84 ellipsoid there by boule, and the magnitude of the GM + J2 field
    (gisref.field) plus the centrifugal acceleration plus the truth's anomaly vector.

    .. math:: dg = \\lVert G_{J2} + a_c + g \\rVert - \\gamma_{WGS84}(\\varphi, h)

    Parameters
    ----------
    tr : dict
        gis-truth/1 columns: r (m), lat, lon (deg, geocentric), g1, g2, g3 (m/s^2).

    Returns
    -------
    dg : numpy.ndarray
        mGal, positive where gravity is stronger.
    dg_ref : numpy.ndarray
        mGal, the same without the anomaly (the two normal fields' difference).
    """
    lat, lon, r = np.radians(tr["lat"]), np.radians(tr["lon"]), tr["r"]
    x, y, z = r * np.cos(lat) * np.cos(lon), r * np.cos(lat) * np.sin(lon), r * np.sin(lat)
    lat_gd, lon_gd, h = pymap3d.ecef2geodetic(x, y, z, deg=True)
    g_up, g_north = normal_field.normal_up_north(r, lat)
    w2 = normal_field.OMEGA_EARTH ** 2
    g_up = g_up + w2 * r * np.cos(lat) ** 2
    g_north = g_north - w2 * r * np.cos(lat) * np.sin(lat)
    gamma = boule.WGS84.normal_gravity((lon_gd, lat_gd, h), si_units=True)
    total = np.sqrt(tr["g1"] ** 2 + (g_north + tr["g2"]) ** 2 + (g_up + tr["g3"]) ** 2)
    return 1e5 * (total - gamma), 1e5 * (np.hypot(g_up, g_north) - gamma)


def consistency(est, tr):
    """Mean normalised squared error (NEES) of the estimate's σ against the truth over the
    5-95 % span: 1 when σ says what the error is, below 1 when σ is pessimistic.

    Parameters
    ----------
    est : dict
        gis run --gnss --smooth output (g3, g3_sigma, g3_rts, g3_rts_sigma, dg_rts,
        dg_rts_sigma), row for row with tr.
    tr : dict
        The truth (gis-truth/1).

    Returns
    -------
    dict
        nees_g3, nees_rts, nees_dg (1) of the whole error with the whole σ, and nees_tied
        (1): dg_rts's error about its mean over the span with dg_rts_sigma_tied, σ given
        the line's offset (what a survey weighs by, docs/design.md §6).
    """
    dg, _ = truth_disturbance(tr)
    m = score.span_mask(tr["t"])

    def nees(err, sig):
        z = (err / sig)[m]
        z = z[np.isfinite(z)]
        return float(np.mean(z * z))
    err_dg = est["dg_rts"] - dg
    return {"nees_g3": nees(est["g3"] - tr["g3"], est["g3_sigma"]),
            "nees_rts": nees(est["g3_rts"] - tr["g3"], est["g3_rts_sigma"]),
            "nees_dg": nees(err_dg, est["dg_rts_sigma"]),
            "nees_tied": nees(err_dg - np.nanmean(err_dg[m]), est["dg_rts_sigma_tied"])}


def run_line(gis, scn_path, d, config=None, seed=None, extra=()):
    """gis sim and gis run --gnss --smooth on one scenario.

    Parameters
    ----------
    gis : str
    scn_path : str
    d : str
        The line's directory.
    config : str, optional
        A filter configuration for gis run.
    seed : int, optional
        The noise seed (gis sim --seed).
    extra : sequence of str
        More gis run options.

    Returns
    -------
    (dict, dict)
        The truth and the estimate.
    """
    cmd = [gis, "sim", scn_path, "-o", d] + (["--seed", str(seed)] if seed is not None else [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    est_path = os.path.join(d, "est.csv")
    cmd = [gis, "run", os.path.join(d, "imu.csv"), "--gnss", os.path.join(d, "gnss.pos"),
           "-o", est_path, "--smooth"] + (["--config", config] if config else []) + list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    tr, est = read_csv(os.path.join(d, "truth.csv")), read_csv(est_path)
    if est["t"].size != tr["t"].size:
        raise RuntimeError(f"{est_path}: {est['t'].size} rows for {tr['t'].size} truth epochs")
    return tr, est


def evaluate(gis, scn_path, work, config=None, seeds=1):
    """A realistic line scored: simulated in work/line, the default a posteriori path, the classic
    chain and the oracle bound; with seeds > 1 also seeds − 1 more noise realisations for the
    consistency of σ (NEES averaged over all of them).

    Parameters
    ----------
    gis : str
    scn_path : str
    work : str
    config : str, optional
        A filter configuration for gis run.
    seeds : int

    Returns
    -------
    dict
        RMS values about the mean in mGal (bound, bound_causal, causal_steady and
        causal_flight, the flight profile's as on board, over the steady span of
        causal_memory_s; rts, classic with classic_cutoff_s, causal: a line's
        constant offset, the vertical accelerometer's bias, is for the survey's ties), mean
        (g3_rts's mean error, mGal) and the NEES values nees_g3, nees_rts, nees_dg of the
        whole error (1 when σ is honest).
    """
    os.makedirs(work, exist_ok=True)
    d = os.path.join(work, "line")
    est_path = os.path.join(d, "est.csv")
    _tr, est = run_line(gis, scn_path, d, config)
    nees = [consistency(est, _tr)]
    for k in range(1, seeds):
        dk = os.path.join(work, f"seed{k}")
        tr_k, est_k = run_line(gis, scn_path, dk, config, seed=NEES_SEED_BASE + k)
        nees.append(consistency(est_k, tr_k))
        shutil.rmtree(dk)  # up to 100 MB a realisation: only its NEES is kept
    tr, t, y, s = classic_observation(d)
    _offset, t0 = imu_time_origin(os.path.join(d, "imu.csv"))
    te = est["t"] - t0
    g = np.interp(te, tr["t"], tr["g3"])
    mask = score.span_mask(te)

    def about_mean(err, keep):
        return score.rms(err, keep, about_mean=True) / score.MGAL
    out = {"rts": about_mean(est["g3_rts"] - g, mask), "causal": about_mean(est["g3"] - g, mask),
           "mean": float(np.nanmean((est["g3_rts"] - g)[mask])) / score.MGAL}
    c_rms, c_cut = classic_chain(t, y, s, about_mean=True)
    out["classic"] = c_rms / score.MGAL
    out["classic_cutoff_s"] = c_cut
    memory = min(CAUSAL_MEMORY_S, 0.5 * float(te[-1] - te[0]))  # a short line: half of it
    out["causal_steady"] = about_mean(est["g3"] - g, steady_mask(te, memory))
    out["causal_memory_s"] = memory
    # what is on board: the flight profile's causal filter on the same line, as flown
    flight = on_board(gis, d, "flight.csv")
    out["causal_flight"] = about_mean(flight["g3"] - np.interp(flight["t"] - t0, tr["t"], tr["g3"]),
                                      steady_mask(flight["t"] - t0, memory))
    bound, causal = oracle_bound(gis, scn_path, work, about_mean=True, memory_s=memory)
    out["bound"], out["bound_causal"] = bound / score.MGAL, causal / score.MGAL
    out["tuned"] = next((ln.split("tuned: ")[1].split(" ")[0] for ln in open(est_path)
                         if ln.startswith("# tuned:")), "")
    for key in nees[0]:
        out[key] = float(np.mean([n[key] for n in nees]))
    out["seeds"] = seeds
    return out


def likelihood_bank(estimates, window_s, gate_sigma=5.0):
    r"""A causal combination of several causal estimates of the same line, each run with
    its own anomaly model (a multiple-model bank): every epoch's g3 is the mean of the
    models' g3 weighted by the likelihood of each model's own innovations over the last
    window_s,

    .. math:: w_m(t) \propto \exp \sum_{t - W < t_k \le t}
              \left(-\tfrac12 \min(\nu_{mk}^2 / S_{mk}, \gamma^2) - \ln \sqrt{S_{mk}}\right)

    with ν, √S the radius update's innovation and its σ (``gis run``'s innovation and
    innovation_sigma columns) and γ the filter's gate: an innovation the gate rejects
    counts as one at the gate, so that a height jump or a float fix does not decide the
    weights. Only epochs up to t enter w(t): the result is as causal as the estimates.

    Parameters
    ----------
    estimates : list of dict
        ``gis run`` outputs of the same line, row for row (t, g3, innovation,
        innovation_sigma).
    window_s : float
        s, W.
    gate_sigma : float
        γ, in σ (the flight library's default gate).

    Returns
    -------
    numpy.ndarray
        m/s², the combined g3 at every row.
    """
    t = estimates[0]["t"]
    for e in estimates[1:]:
        if e["t"].size != t.size or not np.array_equal(e["t"], t):
            raise ValueError("likelihood_bank: the estimates are not of the same epochs")
    log_l = []
    for e in estimates:
        nu, s = e["innovation"], e["innovation_sigma"]
        used = np.isfinite(nu) & np.isfinite(s) & (s > 0.0)
        s_safe = np.where(used, s, 1.0)
        z2 = np.minimum((np.where(used, nu, 0.0) / s_safe) ** 2, gate_sigma ** 2)
        per_epoch = np.where(used, -0.5 * z2 - np.log(s_safe), 0.0)
        c = np.concatenate([[0.0], np.cumsum(per_epoch)])
        start = np.searchsorted(t, t - window_s, side="right")  # first epoch inside the window
        log_l.append(c[1:] - c[start])
    log_l = np.array(log_l)
    log_l -= log_l.max(axis=0)
    w = np.exp(log_l)
    w /= w.sum(axis=0)
    return (w * np.array([e["g3"] for e in estimates])).sum(axis=0)


def causal_reference(gis, scn_path, work, seed=None):
    """A line simulated in work/line with what its causal estimates are scored against:
    the truth, the causal bound and the steady span (``evaluate``'s scoring).

    Parameters
    ----------
    gis, scn_path, work : str
    seed : int, optional
        The noise seed of this realisation (``gis sim --seed``); None: the scenario's own.

    Returns
    -------
    dict
        d (the line's directory), tr (the truth), t0 (s, the IMU time of the truth's
        t = 0), memory_s (s, the causal bound's memory: the steady span starts after it)
        and bound (mGal, the causal bound).
    """
    d = os.path.join(work, "line")
    os.makedirs(d, exist_ok=True)
    tr, _est = run_line(gis, scn_path, d, seed=seed)
    _offset, t0 = imu_time_origin(os.path.join(d, "imu.csv"))
    memory = min(CAUSAL_MEMORY_S, 0.5 * float(tr["t"][-1] - tr["t"][0]))  # a short line: half of it
    _bound, causal = oracle_bound(gis, scn_path, work, seed=seed, about_mean=True, memory_s=memory)
    return {"d": d, "tr": tr, "t0": t0, "memory_s": memory, "bound": causal / score.MGAL}


def causal_score(ref, t, g3):
    """RMS about the mean of a causal g3 against the truth over the steady span, and its
    ratio to the causal bound.

    Parameters
    ----------
    ref : dict
        ``causal_reference``'s.
    t : numpy.ndarray
        s, the estimate's epochs (IMU time).
    g3 : numpy.ndarray
        m/s², the estimate.

    Returns
    -------
    (float, float)
        mGal, and the ratio.
    """
    te = t - ref["t0"]
    err = g3 - np.interp(te, ref["tr"]["t"], ref["tr"]["g3"])
    v = score.rms(err, steady_mask(te, ref["memory_s"]), about_mean=True) / score.MGAL
    return v, v / ref["bound"]


def pooled_ratio(errors, bounds):
    r"""A causal estimate's ratio to its bound over several noise realisations of a line: that
    of the RMS pooled over them,

    .. math:: \rho = \sqrt{\textstyle\sum_j e_j^2 \big/ \sum_j b_j^2}

    with e_j and b_j the estimate's and the bound's RMS on realisation j (each over the same
    span): what one realisation's ratio estimates, without its spread.

    Parameters
    ----------
    errors, bounds : sequence of float
        The RMS of the estimate and of the bound, realisation by realisation (any one unit).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For sequences of different lengths, none, or a bound not positive.
    """
    e, b = np.asarray(errors, float), np.asarray(bounds, float)
    if e.shape != b.shape or e.size == 0 or not np.all(b > 0.0):
        raise ValueError("pooled_ratio: one positive bound per realisation's error")
    return float(np.sqrt(np.sum(e * e) / np.sum(b * b)))


# The pooled ratio's interval: resamples of the realisations and their generator's seed
# (fixed, so that a study prints the same interval for the same realisations)
POOLED_DRAWS, POOLED_SEED = 4000, 1


def pooled_ratio_interval(errors, bounds, level=0.9):
    """The interval of the pooled ratio (``pooled_ratio``) over the draw of the
    realisations: the percentile bootstrap, POOLED_DRAWS resamples of the realisations with
    replacement (each keeps its error with its own bound), the central ``level`` of their
    pooled ratios.

    Parameters
    ----------
    errors, bounds : sequence of float
        As ``pooled_ratio``'s.
    level : float
        In (0, 1).

    Returns
    -------
    (float, float)
        The interval's ends.

    Raises
    ------
    ValueError
        As ``pooled_ratio``, and for a level outside (0, 1).
    """
    e, b = np.asarray(errors, float), np.asarray(bounds, float)
    pooled_ratio(e, b)  # the same refusals
    if not 0.0 < level < 1.0:
        raise ValueError(f"pooled_ratio_interval: level {level} is not in (0, 1)")
    pick = np.random.default_rng(POOLED_SEED).integers(0, e.size, (POOLED_DRAWS, e.size))
    ratios = np.sqrt(np.sum(e[pick] ** 2, axis=1) / np.sum(b[pick] ** 2, axis=1))
    tail = 50.0 * (1.0 - level)
    return float(np.percentile(ratios, tail)), float(np.percentile(ratios, 100.0 - tail))


def on_board(gis, d, out_name, lag_s=None, config=None):
    """gis run on the line in d as on board: no --smooth, the fixed-lag smoother at lag_s
    (None: the causal filter alone).

    Parameters
    ----------
    gis : str
    d : str
        The line's directory (imu.csv, gnss.pos).
    out_name : str
        The estimate's file name in d.
    lag_s : float, optional
        s; None: no --lag.
    config : str, optional
        A --config file (e.g. the previous line's ``gis run --config-out``); default: the
        flight profile.

    Returns
    -------
    dict
        The estimate's columns.
    """
    path = os.path.join(d, out_name)
    cmd = [gis, "run", os.path.join(d, "imu.csv"), "--gnss", os.path.join(d, "gnss.pos"),
           "-o", path] + (["--lag", f"{lag_s:g}"] if lag_s is not None else []) + \
        (["--config", config] if config else [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    return read_csv(path)


def lag_score(est, final, tr, t0, lag_s):
    r"""The fixed-lag estimate against the truth and against the final one, at the epochs
    whose estimate was given out at the full lag (the 5-95 % span).

    .. math:: \rho = \frac{\mathrm{RMS}(g_{3,lag} - g_3)}{\mathrm{RMS}(g_{3,rts} - g_3)}

    both about their mean (a line's constant offset, the vertical accelerometer's bias, apart).

    Parameters
    ----------
    est : dict
        gis run --lag output (g3_lag, g3_lag_age).
    final : dict
        gis run --smooth output (g3_rts) of the same line, row for row.
    tr : dict
        The truth.
    t0 : float
        s, the IMU time of the truth's t = 0.
    lag_s : float

    Returns
    -------
    (float, float)
        RMS about the mean of the lagged g3 (mGal) and its ratio to the final one's at the
        same epochs.
    """
    te = est["t"] - t0
    g = np.interp(te, tr["t"], tr["g3"])
    m = score.span_mask(te) & np.isfinite(est["g3_lag"]) & (est["g3_lag_age"] >= lag_s - 1e-6)
    lag = score.rms(est["g3_lag"] - g, m, about_mean=True) / score.MGAL
    return lag, lag / (score.rms(final["g3_rts"] - g, m, about_mean=True) / score.MGAL)


def figures(work, out_dir, dpi=72):
    """The two figures of README (make demo): true g3 against the final estimate, and the errors
    of the causal, final and classic estimates, each about its mean (the accelerometer's bias),
    for the line in work/line.

    Parameters
    ----------
    work : str
    out_dir : str
        Where demo_g3.png and demo_errors.png go.
    dpi : int
    """
    import matplotlib  # heavy (a backend, ~0.5 s): only the figures need it
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen
    d = os.path.join(work, "line")
    tr, t, y, s = classic_observation(d)
    est = read_csv(os.path.join(d, "est.csv"))
    _offset, t0 = imu_time_origin(os.path.join(d, "imu.csv"))
    te = est["t"] - t0
    g = np.interp(te, tr["t"], tr["g3"]) / score.MGAL
    _rms, cut = classic_chain(t, y, s, about_mean=True)
    classic = lowpass(y, float(np.median(np.diff(t))), cut) / score.MGAL
    os.makedirs(out_dir, exist_ok=True)
    tm = te / 60.0
    # every estimate carries the vertical accelerometer's bias as a constant offset, which a
    # line cannot tell from gravity and a survey's ties remove: drawn with it taken off
    mask = score.span_mask(te)
    final, causal = est["g3_rts"] / score.MGAL, est["g3"] / score.MGAL
    mean = float(np.nanmean((final - g)[mask]))
    c_mean = float(np.nanmean((classic - s / score.MGAL)[score.span_mask(t)]))
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(tm, g, lw=1.6, color="k", label="true g3")
    ax.plot(tm, final - mean, lw=1.0,
            label=f"final estimate (gis run --gnss --smooth), its offset ({mean:+.1f} mGal) taken off")
    ax.set(xlabel="time (min)", ylabel="g3 (mGal)", title="Realistic GNSS line (90 s gap, float interval): g3")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "demo_g3.png"), dpi=dpi)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(tm, causal - g - float(np.nanmean((causal - g)[mask])), lw=0.5, color="0.6",
            label="causal - true")
    ax.plot(t / 60.0, classic - s / score.MGAL - c_mean, lw=0.8,
            label=f"classic chain ({cut} s, oracle) - true")
    ax.plot(tm, final - g - mean, lw=1.0, label="final - true")
    ax.set(xlabel="time (min)", ylabel="error (mGal)", ylim=(-8, 8),
           title="Errors against the truth, each about its mean over the line")
    ax.legend(ncol=2, fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "demo_errors.png"), dpi=dpi)
    plt.close(fig)
