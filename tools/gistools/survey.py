"""gistools survey SURVEY.toml -o DIR [--drift] [--scheduler ADDRESS] [--workers N]

From a survey's lines to a levelled gravity map (docs/design.md §10):
1. every line through the default a posteriori path, `gis run IMU --gnss SOLUTION --smooth`,
   in parallel on the local cores, or on a Dask distributed cluster with --scheduler;
2. the crossovers of every pair of tracks, found in a local plane, with the estimates and
   their σ interpolated at each crossing;
3. levelling by weighted least squares, a bias per line (with --drift also a linear drift),
   the datum fixed by the tie values when the manifest gives any, else by zero mean;
4. a grid of the levelled data at flight altitude (verde's spline);
5. in DIR: lines.csv, crossovers.csv, grid.nc (CF), map.png, report.md.

The manifest (TOML, paths relative to it):

    [survey]
    name = "block A"
    truth = "truth.csv"        # optional: masses (lat, lon, depth, gm) to score against
    [[line]]
    name = "L01"
    imu = "L01/imu.csv"
    gnss = "L01/gnss.pos"
    [[tie]]                    # optional, any number
    lat = 55.01                # deg, geodetic
    lon = 0.30                 # deg
    h = 1000.0                 # m, ellipsoidal
    dg = 12.3                  # mGal, gravity disturbance there

Nothing is written to DIR unless every step succeeds: outputs go to a temporary folder
beside it, renamed at the end."""
import argparse
import dataclasses
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor, as_completed

import numpy as np
import pymap3d

from gisref.csvio import read_csv

from .survey_block import truth_dg

MIN_LINE_S = 300.0        # s: shorter than the smoother's convergence on the realistic lines
TIE_MAX_DIST_M = 1000.0   # a tie applies at the nearest line sample within this distance
TIE_MAX_DH_M = 50.0       # ... and this height difference
DECIMATE_S = 1.0          # s between the track points the crossovers are searched on
GRID_SPACING_M = 500.0
EDGE_MARGIN_M = 2000.0    # the block's interior: this far inside the tracks' hull box


class SurveyError(Exception):
    """A manifest or a line that cannot be processed; the message names the file or the line."""


# ---- manifest -------------------------------------------------------------------------

def load_manifest(path):
    """Read and check a survey's TOML manifest (docs/design.md §10): the lines (IMU log and GNSS
    solution, paths relative to the manifest), the ties and an optional truth.

    Parameters
    ----------
    path : str

    Returns
    -------
    dict
        name, lines (list of dict), ties (list of dict: lat, lon deg, h m, dg mGal), truth (path
        or None).

    Raises
    ------
    SurveyError
        On a missing file, bad TOML, or a line or tie without its keys.
    """
    try:
        with open(path, "rb") as fh:
            doc = tomllib.load(fh)
    except FileNotFoundError:
        raise SurveyError(f"{path}: no such manifest")
    except tomllib.TOMLDecodeError as e:
        raise SurveyError(f"{path}: {e}")
    base = os.path.dirname(os.path.abspath(path))
    lines = doc.get("line", [])
    if not lines:
        raise SurveyError(f"{path}: no [[line]] entries")
    seen = set()
    out = []
    for k, ln in enumerate(lines):
        name = ln.get("name")
        if not name:
            raise SurveyError(f"{path}: line {k + 1} has no name")
        if name in seen:
            raise SurveyError(f"{path}: two lines are named {name!r}")
        seen.add(name)
        entry = {"name": name}
        for key in ("imu", "gnss"):
            if key not in ln:
                raise SurveyError(f"{path}: line {name}: no '{key}' file given")
            p = os.path.join(base, ln[key])
            if not os.path.isfile(p):
                raise SurveyError(f"{path}: line {name}: {key} file {ln[key]} does not exist")
            entry[key] = p
        out.append(entry)
    ties = []
    for k, t in enumerate(doc.get("tie", [])):
        for key in ("lat", "lon", "h", "dg"):
            if key not in t or not isinstance(t[key], (int, float)) or not math.isfinite(t[key]):
                raise SurveyError(f"{path}: tie {k + 1} has no finite value for '{key}'")
        ties.append({k2: float(t[k2]) for k2 in ("lat", "lon", "h", "dg")})
    survey = doc.get("survey", {})
    truth = survey.get("truth")
    return {"name": survey.get("name", os.path.basename(base)), "lines": out, "ties": ties,
            "truth": os.path.join(base, truth) if truth else None}


# ---- step 1: the lines, in parallel ---------------------------------------------------

