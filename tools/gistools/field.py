"""Point-mass anomalies and local frames for the simulators; the normal field (WGS84 GM + J2,
docs/design.md §4) is gisref.field's. SI units, geocentric latitude."""
import numpy as np

from gisref.field import A_WGS84, GM, J2, OMEGA_EARTH, normal_up_north  # noqa: F401  (one normal field)


def enu_basis(lat, lon):
    """The local East, North and Up unit vectors in Earth-fixed Cartesian axes.

    Parameters
    ----------
    lat, lon : float or numpy.ndarray
        rad, geocentric.

    Returns
    -------
    (e, n, u) : tuple of numpy.ndarray, each shape (..., 3)
    """
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    east = np.stack([-so, co, np.zeros_like(so)], axis=-1)
    north = np.stack([-sl * co, -sl * so, cl], axis=-1)
    up = np.stack([cl * co, cl * so, sl], axis=-1)
    return east, north, up


def point_mass_anomaly(xyz, masses):
    """The attraction of point masses, G_anom(x) = −Σ GM_k (x − s_k) / |x − s_k|³ (docs/design.md
    §5), in Earth-fixed Cartesian axes.

    Parameters
    ----------
    xyz : numpy.ndarray, shape (N, 3)
        m, the points.
    masses : iterable of (numpy.ndarray, float)
        Each mass's position s_k (3,) in m and GM_k in m³/s².

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        m/s².
    """
    g = np.zeros_like(xyz)
    for s_k, gm_k in masses:
        d = xyz - np.asarray(s_k)[None, :]
        n = np.linalg.norm(d, axis=1)
        g -= gm_k * d / n[:, None] ** 3
    return g
