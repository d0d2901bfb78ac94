"""Exact kinematics of a survey flight (docs/design.md §3, §5) and its measurement stream.

The vehicle flies a rhumb line at constant ground speed and heading with the paper's
vertical sinusoid r = r0 - A sin(2 pi t/T) (so r'' = A (2 pi/T)^2 sin(2 pi t/T)); the
platform is the ideal level one (East-North-Up). With phi' = v cos(psi)/r0 and
lambda' = v sin(psi)/(r0 cos phi), the platform rate is
    omega = (-phi', Omega cos phi + v_E/r0, Omega sin phi + v_E tan(phi)/r0),
q = (0, 0, r), p = (omega2 r, -omega1 r, r'), and the specific force follows from eq. 1:
    F = p' + omega x p - G_true.
Errors (docs/design.md §5) are white per sample; GNSS can come at a lower rate, have gaps, and
carry gross r'' outliers."""
from dataclasses import dataclass, field as dc_field

import os

import numpy as np

from . import field

GYRO_SIGMA_PAPER = 0.001 * np.pi / 180.0 / 3600.0  # rad/s


@dataclass
class Flight:
    """An exact-kinematics flight (docs/design.md §5): a straight line at constant height plus a
    vertical sinusoid, over point masses, with the paper's white sensor errors.

    Attributes
    ----------
    lat_deg, lon_deg : float
        deg, geocentric start.
    heading_deg : float
        deg clockwise from North.
    speed : float
        m/s, ground speed.
    alt, amp, period : float
        m above a, m and s of the vertical sinusoid.
    duration, rate, gnss_rate : float
        s, Hz and Hz.
    gaps : list of (float, float)
        s, intervals without GNSS.
    outliers, outlier_size : int, float
        Gross r̈ errors and their size (m/s²).
    noise : bool
    seed : int
    sigma_f12, sigma_f3, sigma_gyro, sigma_r, sigma_rdot, sigma_rddot : float
        Per-sample σ (m/s², m/s², rad/s, m, m/s, m/s²).
    masses : list or None
        (t_along s, cross m, depth m, GM m³/s²) each; None: ``default_masses``.
    with_dw : bool
        Write ω̇ in the stream.
    """
    lat_deg: float = 45.0          # geocentric latitude at start, deg
    lon_deg: float = 30.0          # longitude at start, deg
    heading_deg: float = 90.0      # clockwise from North, deg (90 = East, the paper)
    speed: float = 50.0            # ground speed, m/s
    alt: float = 1000.0            # start height above a, m
    amp: float = 10.0              # vertical sinusoid amplitude A, m
    period: float = 20.0 * np.pi   # its period T, s
    duration: float = 3600.0       # s
    rate: float = 10.0             # IMU rate, Hz
    gnss_rate: float = 10.0        # GNSS rate, Hz (divides rate)
    gaps: list = dc_field(default_factory=list)  # [(t_start, t_end)] s without GNSS
    outliers: int = 0              # number of gross r'' errors
    outlier_size: float = 0.05     # m/s^2
    noise: bool = True
    seed: int = 1
    sigma_f12: float = 1e-3        # m/s^2 per sample
    sigma_f3: float = 1e-6         # m/s^2
    sigma_gyro: float = GYRO_SIGMA_PAPER  # rad/s
    sigma_r: float = 1.0           # m
    sigma_rdot: float = 0.01       # m/s
    sigma_rddot: float = 5e-4      # m/s^2
    masses: list = None            # [(t_along_s, cross_m, depth_m, gm)] or None: default
    with_dw: bool = True           # write dw1..dw3


def default_masses(fl):
    """A handful of point masses along the track giving tens of mGal (docs/design.md §5).

    Parameters
    ----------
    fl : Flight

    Returns
    -------
    list of tuple
        (t_along s, cross m, depth m, GM m³/s²) each.
    """
    d = fl.duration
    return [
        (0.20 * d, 2000.0, 9000.0, 2.4e4),
        (0.42 * d, -3000.0, 6000.0, -0.9e4),
        (0.60 * d, 1000.0, 12000.0, 4.0e4),
        (0.78 * d, -1500.0, 5000.0, 0.6e4),
        (0.90 * d, 0.0, 15000.0, -3.0e4),
    ]