def process_line(gis, line, workdir):
    """gis run --gnss --smooth on one line; runs on a worker, so everything it needs is in its
    arguments.

    Parameters
    ----------
    gis : str
    line : dict
        A manifest line.
    workdir : str

    Returns
    -------
    (str, float)
        The estimate's path and the run's wall time (s).

    Raises
    ------
    SurveyError
        When gis run fails, with its message.
    """
    out = os.path.join(workdir, f"{line['name']}.est.csv")
    t0 = time.time()
    r = subprocess.run([gis, "run", line["imu"], "--gnss", line["gnss"], "--smooth", "-o", out],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SurveyError(f"line {line['name']}: gis run failed: {r.stderr.strip().splitlines()[-1:]}")
    return out, time.time() - t0


def run_lines(gis, lines, workdir, scheduler=None, workers=None, log=print):
    """Every line through gis run: local threads (each runs a gis process, so the cores are used)
    or a Dask distributed cluster; progress is logged per line as it completes.

    Parameters
    ----------
    gis : str
    lines : list of dict
    workdir : str
    scheduler : str or dask.distributed.Client, optional
    workers : int, optional
        Local threads (default: the cores).
    log : callable

    Returns
    -------
    dict
        Line name to ``process_line``'s result.
    """
    n = len(lines)
    results = {}
    if scheduler is not None:
        from dask.distributed import Client  # optional: only with a dask scheduler
        from dask.distributed import as_completed as dask_completed  # the same, for the cluster
        client = scheduler if not isinstance(scheduler, str) else Client(scheduler)
        futs = {client.submit(process_line, gis, ln, workdir, pure=False, key=f"line-{ln['name']}"): ln["name"]
                for ln in lines}
        for k, f in enumerate(dask_completed(futs), 1):
            results[futs[f]] = f.result()
            log(f"gistools survey: line {futs[f]} processed ({k}/{n}, {results[futs[f]][1]:.1f} s, on the cluster)")
        if isinstance(scheduler, str):
            client.close()
    else:
        with ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) as ex:
            futs = {ex.submit(process_line, gis, ln, workdir): ln["name"] for ln in lines}
            for k, f in enumerate(as_completed(futs), 1):
                results[futs[f]] = f.result()
                log(f"gistools survey: line {futs[f]} processed ({k}/{n}, {results[futs[f]][1]:.1f} s)")
    return results


def read_line(name, path):
    """The columns the survey uses of one line's estimate (pandas' C parser: a line of 40 000
    epochs reads in a fraction of a second).

    Parameters
    ----------
    name : str
    path : str

    Returns
    -------
    dict
        name, and t (s), lat_gd, lon (deg), h (m), dg_rts, dg_rts_sigma_tied (mGal) as arrays:
        the smoother's σ given f3, the line's constant offset apart, which the levelling's
        bias per line takes (a real IMU's accelerometer bias makes the whole σ tens of mGal,
        the same on every line).

    Raises
    ------
    SurveyError
        When a column is missing, or the line is shorter than the filter's convergence.
    """
    import pandas as pd  # heavy (~0.3 s): warmed up in a thread while the lines run
    need = ("t", "lat_gd", "lon", "h", "dg_rts", "dg_rts_sigma_tied")
    e = pd.read_csv(path, comment="#", skipinitialspace=True)
    for c in need:
        if c not in e.columns:
            raise SurveyError(f"line {name}: the estimate lacks column {c}")
    e = {c: e[c].to_numpy(dtype=float) for c in need}
    ok = np.isfinite(e["dg_rts"]) & np.isfinite(e["lat_gd"])
    d = {c: e[c][ok] for c in need}
    if d["t"].size < 2 or d["t"][-1] - d["t"][0] < MIN_LINE_S:
        span = d["t"][-1] - d["t"][0] if d["t"].size else 0.0
        raise SurveyError(f"line {name}: {span:.0f} s of estimate, shorter than the filter's convergence "
                          f"({MIN_LINE_S:.0f} s)")
    d["name"] = name
    return d


# ---- local plane ----------------------------------------------------------------------

class Plane:
    """East and north metres about a geodetic origin (pymap3d's ENU on the WGS84 ellipsoid).

    Parameters
    ----------
    lat0, lon0 : float
        deg, geodetic.
    h0 : float
        m, ellipsoidal.
    """

    def __init__(self, lat0, lon0, h0=0.0):
        self.o = (lat0, lon0, h0)

    def en(self, lat, lon, h=None):
        """Plane coordinates of geodetic points.

        Parameters
        ----------
        lat, lon : numpy.ndarray
            deg.
        h : numpy.ndarray, optional
            m, ellipsoidal (default 0).

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            East and north, m.
        """
        h = np.zeros_like(np.asarray(lat, dtype=float)) if h is None else h
        e, n, _ = pymap3d.geodetic2enu(lat, lon, h, *self.o)
        return np.asarray(e), np.asarray(n)

    def latlon(self, e, n, h):
        """Geodetic points of plane coordinates at height h.

        Parameters
        ----------
        e, n : numpy.ndarray
            m.
        h : float
            m, ellipsoidal.

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            Latitude and longitude, deg.
        """
        lat, lon, _ = pymap3d.enu2geodetic(e, n, np.zeros_like(e) + h - self.o[2], *self.o)
        return lat, lon


def _plane_xy(line, plane):
    """A line's east and north (m) in the plane: computed once (survey() stores them), or
    here for a line that lacks them."""
    if "e" not in line:
        line["e"], line["n"] = plane.en(line["lat_gd"], line["lon"])
    return line["e"], line["n"]


# ---- step 2: crossovers ---------------------------------------------------------------

