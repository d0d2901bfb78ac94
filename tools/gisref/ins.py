"""2D and 3D mechanisation (docs/design.md §3, paper eq. 1) between two epochs.

Inputs between epochs are interpolated (F, w and r-dot linearly, r by the cubic Hermite of
r and r-dot) and integrated by RK4 in sub-steps of at most 0.25 s."""
import math

import numpy as np

from .field import platform_g

MAX_STEP_S = 0.25
MAX_SUBSTEPS = 64


class Sample:
    """The mechanisation's inputs at one epoch.

    Attributes
    ----------
    f : numpy.ndarray, shape (3,)
        m/s², specific force in platform axes.
    w : numpy.ndarray, shape (3,)
        rad/s, absolute platform rate.
    r, rdot : float
        m and m/s, the radius used as q3 and its rate.
    sin_lat, cos_lat : float
        Of the geocentric GNSS latitude.
    """
    __slots__ = ("f", "w", "r", "rdot", "sin_lat", "cos_lat")

    def __init__(self, f, w, r, rdot, sin_lat, cos_lat):
        self.f = np.asarray(f, dtype=float)
        self.w = np.asarray(w, dtype=float)
        self.r, self.rdot, self.sin_lat, self.cos_lat = r, rdot, sin_lat, cos_lat


def interpolate(a, b, dt, s):
    """The inputs between two epochs (docs/design.md §3): F, ω, ṙ and the latitude linearly, r
    by the cubic Hermite of (r, ṙ).

    Parameters
    ----------
    a, b : Sample
        At the start and the end of the interval.
    dt : float
        s, the interval.
    s : float
        Fraction of the interval, 0 … 1.

    Returns
    -------
    Sample
    """
    u = 1.0 - s
    h00 = (1.0 + 2.0 * s) * u * u
    h10 = s * u * u
    h01 = s * s * (3.0 - 2.0 * s)
    h11 = -s * s * u
    return Sample(u * a.f + s * b.f, u * a.w + s * b.w,
                  h00 * a.r + h10 * dt * a.rdot + h01 * b.r + h11 * dt * b.rdot,
                  u * a.rdot + s * b.rdot, u * a.sin_lat + s * b.sin_lat,
                  u * a.cos_lat + s * b.cos_lat)


def rate_2d(s, x):
    """The right-hand side of the 2D-INS (docs/design.md §3, paper eq. 1 with q3 = r̃ and
    p3 = ṙ − ω2 q1 + ω1 q2): q̇1 = −ω2 r + ω3 q2 + p1, q̇2 = −ω3 q1 + ω1 r + p2,
    ṗ1 = −ω2 p3 + ω3 p2 + G1 + F1, ṗ2 = −ω3 p1 + ω1 p3 + G2 + F2.

    Parameters
    ----------
    s : Sample
    x : array_like, shape (4,)
        q1 q2 (m), p1 p2 (m/s).

    Returns
    -------
    numpy.ndarray, shape (4,)
    """
    w = s.w
    q1, q2, p1, p2 = x
    p3 = s.rdot - w[1] * q1 + w[0] * q2
    g = platform_g(q1, q2, s.r, s.sin_lat, s.cos_lat)
    return np.array([-w[1] * s.r + w[2] * q2 + p1,
                     -w[2] * q1 + w[0] * s.r + p2,
                     -w[1] * p3 + w[2] * p2 + g[0] + s.f[0],
                     -w[2] * p1 + w[0] * p3 + g[1] + s.f[1]])


def rate_3d(s, x):
    """The right-hand side of the 3D equations (paper eq. 1): q̇ = −ω × q + p,
    ṗ = −ω × p + G(q) + F.

    Parameters
    ----------
    s : Sample
    x : array_like, shape (6,)
        q (m) and p (m/s).

    Returns
    -------
    numpy.ndarray, shape (6,)
    """
    w = s.w
    q0, q1, q2, p0, p1, p2 = x
    g = platform_g(q0, q1, q2, s.sin_lat, s.cos_lat)
    return np.array([-(w[1] * q2 - w[2] * q1) + p0, -(w[2] * q0 - w[0] * q2) + p1,
                     -(w[0] * q1 - w[1] * q0) + p2, -(w[1] * p2 - w[2] * p1) + g[0] + s.f[0],
                     -(w[2] * p0 - w[0] * p2) + g[1] + s.f[1], -(w[0] * p1 - w[1] * p0) + g[2] + s.f[2]])


def propagate(rate, x, a, b, dt):
    """Integrate the mechanisation from sample a to sample b (docs/design.md §3): classic RK4 in
    n = ⌈dt / 0.25 s⌉ equal sub-steps (at most MAX_SUBSTEPS), the inputs interpolated.

    Parameters
    ----------
    rate : callable
        ``rate_2d`` or ``rate_3d``.
    x : array_like
        The state at a.
    a, b : Sample
    dt : float
        s, > 0.

    Returns
    -------
    numpy.ndarray
        The state at b.
    """
    n = min(max(int(math.ceil(dt / MAX_STEP_S)), 1), MAX_SUBSTEPS)
    h = dt / n
    x = np.array(x, dtype=float)
    for step in range(n):
        s0 = interpolate(a, b, dt, step / n)
        sm = interpolate(a, b, dt, (0.5 + step) / n)
        s1 = interpolate(a, b, dt, (step + 1) / n)
        k1 = rate(s0, x)
        k2 = rate(sm, x + 0.5 * h * k1)
        k3 = rate(sm, x + 0.5 * h * k2)
        k4 = rate(s1, x + h * k3)
        x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x
