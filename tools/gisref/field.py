"""Normal gravitational field, WGS84 GM + J2 (docs/design.md §4). Geocentric latitude, SI."""
import numpy as np

GM = 3.986004418e14        # m^3/s^2
A_WGS84 = 6378137.0        # m
J2 = 1.08262998905e-3      # 1
OMEGA_EARTH = 7.292115e-5  # rad/s


def potential(r, sin_lat):
    """The normal potential U = (GM/r)[1 − J2 (a/r)² P2(sin φ)] (docs/design.md §4).

    Parameters
    ----------
    r : float or numpy.ndarray
        m, geocentric radius.
    sin_lat : float or numpy.ndarray
        Sine of the geocentric latitude.

    Returns
    -------
    float or numpy.ndarray
        m²/s².
    """
    return GM / r * (1.0 - J2 * (A_WGS84 / r) ** 2 * 0.5 * (3.0 * sin_lat**2 - 1.0))


def normal_up_north(r, lat):
    """The normal gravitational field (GM + J2, no rotation) in local Up and North
    (docs/design.md §4): G_Up = −GM/r² [1 − (3/2) J2 (a/r)² (3 sin²φ − 1)],
    G_North = −3 GM/r² J2 (a/r)² sin φ cos φ.

    Parameters
    ----------
    r : float or numpy.ndarray
        m, geocentric radius.
    lat : float or numpy.ndarray
        rad, geocentric latitude.

    Returns
    -------
    (G_Up, G_North) : tuple of float or numpy.ndarray
        m/s².
    """
    s, c = np.sin(lat), np.cos(lat)
    k = 3.0 * J2 * (A_WGS84 / r) ** 2
    return -GM / r**2 * (1.0 - k * 0.5 * (3.0 * s * s - 1.0)), -GM / r**2 * k * s * c


def platform_field(q, sin_lat, cos_lat):
    """The field at a computed platform position as the mechanisation uses it (docs/design.md
    §3, §4): the central term −GM q/|q|³ at q plus the J2 part at (|q|, φ), and its gradient.

    Parameters
    ----------
    q : array_like, shape (3,)
        m, position in platform axes (q3 ≈ the radius).
    sin_lat, cos_lat : float
        Of the geocentric latitude.

    Returns
    -------
    G : numpy.ndarray, shape (3,)
        m/s².
    Gamma : numpy.ndarray, shape (3, 3)
        1/s², dG/dq: (GM/r³)(3 q qᵀ/r² − I) for the central term, −4 G_J2 qᵀ/r² for the J2 part.
    """
    q = np.asarray(q, dtype=float)
    r2 = q @ q
    r = np.sqrt(r2)
    mu_r3 = GM / (r2 * r)
    k = 3.0 * J2 * (A_WGS84 / r) ** 2
    j2 = GM / r2 * k * np.array([0.0, -sin_lat * cos_lat, 0.5 * (3.0 * sin_lat**2 - 1.0)])
    g = -mu_r3 * q + j2
    # central: (mu/r^3)(3 q q^T / r^2 - I); J2 part ~ 1/r^4: dG/dq_j = -4 G q_j / r^2
    gamma = mu_r3 * (3.0 * np.outer(q, q) / r2 - np.eye(3)) - 4.0 * np.outer(j2, q) / r2
    return g, gamma


def platform_g(q0, q1, q2, sin_lat, cos_lat):
    """G of ``platform_field`` without the gradient, in plain floats for the integrator's inner
    loop (the same expressions).

    Parameters
    ----------
    q0, q1, q2 : float
        m, the position.
    sin_lat, cos_lat : float

    Returns
    -------
    tuple of float
        m/s², G1 G2 G3.
    """
    r2 = q0 * q0 + q1 * q1 + q2 * q2
    r = r2 ** 0.5
    mu_r3 = GM / (r2 * r)
    k = GM / r2 * 3.0 * J2 * (A_WGS84 / r) ** 2
    return (-mu_r3 * q0, -mu_r3 * q1 - k * sin_lat * cos_lat,
            -mu_r3 * q2 + k * 0.5 * (3.0 * sin_lat * sin_lat - 1.0))