def segment_crossings(pa, pb):
    """The crossings of two polylines.

    Parameters
    ----------
    pa : numpy.ndarray, shape (N, 2)
    pb : numpy.ndarray, shape (M, 2)

    Returns
    -------
    list of (int, float, int, float)
        (i, s, j, u): pa[i] + s (pa[i+1] − pa[i]) = pb[j] + u (pb[j+1] − pb[j]), 0 ≤ s, u < 1.
    """
    a0, a1 = pa[:-1], pa[1:]
    b0, b1 = pb[:-1], pb[1:]
    # bounding-box prefilter
    amin, amax = np.minimum(a0, a1), np.maximum(a0, a1)
    bmin, bmax = np.minimum(b0, b1), np.maximum(b0, b1)
    ov = ((amin[:, None, 0] <= bmax[None, :, 0]) & (bmin[None, :, 0] <= amax[:, None, 0]) &
          (amin[:, None, 1] <= bmax[None, :, 1]) & (bmin[None, :, 1] <= amax[:, None, 1]))
    out = []
    for i, j in zip(*np.nonzero(ov)):
        r = a1[i] - a0[i]
        q = b1[j] - b0[j]
        den = r[0] * q[1] - r[1] * q[0]
        if den == 0.0:
            continue
        w = b0[j] - a0[i]
        s = (w[0] * q[1] - w[1] * q[0]) / den
        u = (w[0] * r[1] - w[1] * r[0]) / den
        last_a, last_b = i == len(a0) - 1, j == len(b0) - 1
        if 0.0 <= s and (s < 1.0 or (last_a and s <= 1.0)) and 0.0 <= u and (u < 1.0 or (last_b and u <= 1.0)):
            out.append((int(i), float(s), int(j), float(u)))
    return out


def _decimated(line, plane):
    t = line["t"]
    step = max(1, int(round(DECIMATE_S / np.median(np.diff(t)))))
    idx = np.arange(0, t.size, step)
    if idx[-1] != t.size - 1:
        idx = np.append(idx, t.size - 1)
    e, n = _plane_xy(line, plane)
    e, n = e[idx], n[idx]
    return idx, np.column_stack([e, n])


def find_crossovers(lines, plane):
    """Every crossing of every pair of lines (docs/design.md §10), with each line's dg, σ and t
    there, linearly interpolated along each track.

    Parameters
    ----------
    lines : list of dict
        With e, n (m) in the plane.
    plane : Plane

    Returns
    -------
    list of dict
        a, b (line indices), e, n (m), and for each side x of a, b: dg_rts_x,
        dg_rts_sigma_tied_x (mGal), t_x (s), h_x (m).
    """
    tracks = [_decimated(ln, plane) for ln in lines]
    out = []
    for a in range(len(lines)):
        for b in range(a + 1, len(lines)):
            ia, pa = tracks[a]
            ib, pb = tracks[b]
            for i, s, j, u in segment_crossings(pa, pb):
                rec = {"a": a, "b": b, "e": pa[i, 0] + s * (pa[i + 1, 0] - pa[i, 0]),
                       "n": pa[i, 1] + s * (pa[i + 1, 1] - pa[i, 1])}
                for side, (ln, ix, k, f) in (("a", (lines[a], ia, i, s)), ("b", (lines[b], ib, j, u))):
                    k0, k1 = ix[k], ix[min(k + 1, ix.size - 1)]
                    for c in ("dg_rts", "dg_rts_sigma_tied", "t", "h"):
                        rec[f"{c}_{side}"] = (1 - f) * ln[c][k0] + f * ln[c][k1]
                out.append(rec)
    return out


# ---- step 3: levelling ----------------------------------------------------------------

def tilt_rows(lines, plane, t_mid):
    """The rows that keep a levelling with drifts from absorbing a tilted surface: crossovers of
    perpendicular lines cannot see a surface a e + b n + c e n added to the field and taken off
    the lines (docs/design.md §10).

    Parameters
    ----------
    lines : list of dict
    plane : Plane
    t_mid : numpy.ndarray
        s, each line's mid time.

    Returns
    -------
    numpy.ndarray
        The constraint rows over the unknowns of ``level``.
    """
    n = len(lines)
    en = [_plane_xy(ln, plane) for ln in lines]
    e0 = np.mean(np.concatenate([x[0] for x in en]))
    n0 = np.mean(np.concatenate([x[1] for x in en]))
    rows = np.zeros((3, 2 * n))
    for k, ln in enumerate(lines):
        e, nn = en[k][0] - e0, en[k][1] - n0
        tau = (ln["t"] - t_mid[k]) / 3600.0
        for r, x in enumerate((e, nn, e * nn)):
            rows[r, k] += np.sum(x)
            rows[r, n + k] += np.sum(tau * x)
    return rows


