"""Normal gravitational field, WGS84 GM + J2 (DESIGN.md §4), and point-mass anomalies.

Written from DESIGN.md independently of the C library; SI units, geocentric latitude."""
import numpy as np

GM = 3.986004418e14       # m^3/s^2
A_WGS84 = 6378137.0       # m
J2 = 1.08262998905e-3     # 1
OMEGA_EARTH = 7.292115e-5  # rad/s


def normal_up_north(r, lat):
    """(G_Up, G_North) in m/s^2 at radius r (m) and geocentric latitude lat (rad)."""
    s, c = np.sin(lat), np.cos(lat)
    mu_r2 = GM / r**2
    j2a2 = 3.0 * J2 * (A_WGS84 / r) ** 2
    p2 = 0.5 * (3.0 * s * s - 1.0)
    return -mu_r2 * (1.0 - j2a2 * p2), -mu_r2 * j2a2 * s * c


def enu_basis(lat, lon):
    """Unit vectors East, North, Up in Earth-fixed Cartesian axes, shape (..., 3) each."""
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    east = np.stack([-so, co, np.zeros_like(so)], axis=-1)
    north = np.stack([-sl * co, -sl * so, cl], axis=-1)
    up = np.stack([cl * co, cl * so, sl], axis=-1)
    return east, north, up


def point_mass_anomaly(xyz, masses):
    """G_anom(x) = -sum GM_k (x - s_k)/|x - s_k|^3 (m/s^2), Earth-fixed Cartesian.

    xyz: (N, 3) m; masses: iterable of (s_k (3,), GM_k m^3/s^2)."""
    g = np.zeros_like(xyz)
    for s_k, gm_k in masses:
        d = xyz - np.asarray(s_k)[None, :]
        n = np.linalg.norm(d, axis=1)
        g -= gm_k * d / n[:, None] ** 3
    return g
