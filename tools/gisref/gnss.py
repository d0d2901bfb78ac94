"""The GNSS side of ``gis run IMU.csv --gnss SOLUTION`` in numpy (docs/design.md §7a): the
conversion of a receiver's geodetic fix to the geocentric radius and latitude the filter
takes, and the reference difference ``dg_ref`` that turns the filter's g3 into geodesy's
gravity disturbance. Written from the design text, independently of the C host code
(host/io/gnss_feed.c, host/io/geodesy.c), so that either can be held to the other and both
to the truth."""
import numpy as np

from . import field

WGS84_A = 6378137.0                # m, semi-major axis
WGS84_F = 1.0 / 298.257223563      # flattening
WGS84_GM = 3.986004418e14          # m^3/s^2, with the atmosphere
WGS84_OMEGA = 7.292115e-5          # rad/s


def geodetic_to_ecef(lat_deg, lon_deg, h):
    """Geodetic WGS84 position to Earth-centred Cartesian coordinates.

    .. math:: x = (N + h)\\cos\\varphi\\cos\\lambda,\\quad
              y = (N + h)\\cos\\varphi\\sin\\lambda,\\quad
              z = (N(1 - e^2) + h)\\sin\\varphi,\\quad
              N = a / \\sqrt{1 - e^2 \\sin^2\\varphi}

    Parameters
    ----------
    lat_deg, lon_deg : array_like
        Geodetic latitude and longitude, degrees.
    h : array_like
        Ellipsoidal height, m.

    Returns
    -------
    numpy.ndarray
        Shape (3, ...): x, y, z in m.
    """
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    e2 = WGS84_F * (2.0 - WGS84_F)
    n = WGS84_A / np.sqrt(1.0 - e2 * np.sin(lat) ** 2)
    return np.stack([(n + h) * np.cos(lat) * np.cos(lon), (n + h) * np.cos(lat) * np.sin(lon),
                     (n * (1.0 - e2) + h) * np.sin(lat)])


def geocentric(lat_deg, lon_deg, h):
    """Geocentric radius and latitude of a geodetic fix: what the filter takes as r and lat.

    The filter's normal field (docs/design.md §4) is written in the geocentric latitude; the
    geodetic one differs by up to 0.19 deg, which moves G_Up by about 15 mGal at 52 deg.

    Parameters
    ----------
    lat_deg, lon_deg : array_like
        Geodetic latitude and longitude, degrees.
    h : array_like
        Ellipsoidal height, m.

    Returns
    -------
    r : numpy.ndarray
        Geocentric radius, m.
    lat_gc : numpy.ndarray
        Geocentric latitude, rad.
    """
    x, y, z = geodetic_to_ecef(lat_deg, lon_deg, h)
    return np.sqrt(x * x + y * y + z * z), np.arctan2(z, np.hypot(x, y))


def j2_gravity(r, lat_gc):
    """Magnitude of the library's normal field plus the centrifugal acceleration, m/s^2.

    .. math:: \\gamma_{J2} = \\lVert (G_{Up} + \\Omega^2 r\\cos^2\\phi,\\;
              G_{North} - \\Omega^2 r \\cos\\phi\\sin\\phi) \\rVert

    Parameters
    ----------
    r : array_like
        Geocentric radius, m.
    lat_gc : array_like
        Geocentric latitude, rad.

    Returns
    -------
    numpy.ndarray
        Magnitude, m/s^2.
    """
    g_up, g_north = field.normal_up_north(r, lat_gc)
    w2 = WGS84_OMEGA ** 2
    c = np.cos(lat_gc)
    return np.hypot(g_up + w2 * r * c * c, g_north - w2 * r * c * np.sin(lat_gc))


def ellipsoid_gravity(lat_deg, h):
    """Normal gravity of the WGS84 level ellipsoid at any height, m/s^2: the closed form of
    Heiskanen & Moritz (1967, §2.7-2.9) in ellipsoidal-harmonic coordinates (u, beta).

    Parameters
    ----------
    lat_deg : array_like
        Geodetic latitude, degrees.
    h : array_like
        Ellipsoidal height, m (on or above the ellipsoid).

    Returns
    -------
    numpy.ndarray
        Magnitude of the normal gravity vector, m/s^2.
    """
    a = WGS84_A
    b = a * (1.0 - WGS84_F)
    e = np.sqrt(a * a - b * b)
    w2 = WGS84_OMEGA ** 2
    x, _y, z = geodetic_to_ecef(lat_deg, 0.0, h)
    d = x * x + z * z - e * e
    u2 = 0.5 * d * (1.0 + np.sqrt(1.0 + 4.0 * e * e * z * z / (d * d)))
    u = np.sqrt(u2)
    beta = np.arctan2(z * np.sqrt(u2 + e * e), u * x)
    sb, cb = np.sin(beta), np.cos(beta)
    q0 = 0.5 * ((1.0 + 3.0 * b * b / (e * e)) * np.arctan(e / b) - 3.0 * b / e)
    q = 0.5 * ((1.0 + 3.0 * u2 / (e * e)) * np.arctan(e / u) - 3.0 * u / e)
    qp = 3.0 * (1.0 + u2 / (e * e)) * (1.0 - u / e * np.arctan(e / u)) - 1.0
    w = np.sqrt((u2 + e * e * sb * sb) / (u2 + e * e))
    gu = -(WGS84_GM / (u2 + e * e) + w2 * a * a * e / (u2 + e * e) * (qp / q0) * (0.5 * sb * sb - 1.0 / 6.0)
           - w2 * u * cb * cb) / w
    gb = (-w2 * a * a / np.sqrt(u2 + e * e) * (q / q0) + w2 * np.sqrt(u2 + e * e)) * sb * cb / w
    return np.hypot(gu, gb)


def dg_ref(lat_deg, lon_deg, h):
    """The reference difference between the two normal fields, mGal (docs/design.md §7a).

    .. math:: dg_{ref} = \\gamma_{J2}(\\phi_{gc}, r) - \\gamma_{WGS84}(\\varphi, h),\\qquad
              dg = dg_{ref} - 10^5 g_3

    Parameters
    ----------
    lat_deg, lon_deg : array_like
        Geodetic latitude and longitude, degrees.
    h : array_like
        Ellipsoidal height, m.

    Returns
    -------
    numpy.ndarray
        dg_ref, mGal.
    """
    r, lat_gc = geocentric(lat_deg, lon_deg, h)
    return 1e5 * (j2_gravity(r, lat_gc) - ellipsoid_gravity(lat_deg, h))


def disturbance(g3, lat_deg, lon_deg, h):
    """Geodesy's gravity disturbance from the filter's g3 (up-positive anomaly), mGal.

    Parameters
    ----------
    g3 : array_like
        Vertical anomaly along the geocentric radius, m/s^2, up-positive.
    lat_deg, lon_deg : array_like
        Geodetic latitude and longitude of the point, degrees.
    h : array_like
        Ellipsoidal height, m.

    Returns
    -------
    numpy.ndarray
        dg = dg_ref - 1e5 g3, mGal, positive where gravity is stronger.
    """
    return dg_ref(lat_deg, lon_deg, h) - 1e5 * np.asarray(g3)
