"""Maximum-likelihood tuning of the anomaly model (host/post/tune.c, gis run with "auto"):
the search against analytic maxima, the per-epoch likelihood against scipy, and on a
simulated line the claim the output makes: the chosen value maximises the innovation
likelihood, recomputed here from the written innovation columns."""
import ctypes
import math
import os

import numpy as np
import pytest
from scipy.stats import norm

from conftest import ROOT, run_gis
from gistools import flight
from gisref.csvio import read_csv

LIB = os.path.join(ROOT, os.environ.get("BUILD", "build"), "libgis_hosttools.so")
OBJECTIVE = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_void_p, ctypes.c_double)


class TuneResult(ctypes.Structure):
    _fields_ = [("x", ctypes.c_double), ("value", ctypes.c_double), ("evals", ctypes.c_int),
                ("at_edge", ctypes.c_int)]


@pytest.fixture(scope="module")
def lib():
    lib = ctypes.CDLL(LIB)
    lib.tune_maximise.argtypes = [OBJECTIVE, ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                                  ctypes.c_int, ctypes.c_double, ctypes.POINTER(TuneResult)]
    lib.tune_epoch_loglik.argtypes = [ctypes.c_double, ctypes.c_double, ctypes.c_int, ctypes.c_double]
    lib.tune_epoch_loglik.restype = ctypes.c_double
    return lib


def maximise(lib, fn, lo, hi, n_grid, tol):
    calls = []

    def f(_user, x):
        calls.append(x)
        return fn(x)
    cb = OBJECTIVE(f)
    res = TuneResult()
    rc = lib.tune_maximise(cb, None, lo, hi, n_grid, tol, ctypes.byref(res))
    return rc, res, calls


@pytest.mark.parametrize("x0", [-21.37, -16.9, -23.6])
def test_search_finds_the_maximum_of_a_unimodal_function_to_its_tolerance(lib, x0):
    # a skewed, non-quadratic peak, so that neither the grid nor a parabola lands on it
    fn = lambda x: -math.cosh(x - x0) - 0.3 * (x - x0) ** 3 * (x > x0)
    rc, res, calls = maximise(lib, fn, -24.0, -16.0, 9, 1e-3)
    assert rc == 0
    assert abs(res.x - x0) <= 1e-3          # the bracket's final width
    assert res.value == max(fn(x) for x in calls)
    assert res.evals == len(calls) and res.evals <= 9 + 2 + 30
    assert res.at_edge == 0


def test_search_reports_a_maximum_beyond_the_range_and_refuses_nan_and_bad_arguments(lib):
    rc, res, _ = maximise(lib, lambda x: x, -24.0, -16.0, 9, 0.05)
    assert rc == 0 and res.at_edge == 1 and res.x == pytest.approx(-16.0, abs=0.05)
    rc, _, calls = maximise(lib, lambda x: float("nan") if x > -20 else -x * x, -24.0, -16.0, 9, 0.05)
    assert rc == -1
    assert maximise(lib, lambda x: x, -16.0, -24.0, 9, 0.05)[0] == -1
    assert maximise(lib, lambda x: x, -24.0, -16.0, 2, 0.05)[0] == -1


def test_epoch_loglik_is_the_normal_log_density_and_bounded_by_the_gate(lib):
    for y, s in [(1e-4, 5e-4), (-3e-3, 5e-4), (0.0, 2e-6)]:
        assert lib.tune_epoch_loglik(y, s, 0, 5.0) == pytest.approx(norm.logpdf(y, scale=s), rel=1e-13)
    # a gated outlier counts as if it lay on the gate, whatever its size
    assert lib.tune_epoch_loglik(0.05, 5e-4, 1, 5.0) == pytest.approx(norm.logpdf(5 * 5e-4, scale=5e-4), rel=1e-13)