def level(n_lines, xo, ties=(), drift=False, t_mid=None, tilt=None):
    """The levelling (docs/design.md §10): weighted least squares for a bias per line (and with
    drift a linear drift per line, in mGal per hour about t_mid[line]). Each crossover says
    (dg_a − c_a) − (dg_b − c_b) = 0 with weight 1/(σ_a² + σ_b²), c_l = b_l + d_l (t − t_mid_l);
    each tie says dg_line − c_line = value. Without ties the datum is Σ b_l = 0; with drift the
    rows of ``tilt_rows`` fix the planar trend that crossovers cannot see.

    Parameters
    ----------
    n_lines : int
    xo : list of dict
        ``find_crossovers``.
    ties : list of dict
        line, t (s), dg_line, sigma, dg (mGal).
    drift : bool
    t_mid : numpy.ndarray, optional
        s, each line's mid time.
    tilt : numpy.ndarray, optional
        ``tilt_rows``, with drift.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, str)
        Bias (mGal) and drift (mGal/h) per line, and the datum in words.
    """
    m = 2 * n_lines if drift else n_lines
    rows, rhs, w = [], [], []
    t_mid = np.zeros(n_lines) if t_mid is None else np.asarray(t_mid)

    def row(line, t, sign):
        r = np.zeros(m)
        r[line] = sign
        if drift:
            r[n_lines + line] = sign * (t - t_mid[line]) / 3600.0
        return r
    for x in xo:
        rows.append(row(x["a"], x["t_a"], 1.0) - row(x["b"], x["t_b"], 1.0))
        rhs.append(x["dg_rts_a"] - x["dg_rts_b"])
        w.append(1.0 / (x["dg_rts_sigma_tied_a"] ** 2 + x["dg_rts_sigma_tied_b"] ** 2))
    for tie in ties:
        rows.append(row(tie["line"], tie["t"], 1.0))
        rhs.append(tie["dg_line"] - tie["dg"])
        w.append(1.0 / max(tie["sigma"] ** 2, 1e-6))
    sw = np.sqrt(np.array(w))
    a = np.array(rows).reshape(-1, m) * sw[:, None]
    y = np.array(rhs) * sw
    constraints = []
    if not ties:
        c = np.zeros(m)
        c[:n_lines] = 1.0
        constraints.append(c)
    if drift:
        if tilt is None:
            raise ValueError("level with drift needs the tilt rows (tilt_rows)")
        constraints += list(tilt)
    datum = "tie values" if ties else "zero mean of the line biases"
    if drift:
        datum += "; no trend in e, n or e·n in the corrections (crossovers cannot see one)"
    # the constraints exactly (the KKT system of least squares under C x = 0), columns
    # scaled to unit norm for conditioning
    scale = np.linalg.norm(a, axis=0)
    scale[scale == 0.0] = 1.0
    a = a / scale
    if constraints:
        c = np.array(constraints) / scale
        c = c / np.linalg.norm(c, axis=1, keepdims=True)
        k = c.shape[0]
        kkt = np.block([[a.T @ a, c.T], [c, np.zeros((k, k))]])
        sol = np.linalg.lstsq(kkt, np.concatenate([a.T @ y, np.zeros(k)]), rcond=None)[0][:m]
    else:
        sol = np.linalg.lstsq(a, y, rcond=None)[0]
    sol = sol / scale
    return sol[:n_lines], (sol[n_lines:] if drift else np.zeros(n_lines)), datum


def correction(bias, drift, line, t, t_mid):
    """The levelling correction of a line at times t: bias + drift (t − t_mid) / 3600.

    Parameters
    ----------
    bias, drift : numpy.ndarray
        mGal and mGal/h per line.
    line : int
    t : float or numpy.ndarray
        s.
    t_mid : numpy.ndarray
        s, each line's mid time.

    Returns
    -------
    float or numpy.ndarray
        mGal.
    """
    return bias[line] + drift[line] * (t - t_mid[line]) / 3600.0


# ---- step 4: grid ---------------------------------------------------------------------

def grid_levelled(lines, plane, height):
    """The map: verde's bi-harmonic spline (damped) on 500 m block medians of the levelled data,
    predicted on a regular latitude/longitude grid over the tracks; nodes away from the data
    are NaN.

    Parameters
    ----------
    lines : list of dict
    plane : Plane
    height : float
        m, the grid's height.

    Returns
    -------
    (lats, lons, dg, h, (e, n))
        The node latitudes and longitudes (deg), dg (mGal) and h (m) per node, and the nodes'
        plane coordinates (m).
    """
    import verde as vd  # heavy (~1 s, scikit-learn): warmed up in a thread while the lines run
    en = [_plane_xy(ln, plane) for ln in lines]
    e = np.concatenate([x[0] for x in en])
    n = np.concatenate([x[1] for x in en])
    v = np.concatenate([ln["dg_levelled"] for ln in lines])
    reducer = vd.BlockReduce(np.median, spacing=GRID_SPACING_M)
    (be, bn), bv = reducer.filter((e, n), v)
    spline = vd.Spline(damping=1e-6)
    spline.fit((be, bn), bv)
    lat_all = np.concatenate([ln["lat_gd"] for ln in lines])
    lon_all = np.concatenate([ln["lon"] for ln in lines])
    dlat = math.degrees(GRID_SPACING_M / 6.371e6)
    dlon = dlat / math.cos(math.radians(np.mean(lat_all)))
    lats = np.arange(lat_all.min(), lat_all.max() + dlat / 2, dlat)
    lons = np.arange(lon_all.min(), lon_all.max() + dlon / 2, dlon)
    glon, glat = np.meshgrid(lons, lats)
    ge, gn = plane.en(glat, glon)
    g = spline.predict((ge, gn))
    # outside the data: not a value
    from scipy.spatial import cKDTree  # heavy: warmed up in a thread while the lines run
    tree = cKDTree(np.column_stack([e, n]))
    dist, near = tree.query(np.column_stack([ge.ravel(), gn.ravel()]))
    g = np.where(dist.reshape(g.shape) <= 1.5 * 2000.0, g, np.nan)
    # the lines fly one geocentric radius, so the ellipsoidal height varies over the block:
    # each node takes the height of the nearest data point
    h_all = np.concatenate([ln["h"] for ln in lines])
    gh = h_all[near].reshape(g.shape)
    return lats, lons, g, gh, (ge, gn)


