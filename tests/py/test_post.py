"""gis post and gis run --smooth: the db10 Mallat pyramid against PyWavelets,
the smoother against its defining properties, the methods on a simulated line."""
import ctypes
import os

import numpy as np
import pytest
import pywt
import scipy.signal

from conftest import ROOT, run_gis
from gistools import score
from gisref.csvio import read_csv

pywt = pytest.importorskip("pywt")
LIB = os.path.join(ROOT, os.environ.get("BUILD", "build"), "libgis_hosttools.so")
MAXLEV = 32


class Coeffs(ctypes.Structure):
    _fields_ = [("levels", ctypes.c_int), ("n_signal", ctypes.c_size_t),
                ("len", ctypes.c_size_t * (MAXLEV + 1)), ("c", ctypes.POINTER(ctypes.c_double) * (MAXLEV + 1))]


@pytest.fixture(scope="module")
def wv():
    lib = ctypes.CDLL(LIB)
    lib.wv_wavedec.argtypes = [ctypes.POINTER(ctypes.c_double), ctypes.c_size_t, ctypes.c_int, ctypes.c_int,
                               ctypes.POINTER(Coeffs)]
    lib.wv_waverec.argtypes = [ctypes.POINTER(Coeffs), ctypes.c_int, ctypes.POINTER(ctypes.c_double)]
    lib.wv_free.argtypes = [ctypes.POINTER(Coeffs)]
    lib.wv_max_level.argtypes = [ctypes.c_size_t]
    return lib


@pytest.mark.parametrize("mode", ["symmetric", "periodization"])
@pytest.mark.parametrize("n", [64, 257, 1000, 4097, 36000])
def test_db10_pyramid_matches_pywavelets_wavedec_and_waverec(wv, mode, n):
    rng = np.random.default_rng(n)
    x = np.cumsum(rng.standard_normal(n)) * 1e-5 + 1e-4 * np.sin(np.arange(n) / 300.0)
    lev = pywt.dwt_max_level(n, 20)
    assert wv.wv_max_level(n) == lev
    ref = pywt.wavedec(x, "db10", mode=mode, level=lev)
    c = Coeffs()
    xc = np.ascontiguousarray(x)
    m = 0 if mode == "symmetric" else 1
    assert wv.wv_wavedec(xc.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), n, lev, m, ctypes.byref(c)) == 0
    scale = np.max(np.abs(x))
    try:
        assert c.levels == lev
        for k, r in enumerate(ref):
            got = np.ctypeslib.as_array(c.c[k], shape=(c.len[k],))
            assert got.shape == r.shape
            assert np.max(np.abs(got - r)) <= 1e-12 * scale   # 1e-12 of the signal's scale
        # reconstruction from PyWavelets' coefficients (thresholded, so not just identity)
        for k, r in enumerate(ref):
            r = pywt.threshold(r, 0.3 * np.max(np.abs(r)), "soft") if k else r
            got = np.ctypeslib.as_array(c.c[k], shape=(c.len[k],))
            got[:] = r
        y = np.zeros(n)
        assert wv.wv_waverec(ctypes.byref(c), m, y.ctypes.data_as(ctypes.POINTER(ctypes.c_double))) == 0
        thr = [ref[0]] + [pywt.threshold(r, 0.3 * np.max(np.abs(r)), "soft") for r in ref[1:]]
        yr = pywt.waverec(thr, "db10", mode=mode)[:n]
        assert np.max(np.abs(y - yr)) <= 1e-12 * scale
    finally:
        wv.wv_free(ctypes.byref(c))


@pytest.fixture(scope="module")
def smoothed_line(gis_bin, tmp_path_factory):
    d = tmp_path_factory.mktemp("post")
    r = run_gis(gis_bin, "sim", os.path.join(ROOT, "host", "scenarios", "paper.ini"), "-o", str(d), "--seed", "3")
    assert r.returncode == 0, r.stderr
    r = run_gis(gis_bin, "run", str(d / "stream.csv"), "-o", str(d / "est.csv"), "--smooth")
    assert r.returncode == 0, r.stderr
    return d


def test_smoother_ends_on_the_filter_and_is_more_accurate_and_more_confident(smoothed_line):
    e = read_csv(str(smoothed_line / "est.csv"))
    t = read_csv(str(smoothed_line / "truth.csv"))
    # the fixed-interval smoother equals the filter at the last epoch
    assert abs(e["g3_rts"][-1] - e["g3"][-1]) <= 1e-12 * abs(e["g3"][-1]) + 1e-15
    assert abs(e["g3_rts_sigma"][-1] - e["g3_sigma"][-1]) <= 1e-9 * e["g3_sigma"][-1]
    # smoothing never increases the variance, and it reduces the error
    assert np.all(e["g3_rts_sigma"] <= e["g3_sigma"] * (1 + 1e-9))
    m = score.span_mask(t["t"])
    # for a random walk seen in white noise the fixed-interval smoother halves the filter's
    # steady-state variance (an RMS ratio of 1/sqrt(2) = 0.71); 0.85 leaves room for the
    # anomaly not being a random walk and for the line's ends, where the two meet
    assert score.rms(e["g3_rts"] - t["g3"], m) < 0.85 * score.rms(e["g3"] - t["g3"], m)