def innovation_loglik(path, gate=5.0):
    """The likelihood the tuning maximises, recomputed from gis run's output columns."""
    e = read_csv(path)
    fl = e["flags"].astype(int)
    upd, gated = (fl & 2) != 0, (fl & 4) != 0
    s = e["innovation_sigma"]
    ll = np.sum(norm.logpdf(e["innovation"][upd], scale=s[upd]))
    return ll + np.sum(norm.logpdf(gate * s[gated], scale=s[gated]))


def tuned_value(path):
    head = [l for l in open(path) if l.startswith("# tuned:")][0]
    key, rest = head[len("# tuned: "):].split("=", 1)
    return key, float(rest.split()[0]), float(rest.split("log-likelihood ")[1].split(",")[0])


def test_auto_slope_psd_maximises_the_innovation_likelihood(gis_bin, tmp_path):
    d = tmp_path / "line"
    flight.write(flight.Flight(duration=1200.0, lat_deg=50.0, heading_deg=200.0, speed=70.0,
                               rate=10.0, gnss_rate=5.0, outliers=2, seed=21), str(d))
    cfg = tmp_path / "auto.ini"
    body = "[filter]\nalign_s = 1e9\n[anomaly]\nmodel = second_order\ng3_psd_per_m = 0\ng3_slope_psd_per_m3 = {}\n"
    cfg.write_text(body.format("auto"))
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(d / "stream.csv"), "-o", str(est), "--config", str(cfg), "--smooth")
    assert r.returncode == 0, r.stderr
    key, q, ll_c = tuned_value(str(est))
    assert key == "g3_slope_psd_per_m3" and 1e-24 < q < 1e-16
    ll = innovation_loglik(str(est))
    # the C sum over the same epochs; 13-digit output columns: relative 1e-9 is loose
    assert ll == pytest.approx(ll_c, rel=1e-9)
    for factor in (1.0 / 1.6, 1.6):   # 0.2 decade, four times the search tolerance
        cfg.write_text(body.format(q * factor))
        other = tmp_path / "other.csv"
        assert run_gis(gis_bin, "run", str(d / "stream.csv"), "-o", str(other), "--config", str(cfg)).returncode == 0
        assert innovation_loglik(str(other)) < ll


@pytest.mark.parametrize("text, expect", [
    ("[anomaly]\nmodel = second_order\ng3_slope_psd_per_m3 = auto\ng3_psd_per_m = auto\n",
     ":4: [anomaly] g3_psd_per_m: only one key may be auto"),
    ("[anomaly]\ng3_sigma0 = auto\n", ":2: [anomaly] g3_sigma0: auto is supported for"),
    ("[anomaly]\ng3_slope_psd_per_m3 = auto\n", "g3_slope_psd_per_m3 = auto needs model = second_order"),
])
def test_auto_is_refused_where_it_has_no_meaning(gis_bin, short_flight, tmp_path, text, expect):
    cfg = tmp_path / "f.ini"
    cfg.write_text(text)
    r = run_gis(gis_bin, "run", str(short_flight / "stream.csv"), "-o", str(tmp_path / "e"), "--config", str(cfg))
    assert r.returncode == 1 and expect in r.stderr, r.stderr
    assert not (tmp_path / "e").exists()


def test_auto_without_any_gnss_is_an_error_and_writes_nothing(gis_bin, short_flight, tmp_path):
    lines = (short_flight / "stream.csv").read_text().splitlines()
    head = [l for l in lines if l.startswith("#")]
    names = [l for l in lines if not l.startswith("#")][0]
    col = names.split(",").index("r")
    rows = []
    for l in [l for l in lines if not l.startswith("#")][1:]:
        f = l.split(",")
        f[col] = "nan"
        rows.append(",".join(f))
    s = tmp_path / "nognss.csv"
    s.write_text("\n".join(head + [names] + rows) + "\n")
    cfg = tmp_path / "f.ini"
    cfg.write_text("[anomaly]\ng3_psd_per_m = auto\n")
    r = run_gis(gis_bin, "run", str(s), "-o", str(tmp_path / "e"), "--config", str(cfg))
    assert r.returncode == 1 and "nothing to tune on" in r.stderr, r.stderr
    assert not (tmp_path / "e").exists()