def truth_on(lat_gd, lon, h, truth_path, hosttools):
    """The truth's gravity disturbance at geodetic points: the masses by harmonica plus dg_ref.

    Parameters
    ----------
    lat_gd, lon : numpy.ndarray
        deg.
    h : numpy.ndarray
        m, ellipsoidal.
    truth_path : str
        The block's masses (CSV).
    hosttools : str
        The host library (geodesy).

    Returns
    -------
    numpy.ndarray
        mGal.
    """
    t = read_csv(truth_path)
    masses = np.column_stack([t["lat"], t["lon"], t["depth"], t["gm"]])
    x, y, z = pymap3d.geodetic2ecef(np.asarray(lat_gd, float), np.asarray(lon, float), np.asarray(h, float))
    r = np.sqrt(x * x + y * y + z * z)
    return truth_dg(masses, np.degrees(np.arcsin(z / r)), np.asarray(lon, float), r, lat_gd, h, hosttools)


def interior_mask(lines, plane, ge, gn):
    """The block's interior: the bounding box of the parallel lines (those within 20° of the most
    common direction; the ties extend beyond them), EDGE_MARGIN_M inside.

    Parameters
    ----------
    lines : list of dict
    plane : Plane
    ge, gn : numpy.ndarray
        m, the grid nodes in the plane.

    Returns
    -------
    numpy.ndarray of bool
    """
    dirs = []
    boxes = []
    for ln in lines:
        e, n = _plane_xy(ln, plane)
        dirs.append(math.degrees(math.atan2(e[-1] - e[0], n[-1] - n[0])) % 180.0)
        boxes.append((e.min(), e.max(), n.min(), n.max()))
    dirs = np.array(dirs)
    main_dir = max(dirs, key=lambda d: np.sum(np.abs((dirs - d + 90.0) % 180.0 - 90.0) < 20.0))
    main = np.abs((dirs - main_dir + 90.0) % 180.0 - 90.0) < 20.0
    b = np.array(boxes)[main]
    return ((ge > b[:, 0].min() + EDGE_MARGIN_M) & (ge < b[:, 1].max() - EDGE_MARGIN_M) &
            (gn > b[:, 2].min() + EDGE_MARGIN_M) & (gn < b[:, 3].max() - EDGE_MARGIN_M))


# ---- outputs --------------------------------------------------------------------------

@dataclasses.dataclass
class LevelledSurvey:
    """A levelled survey, what its outputs are written from.

    Attributes
    ----------
    name : str
        The survey's name (manifest).
    lines : list of dict
        Every line's columns (``read_line``) with dg_levelled (mGal).
    crossovers : list of dict
        ``find_crossovers``, with diff_before and diff_after (mGal).
    bias, drift : numpy.ndarray
        mGal and mGal/h per line, the levelling's corrections.
    datum : str
        What the levelling was tied to.
    before, after : float
        mGal, the crossover RMS before and after levelling.
    grid : tuple of numpy.ndarray
        Latitudes and longitudes of the nodes (deg), dg (mGal) and the height h (m) there.
    height : float
        m, the median ellipsoidal height of the data.
    truth_err : dict or None
        line_rms and map_rms (mGal) against the truth, when there is one.
    timing : dict
        s: lines, sum (of the line times) and total.
    ties_used : int
    """
    name: str
    lines: list
    crossovers: list
    bias: np.ndarray
    drift: np.ndarray
    datum: str
    before: float
    after: float
    grid: tuple
    height: float
    truth_err: dict
    timing: dict
    ties_used: int


def _write_lines_csv(tmp, lines):
    import pandas as pd  # heavy (~0.3 s): warmed up in a thread while the lines run
    with open(os.path.join(tmp, "lines.csv"), "w") as fh:
        fh.write("# gistools survey: every line's smoothed estimate and its levelled value\n"
                 "# line; t s (the IMU file's); lat, lon deg (geodetic WGS84); h m (ellipsoidal);\n"
                 "# dg, dg_levelled, dg_sigma mGal (gravity disturbance, levelled = minus the line's\n"
                 "# levelling correction; sigma of the smoother given f3, the line's offset apart)\n")
        frame = pd.concat([pd.DataFrame({
            "line": ln["name"], "t": ln["t"], "lat": np.round(ln["lat_gd"], 9), "lon": np.round(ln["lon"], 9),
            "h": np.round(ln["h"], 3), "dg": np.round(ln["dg_rts"], 5), "dg_levelled": np.round(ln["dg_levelled"], 5),
            "dg_sigma": np.round(ln["dg_rts_sigma_tied"], 5)}) for ln in lines])
        frame.to_csv(fh, index=False, lineterminator="\n")


def _write_crossovers_csv(tmp, lines, xo):
    with open(os.path.join(tmp, "crossovers.csv"), "w") as fh:
        fh.write("# gistools survey: crossovers of the tracks; lat, lon deg (geodetic);\n"
                 "# diff = dg of line_a minus dg of line_b there, before and after levelling (mGal)\n"
                 "line_a,line_b,lat,lon,diff_before,diff_after\n")
        for x in xo:
            fh.write(f"{lines[x['a']]['name']},{lines[x['b']]['name']},{x['lat']:.9f},{x['lon']:.9f},"
                     f"{x['diff_before']:.5f},{x['diff_after']:.5f}\n")


