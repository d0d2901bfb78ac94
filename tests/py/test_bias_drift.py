"""The accelerometer bias instability's wander about the line's mean (host/post/bias_drift.c),
which gis run --smooth adds to σ given f3 (docs/design.md §6), against two references
that do not use its closed form: the quadrature of the Gauss–Markov autocovariance
σ² e^{−|t−s|/τ} over the line, and a Monte Carlo of the process itself."""
import ctypes
import os

import numpy as np
import pytest

from conftest import ROOT

LIB = os.path.join(ROOT, os.environ.get("BUILD", "build"), "libgis_hosttools.so")


@pytest.fixture(scope="module")
def drift():
    lib = ctypes.CDLL(LIB)
    f = lib.bias_drift_about_mean_var
    f.argtypes = [ctypes.c_double] * 5
    f.restype = ctypes.c_double
    return f


def quadrature(sigma, tau, t, t0, t1, n=20001):
    """E[(b(t) − b̄)²] = R(0) − (2/T) ∫ R(t − s) ds + (1/T²) ∫∫ R(s − s') ds ds' on an n-point
    grid (trapezoid; the double integral as the mean of the single one over t)."""
    s = np.linspace(t0, t1, n)
    T = t1 - t0

    def mean_r(x):
        return np.trapezoid(sigma ** 2 * np.exp(-np.abs(x - s) / tau), s) / T
    inner = np.array([mean_r(x) for x in s[::100]])
    grid = s[::100]
    return sigma ** 2 - 2.0 * mean_r(t) + np.trapezoid(inner, grid) / T


@pytest.mark.parametrize("length_over_tau", [0.01, 0.3, 1.0, 5.0])
@pytest.mark.parametrize("where", [0.0, 0.13, 0.5, 1.0])
def test_the_wander_about_the_mean_matches_the_quadrature_of_its_autocovariance(
        drift, length_over_tau, where):
    """Within 1e-4 of σ² (the trapezoid's error on these grids is below 1e-5 of σ²; the
    closed form is exact), at the line's ends, inside it and at its middle, for lines from
    a hundredth of τ to five τ."""
    sigma, tau, t0 = 2e-5, 3600.0, 1000.0
    t1 = t0 + length_over_tau * tau
    t = t0 + where * (t1 - t0)
    got = drift(sigma, tau, t, t0, t1)
    want = quadrature(sigma, tau, t, t0, t1)
    assert got == pytest.approx(want, abs=1e-4 * sigma ** 2), (got, want)
    assert got >= 0.0


def test_the_wander_about_the_mean_matches_a_monte_carlo_of_the_process(drift):
    """4000 stationary first-order Gauss–Markov paths (exact AR(1) steps of 10 s) over a
    line of one τ: the mean over paths of (b(t) − b̄)² at seven epochs within 4 standard
    errors of the closed form (each standard error about 2.2 % of the value), and the
    line-averaged value 0.264 σ² (1 − 2 e^{−1} from the closed form's mean over t: the
    departure a survey's tie leaves of a 2 µg instability is 1.03 µg)."""
    rng = np.random.default_rng(7)
    sigma, tau, h = 2e-5, 3600.0, 10.0
    t = np.arange(0.0, tau + h / 2, h)
    a = np.exp(-h / tau)
    b = np.empty((4000, t.size))
    b[:, 0] = sigma * rng.standard_normal(4000)
    for k in range(1, t.size):
        b[:, k] = a * b[:, k - 1] + sigma * np.sqrt(1 - a * a) * rng.standard_normal(4000)
    bbar = np.trapezoid(b, t, axis=1) / (t[-1] - t[0])
    dev2 = (b - bbar[:, None]) ** 2
    for k in (0, 36, 90, 180, 270, 330, t.size - 1):
        mc = dev2[:, k].mean()
        se = dev2[:, k].std() / np.sqrt(4000)
        got = drift(sigma, tau, t[k], t[0], t[-1])
        assert abs(got - mc) < 4.0 * se, (t[k], got, mc, se)
    closed_mean = np.mean([drift(sigma, tau, x, t[0], t[-1]) for x in t])
    assert closed_mean == pytest.approx(sigma ** 2 * (1 - 2 * np.exp(-1.0)), rel=1e-3)
    assert dev2.mean() == pytest.approx(closed_mean, rel=0.05)


def test_no_instability_no_line_or_no_correlation_time_add_nothing(drift):
    assert drift(0.0, 3600.0, 5.0, 0.0, 10.0) == 0.0
    assert drift(2e-5, 0.0, 5.0, 0.0, 10.0) == 0.0
    assert drift(2e-5, 3600.0, 5.0, 10.0, 10.0) == 0.0
    assert drift(float("nan"), 3600.0, 5.0, 0.0, 10.0) == 0.0
