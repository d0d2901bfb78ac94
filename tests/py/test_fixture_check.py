"""The golden-fixture check must hold on any CPU and still catch a real change.

Another machine's libm and numpy (and its BLAS kernels) round transcendental functions and
sums differently in the last bits. We cannot run on every CPU, so we emulate one: every
sin, cos and hypot the reference calls, and every value of the stored stream as parsed,
moved by a random few ulp. The check must call that unchanged with a wide margin; and a
1e-9 relative change of one filter parameter must fail it on every fixture."""
import math
import os

import numpy as np
import pytest

from gistools import fixtures
from gisref import csvio

FIXTURE_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fixtures")
ULP_SPREAD = 4      # ± ulp on every perturbed value: more than libm's documented ≤ 1 ulp error
# A machine difference may use at most this fraction of the tolerance. The emulation is
# harsher than any real CPU (4 ulp on every input value and transcendental, where parsing
# is correctly rounded everywhere and libm is within 1 ulp): measured, it uses at most
# 0.17 of the tolerance (radius-3d's innovation), 0.04 on dalembert-2d.
MARGIN = 0.25


def _ulp_noise(rng):
    def jitter(v):
        a = np.asarray(v, dtype=float)
        k = rng.integers(-ULP_SPREAD, ULP_SPREAD + 1, size=a.shape)
        out = a + k * np.spacing(np.abs(a))
        return float(out) if np.ndim(v) == 0 and not isinstance(v, np.ndarray) else out
    return jitter


@pytest.fixture
def other_cpu(monkeypatch):
    """Transcendentals and parsed stream values off by up to ULP_SPREAD ulp."""
    rng = np.random.default_rng(2026)
    jitter = _ulp_noise(rng)
    for mod, names in ((math, ("sin", "cos", "hypot")), (np, ("sin", "cos", "hypot"))):
        for n in names:
            orig = getattr(mod, n)
            monkeypatch.setattr(mod, n, (lambda f: lambda *a, **k: jitter(f(*a, **k)))(orig))
    orig_read = csvio.read_csv

    def noisy_read(path):
        cols = orig_read(path)
        if str(path).endswith(".stream.csv"):
            cols = {k: (v if k == "t" else jitter(v)) for k, v in cols.items()}
        return cols
    monkeypatch.setattr(fixtures, "read_csv", noisy_read)


def test_check_passes_on_an_emulated_other_cpu_with_a_wide_margin(other_cpu):
    result = fixtures.check(FIXTURE_DIR, verbose=False)
    assert set(result) == set(fixtures.FIXTURES)
    for name, (worst, where) in result.items():
        assert worst < MARGIN, f"{name}: a few-ulp difference uses {worst:.3g} of the tolerance ({where})"


def test_emulation_really_perturbs_the_reference(other_cpu):
    """Guard against a silently ineffective emulation: the perturbed run must differ."""
    spath = os.path.join(FIXTURE_DIR, "paper_short.stream.csv")
    rows = fixtures.reference_rows(spath, "dalembert-2d")
    stored = csvio.read_csv(os.path.join(FIXTURE_DIR, "paper_short.ref.csv"))
    got = np.array([r["innovation"] for r in rows])
    assert np.max(np.abs(got - stored["innovation"])) > 0.0


# (parameter, fixtures where it acts): rddot_sigma is dalembert-2d's measurement noise,
# radius_sigma radius-3d's where the stream gives no per-epoch σ, radius_gm_sigma the GNSS
# error state's; the anomaly PSD acts wherever the anomaly is a random walk, g3_sigma
# where it is Gauss–Markov
DALEMBERT = [n for n, (_k, s, _e) in fixtures.FIXTURES.items() if s == "dalembert-2d"]
RANDOM_WALK = [n for n in fixtures.FIXTURES
               if fixtures.FIXTURE_CONFIG.get(n, {}).get("anomaly_model", "random_walk") == "random_walk"]
SENSITIVITY = [("g3_psd_per_m", RANDOM_WALK),
               ("g3_sigma", ["gauss_markov"]),
               ("g12_psd_per_m", ["g12"]),
               ("g3_slope_psd_per_m3", ["second_order"]),
               ("rddot_sigma", DALEMBERT),
               ("radius_sigma", ["radius3d"]),
               ("radius_gm_sigma", ["radius_gm"])]


@pytest.mark.parametrize("param,names", SENSITIVITY)
def test_check_fails_when_one_parameter_changes_by_1e_9(param, names):
    def perturb(cfg):
        setattr(cfg, param, getattr(cfg, param) * (1.0 + 1e-9))
    result = fixtures.check(FIXTURE_DIR, perturb=perturb, verbose=False)
    for name in names:
        worst, where = result[name]
        assert worst > 1.0, f"{name}: a 1e-9 change of {param} went unnoticed (worst {worst:.3g}, {where})"


def test_check_fails_when_the_field_constant_changes_by_1e_9(monkeypatch):
    from gisref import field
    monkeypatch.setattr(field, "GM", field.GM * (1.0 + 1e-9))
    result = fixtures.check(FIXTURE_DIR, verbose=False)
    for name, (worst, where) in result.items():
        assert worst > 1.0, f"{name}: a 1e-9 change of GM went unnoticed (worst {worst:.3g}, {where})"


def test_check_fails_on_a_flag_change(tmp_path):
    import shutil
    for name in fixtures.FIXTURES:
        for ext in (".stream.csv", ".ref.csv"):
            shutil.copy(os.path.join(FIXTURE_DIR, name + ext), tmp_path / (name + ext))
    ref = tmp_path / "paper_short.ref.csv"
    lines = ref.read_text().splitlines(keepends=True)
    fields = lines[100].split(",")
    fields[1] = str(int(fields[1]) ^ 4)
    lines[100] = ",".join(fields)
    ref.write_text("".join(lines))
    result = fixtures.check(str(tmp_path), verbose=False)
    assert math.isinf(result["paper_short"][0]) and "flags" in result["paper_short"][1]
    assert result["radius3d"][0] < 1.0