def _track(fl, t):
    r0 = field.A_WGS84 + fl.alt
    psi = np.radians(fl.heading_deg)
    # exact zeros for the cardinal headings (cos 90 deg is 6e-17 in floating point)
    s_psi, c_psi = (0.0 if abs(x) < 1e-12 else x for x in (np.sin(psi), np.cos(psi)))
    v_e = fl.speed * s_psi
    phidot = fl.speed * c_psi / r0
    lat = np.radians(fl.lat_deg) + phidot * t
    lat0 = np.radians(fl.lat_deg)
    if abs(phidot) > 0:
        # integral of sec(phi): asinh(tan phi)
        lon = np.radians(fl.lon_deg) + v_e / (r0 * phidot) * (np.arcsinh(np.tan(lat)) - np.arcsinh(np.tan(lat0)))
    else:
        lon = np.radians(fl.lon_deg) + v_e * t / (r0 * np.cos(lat0))
    return r0, v_e, phidot, lat, lon


def mass_positions(fl, masses):
    """The masses' Earth-fixed Cartesian positions.

    Parameters
    ----------
    fl : Flight
    masses : list of tuple
        (t_along s, cross m, depth m, GM m³/s²) each.

    Returns
    -------
    list of (numpy.ndarray, float)
        Position (3,) in m and GM in m³/s².
    """
    out = []
    psi = np.radians(fl.heading_deg)
    for t_k, cross, depth, gm in masses:
        r0, _, _, lat, lon = _track(fl, np.array([t_k]))
        east, north, up = field.enu_basis(lat[0], lon[0])
        # cross-track direction: heading rotated by +90 deg
        cross_dir = np.cos(psi + np.pi / 2) * north + np.sin(psi + np.pi / 2) * east
        pos = (field.A_WGS84 - depth) * up + cross * cross_dir
        out.append((pos, gm))
    return out


def truth(fl):
    """The exact kinematics and field at every IMU epoch (docs/design.md §5): position,
    momentum, rate and its derivative, true specific force, the anomaly in platform axes.

    Parameters
    ----------
    fl : Flight

    Returns
    -------
    dict of str to numpy.ndarray
        SI units (the columns of gis-truth/1).
    """
    n = int(round(fl.duration * fl.rate))
    t = np.arange(n) / fl.rate
    r0, v_e, phidot, lat, lon = _track(fl, t)
    k = 2.0 * np.pi / fl.period
    r = r0 - fl.amp * np.sin(k * t)
    rdot = -fl.amp * k * np.cos(k * t)
    rddot = fl.amp * k * k * np.sin(k * t)
    om = field.OMEGA_EARTH
    sl, cl = np.sin(lat), np.cos(lat)
    w = np.stack([np.full_like(t, -phidot), om * cl + v_e / r0, om * sl + v_e * sl / cl / r0], axis=1)
    dw = np.stack([np.zeros_like(t), -om * sl * phidot, om * cl * phidot + v_e * phidot / (r0 * cl * cl)], axis=1)
    q = np.stack([np.zeros_like(t), np.zeros_like(t), r], axis=1)
    p = np.stack([w[:, 1] * r, -w[:, 0] * r, rdot], axis=1)
    pdot = np.stack([dw[:, 1] * r + w[:, 1] * rdot, -dw[:, 0] * r - w[:, 0] * rdot, rddot], axis=1)
    g_up, g_north = field.normal_up_north(r, lat)
    g_normal = np.stack([np.zeros_like(t), g_north, g_up], axis=1)
    east, north, up = field.enu_basis(lat, lon)
    xyz = r[:, None] * up
    masses = fl.masses if fl.masses is not None else default_masses(fl)
    g_ecef = field.point_mass_anomaly(xyz, mass_positions(fl, masses))
    g_anom = np.stack([np.sum(g_ecef * east, 1), np.sum(g_ecef * north, 1), np.sum(g_ecef * up, 1)], axis=1)
    f = pdot + np.cross(w, p) - (g_normal + g_anom)
    return dict(t=t, r=r, rdot=rdot, rddot=rddot, lat=lat, lon=lon, w=w, dw=dw, q=q, p=p,
                f=f, g=g_anom, g_normal=g_normal)