def _write_grid_nc(tmp, name, grid, height, datum):
    lats, lons, g, gh = grid
    import xarray as xr  # heavy (~0.5 s): warmed up in a thread while the lines run
    ds = xr.Dataset(
        {"dg": (("latitude", "longitude"), g.astype("float64"),
                {"units": "mGal", "long_name": "gravity disturbance, levelled, at flight altitude"}),
         "h": (("latitude", "longitude"), gh.astype("float64"),
               {"units": "m", "long_name": "ellipsoidal height of the flight surface at the node"})},
        coords={"latitude": ("latitude", lats, {"units": "degrees_north", "long_name": "geodetic latitude",
                                                "standard_name": "latitude"}),
                "longitude": ("longitude", lons, {"units": "degrees_east", "long_name": "longitude",
                                                  "standard_name": "longitude"})},
        attrs={"Conventions": "CF-1.8", "title": f"gravity disturbance of survey {name}",
               "height_m": float(height),
               "height_note": "median ellipsoidal height of the data; variable h gives it per node",
               "source": "gistools survey (verde spline of levelled lines)",
               "datum": datum})
    ds.to_netcdf(os.path.join(tmp, "grid.nc"))


def _write_report_md(tmp, r):
    name, lines, xo, datum, ties_used = r.name, r.lines, r.crossovers, r.datum, r.ties_used
    before, after, bias, drift_v = r.before, r.after, r.bias, r.drift
    lats, lons = r.grid[0], r.grid[1]
    height, truth_err, timing = r.height, r.truth_err, r.timing
    lines_md = [f"# Survey {name}", "",
                f"{len(lines)} lines, {len(xo)} crossovers; datum: {datum}"
                + (f" ({ties_used} ties)" if ties_used else "") + ".", "",
                "| | crossover RMS (mGal) |", "|---|---|",
                f"| before levelling | {before:.3f} |", f"| after levelling | {after:.3f} |", "",
                "| line | bias (mGal) | drift (mGal/h) | crossings |", "|---|---|---|---|"]
    for k, ln in enumerate(lines):
        nx = sum(1 for x in xo if k in (x["a"], x["b"]))
        lines_md.append(f"| {ln['name']} | {bias[k]:+.3f} | {drift_v[k]:+.3f} | {nx} |")
    lines_md += ["", f"Grid: {lats.size} × {lons.size} nodes at {GRID_SPACING_M:.0f} m, height {height:.0f} m "
                 "(ellipsoidal), verde spline of 500 m block medians.", ""]
    if truth_err is not None:
        lines_md += ["Against the truth (the survey's masses):", "",
                     f"- along-line RMS error of the levelled data: {truth_err['line_rms']:.3f} mGal "
                     f"(mean {truth_err['line_mean']:+.3f}, about it {truth_err['line_rms_about_mean']:.3f})",
                     f"- map RMS error over the interior: {truth_err['map_rms']:.3f} mGal "
                     f"(mean {truth_err['map_mean']:+.3f}, about it {truth_err['map_rms_about_mean']:.3f})",
                     "- the mean is the datum's offset: the error of the base values' points in the "
                     "levelled lines", ""]
    lines_md += [f"Processing: {timing['lines']:.1f} s for the lines (sum of line times {timing['sum']:.1f} s), "
                 f"{timing['total']:.1f} s to the levelled grid (this report, grid.nc and the map after that)."]
    with open(os.path.join(tmp, "report.md"), "w") as fh:
        fh.write("\n".join(lines_md) + "\n")



def write_outputs(tmp, r):
    """Write lines.csv, crossovers.csv, grid.nc (CF-1.8) and report.md of a levelled survey.

    Parameters
    ----------
    tmp : str
        The output directory (a temporary that survey renames into place).
    r : LevelledSurvey
    """
    _write_lines_csv(tmp, r.lines)
    _write_crossovers_csv(tmp, r.lines, r.crossovers)
    _write_grid_nc(tmp, r.name, r.grid, r.height, r.datum)
    _write_report_md(tmp, r)


def plot_map(tmp, lines, xo, grid, err_grid):
    """map.png: the levelled map with the tracks and crossovers, and its error against the truth
    when there is one.

    Parameters
    ----------
    tmp : str
    lines, xo : list of dict
    grid : tuple
        Latitudes, longitudes (deg) and dg (mGal).
    err_grid : numpy.ndarray or None
        mGal.
    """
    import matplotlib  # heavy (a backend, ~0.5 s): only the figures need it
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen
    lats, lons, g = grid
    n = 2 if err_grid is not None else 1
    fig, axes = plt.subplots(1, n, figsize=(7 * n, 7), squeeze=False)
    ax = axes[0, 0]
    im = ax.pcolormesh(lons, lats, g, shading="auto", cmap="RdBu_r")
    fig.colorbar(im, ax=ax, label="dg, levelled (mGal)")
    for ln in lines:
        ax.plot(ln["lon"], ln["lat_gd"], "k-", lw=0.4)
    if xo:
        d = np.array([x["diff_after"] for x in xo])
        sc = ax.scatter([x["lon"] for x in xo], [x["lat"] for x in xo], c=d, cmap="PiYG", s=18,
                        vmin=-np.max(np.abs(d)), vmax=np.max(np.abs(d)), edgecolors="k", linewidths=0.3)
        fig.colorbar(sc, ax=ax, label="crossover residual after levelling (mGal)")
    ax.set_xlabel("longitude (deg)")
    ax.set_ylabel("geodetic latitude (deg)")
    ax.set_title("levelled gravity disturbance at flight altitude")
    if err_grid is not None:
        ax = axes[0, 1]
        v = np.nanmax(np.abs(err_grid))
        im = ax.pcolormesh(lons, lats, err_grid, shading="auto", cmap="RdBu_r", vmin=-v, vmax=v)
        fig.colorbar(im, ax=ax, label="map minus truth (mGal)")
        ax.set_title("error against the truth")
        ax.set_xlabel("longitude (deg)")
    fig.tight_layout()
    fig.savefig(os.path.join(tmp, "map.png"), dpi=110)
    plt.close(fig)