@pytest.mark.parametrize("method", ["phi", "universal", "sure", "bayes", "discrepancy", "butterworth", "rts"])
def test_every_post_method_runs_and_keeps_the_line(gis_bin, smoothed_line, tmp_path, method):
    """A smoke test of every method (that it runs and does not harm); what each computes is
    held to an independent implementation below."""
    out = tmp_path / "final.csv"
    r = run_gis(gis_bin, "post", str(smoothed_line / "est.csv"), "-o", str(out), "--method", method)
    assert r.returncode == 0, r.stderr
    f = read_csv(str(out))
    t = read_csv(str(smoothed_line / "truth.csv"))
    assert f["t"].size == t["t"].size
    m = score.span_mask(t["t"])
    # every method must at least not be worse than the causal estimate it starts from
    assert score.rms(f["g3"] - t["g3"], m) <= score.rms(f["g3_causal"] - t["g3"], m) * 1.02


def _sure_threshold(x):
    """SURE (Donoho and Johnstone 1995) for unit-variance x, soft thresholding, written from
    its definition: risk(t) = n - 2 #{|x| <= t} + sum min(x², t²), minimised over t = |x_i|."""
    t = np.sort(np.abs(x))
    risk = [x.size - 2.0 * np.count_nonzero(np.abs(x) <= ti) + np.sum(np.minimum(x * x, ti * ti)) for ti in t]
    return t[int(np.argmin(risk))]


def _wavelet_reference(z, method):
    """gis post's level-wise methods by PyWavelets: db10, symmetric extension, soft
    thresholds, the level count of pywt.dwt_max_level, each detail level's noise by
    its MAD / 0.6745 (docs/design.md §6)."""
    levels = pywt.dwt_max_level(z.size, pywt.Wavelet("db10").dec_len)
    coeffs = pywt.wavedec(z, "db10", mode="symmetric", level=levels)
    for k in range(1, levels + 1):
        d = coeffs[-k]
        s = np.median(np.abs(d)) / 0.6745
        if method == "universal":
            lam = s * np.sqrt(2.0 * np.log(z.size))
        elif method == "sure":
            lam = s * _sure_threshold(d / s)
        else:  # BayesShrink
            var = np.mean(d * d) - s * s
            lam = s * s / np.sqrt(var) if var > 0 else np.max(np.abs(d))
        coeffs[-k] = pywt.threshold(d, lam, "soft")
    return pywt.waverec(coeffs, "db10", mode="symmetric")[:z.size]


@pytest.mark.parametrize("method", ["universal", "sure", "bayes", "butterworth"])
def test_post_methods_equal_independent_implementations(gis_bin, smoothed_line, tmp_path, method):
    """universal, SURE and BayesShrink against PyWavelets' transform and thresholding with
    the thresholds computed here from their definitions; butterworth against scipy's
    4th-order Butterworth design and sosfiltfilt (zero phase, odd padding of 3 cut-off
    periods, started at the steady state). Agreement to 1e-9 of the signal's size: the
    two sides differ by rounding (~1e-15) and the 13 significant digits of the output."""
    out = tmp_path / "final.csv"
    r = run_gis(gis_bin, "post", str(smoothed_line / "est.csv"), "-o", str(out), "--method", method)
    assert r.returncode == 0, r.stderr
    z_all = read_csv(str(smoothed_line / "est.csv"))["g3"]
    ok = np.isfinite(z_all)
    i0, i1 = np.argmax(ok), ok.size - np.argmax(ok[::-1])
    z = z_all[i0:i1]
    got = read_csv(str(out))["g3"][i0:i1]
    if method == "butterworth":
        t = read_csv(str(smoothed_line / "est.csv"))["t"][i0:i1]
        dt = (t[-1] - t[0]) / (t.size - 1)
        sos = scipy.signal.butter(4, 1.0 / 120.0, btype="low", fs=1.0 / dt, output="sos")
        want = scipy.signal.sosfiltfilt(sos, z, padtype="odd", padlen=min(int(3.0 * 120.0 / dt), z.size - 1))
    else:
        want = _wavelet_reference(z, method)
    scale = np.max(np.abs(z))
    assert np.max(np.abs(got - want)) <= 1e-9 * scale
    # and the method did something: a no-op would leave the input
    assert np.max(np.abs(got - z)) > 1e-3 * scale


def test_phi_is_identically_zero_for_periodized_hard_thresholding(gis_bin, smoothed_line, tmp_path):
    """docs/design.md §6: for an orthonormal transform with hard thresholds, z - z~ and z~ are
    orthogonal for every threshold vector, so Phi vanishes to rounding. Periodization is
    orthonormal only while every level splits an even length: 36000 epochs allow 5 levels
    (36000/2^5 = 1125); at the full 10 levels the odd lengths are padded and Phi is not 0."""
    def phi(*extra):
        out = tmp_path / "phi.csv"
        r = run_gis(gis_bin, "post", str(smoothed_line / "est.csv"), "-o", str(out), "--method", "phi",
                    "--mode", "periodization", "--threshold", "hard", *extra)
        assert r.returncode == 0, r.stderr
        head = [l for l in out.read_text().splitlines() if "Phi =" in l][0]
        return float(head.split("Phi =")[1])
    assert phi("--levels", "5") < 1e-12
    assert phi() > 1e-6


def test_post_refuses_bad_input(gis_bin, smoothed_line, tmp_path):
    r = run_gis(gis_bin, "post", str(smoothed_line / "stream.csv"), "-o", str(tmp_path / "x.csv"))
    assert r.returncode == 1 and "header lacks 'g3'" in r.stderr
    r = run_gis(gis_bin, "post", str(smoothed_line / "est.csv"), "-o", str(tmp_path / "x.csv"), "--method", "nope")
    assert r.returncode == 2
    assert not (tmp_path / "x.csv").exists()