def stream(fl, tr):
    """The measured inputs from the truth with the flight's error model (white per sample; gaps
    and gross r̈ errors as configured).

    Parameters
    ----------
    fl : Flight
    tr : dict
        From ``truth``.

    Returns
    -------
    dict of str to numpy.ndarray
        The columns of gis-stream/1 (SI, latitude in deg).
    """
    rng = np.random.default_rng(fl.seed)
    n = tr["t"].size
    s = 1.0 if fl.noise else 0.0
    f = tr["f"] + s * rng.standard_normal((n, 3)) * np.array([fl.sigma_f12, fl.sigma_f12, fl.sigma_f3])
    w = tr["w"] + s * rng.standard_normal((n, 3)) * fl.sigma_gyro
    r = tr["r"] + s * rng.standard_normal(n) * fl.sigma_r
    rdot = tr["rdot"] + s * rng.standard_normal(n) * fl.sigma_rdot
    rddot = tr["rddot"] + s * rng.standard_normal(n) * fl.sigma_rddot
    lat = np.degrees(tr["lat"])
    step = int(round(fl.rate / fl.gnss_rate))
    if step < 1 or abs(fl.rate / step - fl.gnss_rate) > 1e-9:
        raise ValueError("gnss_rate must divide rate")
    have = np.zeros(n, dtype=bool)
    have[::step] = True
    for t0, t1 in fl.gaps:
        have &= ~((tr["t"] >= t0) & (tr["t"] < t1))
    if fl.outliers:
        idx = np.flatnonzero(have)
        pick = rng.choice(idx[idx > 10], size=fl.outliers, replace=False)
        rddot[pick] += fl.outlier_size * rng.choice([-1.0, 1.0], size=fl.outliers)
    for a in (r, rdot, rddot):
        a[~have] = np.nan
    lat = np.where(have, lat, np.nan)
    return dict(t=tr["t"], f=f, w=w, dw=tr["dw"], r=r, rdot=rdot, rddot=rddot, lat=lat, have=have)


def _write(path, header_lines, names, cols):
    data = np.column_stack(cols)
    with open(path, "w") as fh:
        for line in header_lines:
            fh.write("# " + line + "\n")
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, data, fmt="%.17g", delimiter=",")


def write(fl, out_dir):
    """Write out_dir/stream.csv (gis-stream/1) and out_dir/truth.csv (gis-truth/1).

    Parameters
    ----------
    fl : Flight
    out_dir : str
        Created when missing.

    Returns
    -------
    (dict, dict)
        The truth and the stream written (``truth``, ``stream``).
    """
    os.makedirs(out_dir, exist_ok=True)
    tr = truth(fl)
    st = stream(fl, tr)
    meta = [f"{k}={v}" for k, v in vars(fl).items() if k != "masses"]
    names = ["t", "f1", "f2", "f3", "w1", "w2", "w3", "r", "rdot", "rddot", "lat"]
    cols = [st["t"], *st["f"].T, *st["w"].T, st["r"], st["rdot"], st["rddot"], st["lat"]]
    if fl.with_dw:
        names += ["dw1", "dw2", "dw3"]
        cols += [*st["dw"].T]
    _write(os.path.join(out_dir, "stream.csv"),
           ["format=gis-stream/1", "producer=gistools.flight (exact kinematics)",
            "units: t s; f1 f2 f3 m/s^2 specific force, platform E N U; w1 w2 w3 rad/s absolute "
            "platform rate; r m, rdot m/s, rddot m/s^2 GNSS radius and derivatives (nan: no GNSS); "
            "lat deg geocentric; dw1 dw2 dw3 rad/s^2"] + meta, names, cols)
    tnames = ["t", "g1", "g2", "g3", "r", "lat", "lon", "q1", "q2", "q3", "p1", "p2", "p3",
              "w1", "w2", "w3", "F1", "F2", "F3", "gnss"]
    tcols = [tr["t"], *tr["g"].T, tr["r"], np.degrees(tr["lat"]), np.degrees(tr["lon"]),
             *tr["q"].T, *tr["p"].T, *tr["w"].T, *tr["f"].T, st["have"].astype(float)]
    _write(os.path.join(out_dir, "truth.csv"),
           ["format=gis-truth/1", "producer=gistools.flight (exact kinematics)",
            "units: t s; g1 g2 g3 m/s^2 anomaly G_true - G_normal, platform E N U; r m; lat lon deg "
            "(geocentric); q m; p m/s; w rad/s; F m/s^2 true specific force; gnss 1 where the "
            "stream has GNSS"] + meta, tnames, tcols)
    return tr, st