def _import_later_steps():
    """The heavy libraries of the steps after the lines, imported here in a thread while
    the lines run (other processes), so that those steps do not wait for them."""
    import matplotlib  # noqa: F401
    import pandas  # noqa: F401
    import pymap3d  # noqa: F401
    import scipy.spatial  # noqa: F401
    import verde  # noqa: F401
    import xarray  # noqa: F401
    try:
        import harmonica  # noqa: F401
    except ImportError:  # only the scoring against a truth needs it
        pass


def _rms(v):
    v = np.asarray(v)
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v * v))) if v.size else float("nan")


def _match_ties(man_ties, lines, plane):
    """Each tie of the manifest on its nearest line sample: the rows the levelling holds
    to the ties' values (refused beyond TIE_MAX_DIST_M and TIE_MAX_DH_M)."""
    ties = []
    for k, tie in enumerate(man_ties):
        te, tn = plane.en(np.array([tie["lat"]]), np.array([tie["lon"]]))
        best = None
        for li, ln in enumerate(lines):
            d = np.hypot(ln["e"] - te[0], ln["n"] - tn[0])
            j = int(np.argmin(d))
            if best is None or d[j] < best[0]:
                best = (d[j], li, j)
        dist, li, j = best
        dh = abs(lines[li]["h"][j] - tie["h"])
        if dist > TIE_MAX_DIST_M or dh > TIE_MAX_DH_M:
            raise SurveyError(f"tie {k + 1} ({tie['lat']}, {tie['lon']}): the nearest line sample "
                              f"(line {lines[li]['name']}) is {dist:.0f} m away and {dh:.0f} m in height; "
                              f"at most {TIE_MAX_DIST_M:.0f} m and {TIE_MAX_DH_M:.0f} m")
        ties.append({"line": li, "t": lines[li]["t"][j], "dg_line": lines[li]["dg_rts"][j],
                     "sigma": lines[li]["dg_rts_sigma_tied"][j], "dg": tie["dg"]})
    return ties


def _apply_levelling(lines, xo, plane, bias, drift_v, t_mid):
    """The levelled dg of every line and each crossover's differences before and after."""
    for k, ln in enumerate(lines):
        ln["dg_levelled"] = ln["dg_rts"] - correction(bias, drift_v, k, ln["t"], t_mid)
    for x in xo:
        x["lat"], x["lon"] = plane.latlon(np.array([x["e"]]), np.array([x["n"]]), 0.0)
        x["lat"], x["lon"] = float(x["lat"][0]), float(x["lon"][0])
        x["diff_before"] = x["dg_rts_a"] - x["dg_rts_b"]
        x["diff_after"] = ((x["dg_rts_a"] - correction(bias, drift_v, x["a"], x["t_a"], t_mid))
                           - (x["dg_rts_b"] - correction(bias, drift_v, x["b"], x["t_b"], t_mid)))


