"""The reduced vertical channel of gistools.anomaly_order: its exact discretisation held to
the filter's closed forms, and its smoother honest when its model is the truth."""
import os

import numpy as np
import pytest

from conftest import ROOT, run_gis
from gistools import anomaly_order as ao
from gisref.csvio import read_csv
from gisref import filter as gf
from gisref import model

SPEED = 55.0       # m/s: the 65N line's
DT = 0.5           # s: its 2 Hz solution


def test_second_order_block_equals_the_filters_closed_form():
    """Van Loan's Q of (g3, slope) equals gisref's (and so the library's, which the fixtures
    hold to gisref) q v [v² dt³/3, v dt²/2; v dt²/2, dt], with the slope in time units
    (s_time = v s_track) and the PSD in time units q_time = v³ q_track (docs/design.md §3)."""
    q_track = 2e-20                    # (m/s²)²/m³
    _, q = ao.discretise(q_track * SPEED ** 3, 0.0, DT, 0.03, 300.0)
    cfg = gf.Config()
    cfg.anomaly_model = "second_order"
    cfg.g3_psd_per_m = 0.0
    cfg.f3_psd = 0.0
    cfg.g3_slope_psd_per_m3 = q_track
    act = model.active_states("dalembert-2d", False, second_order=True)
    qd = model.process_noise("dalembert-2d", np.zeros(3), np.zeros((3, 3)), np.array([0.0, 0.0, 6.4e6]),
                             np.zeros(3), SPEED, cfg, act, DT)
    # the filter's slope is per metre of track: scale the time-unit rows by 1/v
    ref = np.array([[qd[model.G3, model.G3], qd[model.G3, model.G3S] * SPEED],
                    [qd[model.G3S, model.G3] * SPEED, qd[model.G3S, model.G3S] * SPEED ** 2]])
    got = q[np.ix_([ao.G3, ao.S], [ao.G3, ao.S])]
    # the exponential is exact to rounding: 1e-12 of each entry's scale
    assert np.allclose(got, ref, rtol=1e-9, atol=0.0), (got, ref)


def test_third_order_block_has_the_triple_integrators_moments():
    """With curvature noise only (PSD q, time units), Q of (g3, s, c) is
    q [dt⁵/20, dt⁴/8, dt³/6; dt⁴/8, dt³/3, dt²/2; dt³/6, dt²/2, dt], the closed form of a
    triple integrator of white noise."""
    qc = 3e-18
    _, q = ao.discretise(0.0, qc, DT, 0.03, 300.0)
    d = DT
    ref = qc * np.array([[d ** 5 / 20, d ** 4 / 8, d ** 3 / 6], [d ** 4 / 8, d ** 3 / 3, d ** 2 / 2],
                         [d ** 3 / 6, d ** 2 / 2, d]])
    got = q[np.ix_([ao.G3, ao.S, ao.C], [ao.G3, ao.S, ao.C])]
    assert np.allclose(got, ref, rtol=1e-9, atol=0.0), (got, ref)


def test_smoother_is_honest_when_its_model_is_the_truth():
    """Measurements drawn from the reduced model itself (second order, the filter told the
    same PSD and wander): the smoothed g3's NEES is 1 in expectation. Over 4 realisations of
    1 500 epochs (about 50 independent samples each, the error being correlated over ~30 s)
    the mean lies within 0.7–1.4 with a wide margin; a smoother reporting the filter's
    covariance instead of the RTS one (the backward term dropped) leaves it (tried)."""
    rng = np.random.default_rng(7)
    qs = 1e-14
    phi, q = ao.discretise(qs, 0.0, DT, 0.03, 300.0)
    keep = [ao.DQ3, ao.DP3, ao.G3, ao.S, ao.EG]
    sel = np.ix_(keep, keep)
    phi, q = phi[sel], q[sel]
    p0 = ao.initial_covariance(0.03, False)[sel]
    h = np.array([1.0, 0.0, 0.0, 0.0, 1.0])
    chol = np.linalg.cholesky(q + 1e-30 * np.eye(5))
    nees = []
    for _ in range(4):
        x = np.sqrt(np.diag(p0)) * rng.standard_normal(5)
        xs_true, z = [], []
        for _k in range(1500):
            x = phi @ x + chol @ rng.standard_normal(5)
            xs_true.append(x.copy())
            z.append(h @ x + 0.02 * rng.standard_normal())
        _, xs, ps = ao.smooth(np.array(z), phi, q, p0, h, 0.02 ** 2)
        err = xs[100:-100, 2] - np.array(xs_true)[100:-100, 2]
        nees.append(np.mean(err ** 2 / ps[100:-100, 2, 2]))
    assert 0.7 <= np.mean(nees) <= 1.4, nees


def test_height_error_is_the_double_integral():
    """A constant anomaly g drives δq3 = −g t²/2 (the trapezoid rule is exact for it)."""
    t = np.linspace(0.0, 100.0, 1001)
    dq = ao.height_error(t, np.full_like(t, 1e-4))
    assert np.allclose(dq, -0.5e-4 * t ** 2, rtol=0.0, atol=1e-12)


def test_the_simulated_lines_height_noise_is_read_from_gis_sims_header(gis_bin, tmp_path):
    """The study tells its reduced channel what gis sim drew: the 65N line's [solution]
    (2 Hz, 2 cm white, 2 cm over 200 s) read back from the .pos header and the fixes'
    spacing, on two minutes of that line; a file without the header is refused by name."""
    text = open(os.path.join(ROOT, "host", "scenarios", "real_fresh_north.ini")).read()
    scn = tmp_path / "short.ini"
    scn.write_text(text.replace("duration = 3600", "duration = 120").replace("gaps = 600:660", ""))
    assert run_gis(gis_bin, "sim", str(scn), "-o", str(tmp_path / "line")).returncode == 0
    truth = read_csv(str(tmp_path / "line" / "truth.csv"))
    got = ao.simulated_height_noise(str(tmp_path / "line" / "gnss.pos"), truth)
    assert got == pytest.approx((2.0, 0.02, 0.02, 200.0, 0.0), rel=1e-9, abs=1e-12)
    bare = tmp_path / "bare.pos"
    bare.write_text("%  GPST  latitude(deg)\n")
    with pytest.raises(ValueError, match="no '% errors"):
        ao.simulated_height_noise(str(bare), truth)


def test_a_faster_solutions_white_noise_is_averaged_down_by_the_root_of_the_ratio():
    """A 10 Hz white noise averaged in blocks of five (to 2 Hz) has the σ the study gives
    the reduced channel: against 200 000 blocks drawn here, to 1 % (the estimate's own
    spread is 0.16 %)."""
    rng = np.random.default_rng(3)
    blocks = (0.03 * rng.standard_normal((200000, 5))).mean(axis=1)
    assert ao.averaged_white_sigma(0.03, 10.0, 2.0) == pytest.approx(np.std(blocks), rel=0.01)
