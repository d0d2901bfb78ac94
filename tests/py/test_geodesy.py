"""Geodesy of the real-GNSS path (host/io/geodesy.c) against independent references:
geodetic <-> ECEF against pymap3d (1 mm), WGS84 normal gravity at height against boule
(1 µGal), GPS calendar time against numpy's datetime64, and the exact split of time text
(host/io/csv_read.c) against Python's decimal arithmetic."""
import ctypes
import math
import os
from decimal import Decimal

import boule
import numpy as np
import pymap3d
import pytest

from conftest import ROOT

LIB = os.path.join(ROOT, os.environ.get("BUILD", "build"), "libgis_hosttools.so")
D = ctypes.c_double
PD = ctypes.POINTER(ctypes.c_double)


@pytest.fixture(scope="module")
def lib():
    h = ctypes.CDLL(LIB)
    h.geo_geodetic_to_ecef.argtypes = [D, D, D, D * 3]
    h.geo_ecef_to_geodetic.argtypes = [D * 3, PD, PD, PD]
    h.geo_normal_gravity_ellipsoid.argtypes = [D, D]
    h.geo_normal_gravity_ellipsoid.restype = D
    h.geo_normal_gravity_j2.argtypes = [D, D]
    h.geo_normal_gravity_j2.restype = D
    h.geo_gpst_from_calendar.argtypes = [ctypes.c_int] * 5 + [D, ctypes.POINTER(ctypes.c_longlong), PD]
    h.csv_split_time.argtypes = [ctypes.c_char_p, ctypes.POINTER(ctypes.c_longlong), PD]
    return h


POINTS = [(lat, lon, h) for lat in (-89.9, -60.0, -12.5, 0.0, 30.0, 45.0, 52.3, 80.0, 89.99)
          for lon in (-179.0, -3.0, 0.0, 30.0, 135.5) for h in (-100.0, 0.0, 1000.0, 12000.0)]


def test_geodetic_to_ecef_matches_pymap3d_to_1_mm(lib):
    out = (D * 3)()
    worst = 0.0
    for lat, lon, h in POINTS:
        lib.geo_geodetic_to_ecef(math.radians(lat), math.radians(lon), h, out)
        ref = pymap3d.geodetic2ecef(lat, lon, h)
        worst = max(worst, max(abs(out[i] - ref[i]) for i in range(3)))
    assert worst < 1e-3, f"{worst} m"


def test_ecef_to_geodetic_inverts_to_1_mm_and_matches_pymap3d(lib):
    xyz = (D * 3)()
    la, lo, hh = D(), D(), D()
    for lat, lon, h in POINTS:
        xyz[0], xyz[1], xyz[2] = pymap3d.geodetic2ecef(lat, lon, h)
        lib.geo_ecef_to_geodetic(xyz, ctypes.byref(la), ctypes.byref(lo), ctypes.byref(hh))
        # 1 mm on the ground is 9e-9 degrees of latitude
        assert abs(math.degrees(la.value) - lat) * 111e3 < 1e-3
        assert abs(hh.value - h) < 1e-3
        if abs(lat) < 89.9:
            dlon = (math.degrees(lo.value) - lon + 180.0) % 360.0 - 180.0
            assert abs(dlon) * 111e3 * math.cos(math.radians(lat)) < 1e-3


def test_normal_gravity_matches_boule_to_1_microgal(lib):
    ell = boule.WGS84
    worst = 0.0
    for lat in np.linspace(-90.0, 90.0, 37):
        for h in (0.0, 1000.0, 5000.0, 20000.0):  # boule: on or above the ellipsoid
            ours = lib.geo_normal_gravity_ellipsoid(math.radians(lat), h) * 1e5   # mGal
            ref = float(ell.normal_gravity((0.0, lat, h)))                        # mGal
            worst = max(worst, abs(ours - ref))
    assert worst < 1e-3, f"{worst} mGal"


def test_j2_field_minus_boule_is_the_smooth_reference_difference(lib):
    """The library's field (GM + J2, with the Earth's rotation) against the level ellipsoid
    at 1 000 m: a smooth function of latitude of a few mGal; the values are the
    difference of two independent normal fields, checked here against boule."""
    ell = boule.WGS84
    diffs = []
    for lat in (0.0, 30.0, 45.0, 60.0, 80.0):
        j2 = lib.geo_normal_gravity_j2(math.radians(lat), 1000.0) * 1e5
        diffs.append(j2 - float(ell.normal_gravity((0.0, lat, 1000.0))))
    np.testing.assert_allclose(diffs, [-4.4, 3.3, 4.8, -0.2, -10.0], atol=0.1)


def test_gps_calendar_time_counts_from_1980_01_06(lib):
    sec, frac = ctypes.c_longlong(), D()
    for y, mo, d, hh, mm, ss in ((1980, 1, 6, 0, 0, 0.0), (2024, 12, 19, 0, 0, 0.25),
                                (2026, 2, 28, 23, 59, 59.5), (2000, 2, 29, 12, 0, 1.0)):
        assert lib.geo_gpst_from_calendar(y, mo, d, hh, mm, ss, ctypes.byref(sec), ctypes.byref(frac)) == 0
        days = (np.datetime64(f"{y:04d}-{mo:02d}-{d:02d}") - np.datetime64("1980-01-06")).astype(int)
        assert sec.value == days * 86400 + hh * 3600 + mm * 60 + int(ss)
        assert frac.value == ss - int(ss)
    assert lib.geo_gpst_from_calendar(1979, 12, 31, 0, 0, 0.0, ctypes.byref(sec), ctypes.byref(frac)) != 0
    assert lib.geo_gpst_from_calendar(2026, 13, 1, 0, 0, 0.0, ctypes.byref(sec), ctypes.byref(frac)) != 0


@pytest.mark.parametrize("text", ["1449999999.123456789", "0", "345600.35", "12.000001",
                                  "-12.25", "604799.999999999", "1.5e3", "  7.5  "])
def test_time_text_splits_without_losing_digits(lib, text):
    sec, frac = ctypes.c_longlong(), D()
    assert lib.csv_split_time(text.encode(), ctypes.byref(sec), ctypes.byref(frac)) == 0
    exact = Decimal(text.strip())
    assert 0.0 <= frac.value < 1.0
    assert abs(Decimal(sec.value) + Decimal(frac.value) - exact) < Decimal("1e-15")


@pytest.mark.parametrize("text", ["", "abc", "12.5x", "1.2.3", "nan"])
def test_time_text_that_is_not_a_number_is_refused(lib, text):
    sec, frac = ctypes.c_longlong(), D()
    assert lib.csv_split_time(text.encode(), ctypes.byref(sec), ctypes.byref(frac)) != 0