def _truth_errors(man, hosttools, lines, plane, grid, log):
    """The levelled lines and the map against the block's truth (mGal RMS), and the map's
    error grid; (None, None) without a truth."""
    lats, lons, g, gh, (ge, gn) = grid
    if not (man["truth"] and hosttools):
        return None, None
    line_err = []
    for ln in lines:
        pick = np.arange(0, ln["t"].size, max(1, ln["t"].size // 400))
        tv = truth_on(ln["lat_gd"][pick], ln["lon"][pick], ln["h"][pick], man["truth"], hosttools)
        line_err.append(ln["dg_levelled"][pick] - tv)
    glon, glat = np.meshgrid(lons, lats)
    err_grid = g - truth_on(glat, glon, gh, man["truth"], hosttools)
    inner = interior_mask(lines, plane, ge, gn)
    line_all, map_all = np.concatenate(line_err), err_grid[inner]
    # the mean of the error is the datum's offset (the base ties' own error), one constant
    # for the block; the RMS about it is the error of the map's shape
    truth_err = {"line_rms": _rms(line_all), "map_rms": _rms(map_all),
                 "line_mean": float(np.nanmean(line_all)), "map_mean": float(np.nanmean(map_all)),
                 "line_rms_about_mean": _rms(line_all - np.nanmean(line_all)),
                 "map_rms_about_mean": _rms(map_all - np.nanmean(map_all))}
    log(f"gistools survey: against the truth, along-line {truth_err['line_rms']:.3f} mGal, "
        f"map interior {truth_err['map_rms']:.3f} mGal (datum offset {truth_err['map_mean']:+.3f})")
    return truth_err, err_grid


def _run_and_read(gis, man, work, scheduler, workers, log):
    """Every line through gis run, with the later steps' libraries warming up meanwhile;
    the lines read back, and (results, seconds)."""
    t0 = time.time()
    # the libraries of the later steps load while the lines run (the lines are other
    # processes): seconds the command would otherwise wait for after them
    warm = threading.Thread(target=_import_later_steps, daemon=True)
    warm.start()
    res = run_lines(os.path.abspath(gis), man["lines"], work, scheduler, workers, log)
    warm.join()
    t_lines = time.time() - t0
    return [read_line(ln["name"], res[ln["name"]][0]) for ln in man["lines"]], res, t_lines


def survey(manifest_path, out_dir, gis="build/gis", drift=False, scheduler=None, workers=None,
           hosttools=None, log=print):
    """A survey from its manifest: every line through gis run, the crossovers, the
    levelling to the ties, the grid, the outputs in out_dir (written whole or not at all).

    Parameters
    ----------
    manifest_path : str
        The survey's TOML manifest (lines, ties, optional truth).
    out_dir : str
        Where report.md, lines.csv, crossovers.csv, grid.nc and map.png go.
    gis : str
        The gis program.
    drift : bool
        Level with a drift per line beside the bias.
    scheduler, workers
        A Dask scheduler (address or client) or None for local threads, and their count.
    hosttools : str or None
        The host library for the truth's normal fields (None: no truth scores).
    log : callable
        Where progress lines go.

    Returns
    -------
    dict
        Crossover RMS before and after (mGal), the levelling's bias, drift and datum, the
        truth errors (or None), the timings (s) and the number of crossovers.
    """
    t_start = time.time()
    man = load_manifest(manifest_path)
    out_dir = os.path.abspath(out_dir)
    parent = os.path.dirname(out_dir)
    os.makedirs(parent, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=os.path.basename(out_dir) + ".tmp.", dir=parent)
    try:
        work = os.path.join(tmp, "lines")
        os.makedirs(work)
        lines, res, t_lines = _run_and_read(gis, man, work, scheduler, workers, log)
        lat0 = float(np.mean([np.mean(ln["lat_gd"]) for ln in lines]))
        lon0 = float(np.mean([np.mean(ln["lon"]) for ln in lines]))
        height = float(np.median(np.concatenate([ln["h"] for ln in lines])))
        plane = Plane(lat0, lon0)
        for ln in lines:
            _plane_xy(ln, plane)
        xo = find_crossovers(lines, plane)
        crossed = {k for x in xo for k in (x["a"], x["b"])}
        for k, ln in enumerate(lines):
            if k not in crossed:
                raise SurveyError(f"line {ln['name']}: crosses no other line, so it cannot be levelled")
        t_mid = np.array([0.5 * (ln["t"][0] + ln["t"][-1]) for ln in lines])
        ties = _match_ties(man["ties"], lines, plane)
        bias, drift_v, datum = level(len(lines), xo, ties, drift, t_mid,
                                     tilt_rows(lines, plane, t_mid) if drift else None)
        _apply_levelling(lines, xo, plane, bias, drift_v, t_mid)
        before = _rms([x["diff_before"] for x in xo])
        after = _rms([x["diff_after"] for x in xo])
        log(f"gistools survey: {len(xo)} crossovers, RMS {before:.3f} -> {after:.3f} mGal; datum: {datum}")
        grid = grid_levelled(lines, plane, height)
        lats, lons, g, gh, _ = grid
        truth_err, err_grid = _truth_errors(man, hosttools, lines, plane, grid, log)
        timing = {"lines": t_lines, "sum": sum(v[1] for v in res.values()), "total": time.time() - t_start}
        write_outputs(tmp, LevelledSurvey(man["name"], lines, xo, bias, drift_v, datum, before, after,
                                          (lats, lons, g, gh), height, truth_err, timing, len(ties)))
        plot_map(tmp, lines, xo, (lats, lons, g), err_grid)
        shutil.rmtree(work)
        if os.path.isdir(out_dir):
            shutil.rmtree(out_dir)
        os.rename(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return {"before": before, "after": after, "bias": bias, "drift": drift_v, "datum": datum,
            "truth": truth_err, "timing": timing, "n_crossovers": len(xo)}


def main(argv=None):
    """``gistools survey MANIFEST -o DIR``: a survey processed (``survey``), README "Surveys".

    Parameters
    ----------
    argv : list of str, optional
        ``MANIFEST -o DIR [--drift] [--scheduler ADDR] [--workers N] [--gis PATH]
        [--hosttools PATH]``.

    Returns
    -------
    int
        1 on a refused manifest or line (the cause on stderr, nothing written), else 0.
    """
    ap = argparse.ArgumentParser(prog="gistools survey", description=__doc__.split("\n\n")[0])
    ap.add_argument("manifest")
    ap.add_argument("-o", "--out", required=True, help="output folder")
    ap.add_argument("--drift", action="store_true", help="level with a bias and a linear drift per line")
    ap.add_argument("--scheduler", help="address of a Dask distributed scheduler (default: Dask's own "
                    "configuration, scheduler-address, when it sets one; else the local cores)")
    ap.add_argument("--workers", type=int, help="local parallel lines (default: the cores)")
    build = os.environ.get("BUILD", "build")
    ap.add_argument("--gis", default=os.path.join(build, "gis"))
    ap.add_argument("--hosttools", default=os.path.join(build, "libgis_hosttools.so"),
                    help="host library, for the truth's dg_ref when the manifest names a truth")
    a = ap.parse_args(argv)
    scheduler = a.scheduler
    if scheduler is None:
        import dask  # optional: the scheduler address comes from dask's configuration
        scheduler = dask.config.get("scheduler-address", default=None)
    try:
        survey(a.manifest, a.out, a.gis, a.drift, scheduler, a.workers, a.hosttools,
               log=lambda m: print(m, file=sys.stderr, flush=True))
    except SurveyError as e:
        print(f"gistools survey: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
