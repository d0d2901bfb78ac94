"""The host's fixed-interval smoother (gis run --smooth) against a Rauch–Tung–Striebel
smoother written here in numpy, run on the numpy reference filter's own per-epoch records
of the same line: two codes for the backward pass, two filters for the forward one, one
model (docs/design.md §6).

The forward filter is closed-loop: after each update the mechanisation absorbs the
kinematic part of x (the correction c) and x restarts from zero there. The smoothed error
of epoch k+1 is therefore carried back in the frame the prediction from k knew, the
mechanisation before k+1's correction: x_s(k+1) + c(k+1)."""
import os

import numpy as np
import pytest

from conftest import ROOT, run_gis
from gisref.csvio import read_csv
from gisref import filter as gf
from gisref.__main__ import inputs


def _forward(stream, cfg):
    """The reference filter over the line, keeping what a smoother needs of each epoch."""
    flt = gf.Filter(cfg)
    recs = []
    for inp in inputs(stream):
        status, out = flt.step(inp)
        assert status == gf.OK
        init = bool(out["flags"] & gf.FLAG_INIT)
        recs.append(dict(x=flt.x.copy(), p=flt.P.copy(), init=init, c=flt.correction.copy(),
                         phi=None if init else flt.last_phi.copy(),
                         q=None if init else 0.5 * (flt.last_q + flt.last_q.T)))
    return recs, np.flatnonzero(flt.act)


def _tied(ps, g3, f3):
    """σ of g3 given f3 from a covariance: √(P_gg − P_gf²/P_ff) (docs/design.md §6)."""
    return np.sqrt(max(ps[g3, g3] - ps[g3, f3] ** 2 / ps[f3, f3], 0.0))


def _rts(recs, act, use_corrections=True, tied=None):
    """Textbook RTS on the active states: C = P Φᵀ P_p⁻¹, x_s = x + C (x_s' − Φ x),
    P_s = P + C (P_s' − P_p) Cᵀ, with x_s' in the pre-correction frame of k+1. With a list
    as tied, σ given f3 of every epoch is appended to it."""
    g3 = int(np.flatnonzero(act == gf.model.G3)[0])
    f3 = int(np.flatnonzero(act == gf.model.F3)[0])
    kin = act < 6
    n = len(recs)
    xs = recs[-1]["x"][act]
    ps = recs[-1]["p"][np.ix_(act, act)]
    out = np.empty(n)
    sig = np.empty(n)
    sig_tied = np.empty(n)
    out[-1], sig[-1], sig_tied[-1] = xs[g3], np.sqrt(ps[g3, g3]), _tied(ps, g3, f3)
    for k in range(n - 2, -1, -1):
        cur, nxt = recs[k], recs[k + 1]
        x = cur["x"][act]
        p = cur["p"][np.ix_(act, act)]
        if nxt["init"]:
            xs, ps = x, p  # a restart: no link to the next segment
        else:
            f = nxt["phi"][np.ix_(act, act)]
            pp = f @ p @ f.T + nxt["q"][np.ix_(act, act)]
            gain = np.linalg.solve(pp, f @ p).T
            c = np.zeros(act.size)
            if use_corrections:
                c[kin] = nxt["c"][act[kin]]
            xs = x + gain @ (xs + c - f @ x)
            ps = p + gain @ (ps - pp) @ gain.T
        out[k], sig[k], sig_tied[k] = xs[g3], np.sqrt(max(ps[g3, g3], 0.0)), _tied(ps, g3, f3)
    if tied is not None:
        tied.extend(sig_tied)
    return out, sig


@pytest.fixture(scope="module")
def flight_line(gis_bin, paper_line, tmp_path_factory):
    d = tmp_path_factory.mktemp("rts")
    r = run_gis(gis_bin, "run", str(paper_line / "stream.csv"), "-o", str(d / "est.csv"),
                "--smooth", "--profile", "flight")
    assert r.returncode == 0, r.stderr
    # host/configs/flight.ini is the reference's defaults (align_s 60, a random walk of
    # 7e-13 (m/s²)²/m); its slope key belongs to the second-order model, unused there
    cfg = gf.Config(scheme="dalembert-2d")
    recs, act = _forward(read_csv(str(paper_line / "stream.csv")), cfg)
    return read_csv(str(d / "est.csv")), recs, act


def test_host_smoother_equals_a_numpy_rts_on_the_reference_filter(flight_line):
    """To 1e-7 of the smoothed σ: the two forward filters may differ by up to 1e-9 of the
    states' scale on any machine (the fixture check's tolerance), which the backward pass
    carries through gains of order 1; measured here 9e-12 (σ: 2e-13)."""
    est, recs, act = flight_line
    tied = []
    g3, sig = _rts(recs, act, tied=tied)
    assert np.max(np.abs(est["g3_rts"] - g3) / sig) < 1e-7
    assert np.max(np.abs(est["g3_rts_sigma"] - sig) / sig) < 1e-7
    # σ given f3, a difference of near variances: held as a variance at σ²'s scale (the
    # paper's f3 prior, 0.1 mGal, makes it 0.1-1 % below σ, far beyond the tolerance)
    tied = np.array(tied)
    assert np.max(np.abs(est["g3_rts_sigma_tied"] ** 2 - tied ** 2) / sig ** 2) < 1e-7
    assert np.min(1.0 - tied / sig) > 1e-5
    # and the smoother is not the filter: it moves g3 by a good fraction of its σ
    assert np.max(np.abs(est["g3_rts"] - est["g3"]) / sig) > 0.5


def test_the_closed_loop_corrections_matter(flight_line):
    """The same RTS without carrying the corrections into the next epoch's frame misses
    the host's result (measured 5e-3 σ): the comparison above would catch a smoother that
    ignored them."""
    est, recs, act = flight_line
    g3, sig = _rts(recs, act, use_corrections=False)
    assert np.max(np.abs(est["g3_rts"] - g3) / sig) > 1e-3


def test_the_smoother_across_restarts_and_its_segments_equals_the_numpy_rts(gis_bin, tmp_path):
    """The backward pass re-runs the line in segments of 4 096 epochs from checkpoints
    (host/post/smoother.h). Two gaps longer than dt_max (10 s) restart the filter: one
    inside the second segment, one whose first epoch after the gap is a segment's first.
    The reference is the numpy RTS above over the reference filter run afresh on each
    piece (a restart is a new filter), so segmenting, the checkpoints and the restart links
    are all held to an independent code; the tolerance is the one above (1e-7 of σ)."""
    d = tmp_path
    r = run_gis(gis_bin, "sim", os.path.join(ROOT, "host", "scenarios", "paper.ini"), "-o", str(d),
                "--seed", "6")
    assert r.returncode == 0, r.stderr
    lines = open(d / "stream.csv").read().splitlines(keepends=True)
    head = [ln for ln in lines if ln.startswith("#")]
    names = lines[len(head)]
    rows = lines[len(head) + 1:]
    # 10 Hz: drop 200 rows (20 s) twice; the second gap ends where row 8 192 begins
    kept = rows[:5000] + rows[5200:8392] + rows[8592:12000]
    assert kept[8192] is rows[8592]
    (d / "gaps.csv").write_text("".join(head) + names + "".join(kept))
    r = run_gis(gis_bin, "run", str(d / "gaps.csv"), "-o", str(d / "est.csv"), "--smooth",
                "--profile", "flight")
    assert r.returncode == 0, r.stderr
    assert "2 restarts" in r.stderr, r.stderr
    est = read_csv(str(d / "est.csv"))
    st = read_csv(str(d / "gaps.csv"))
    cfg = gf.Config(scheme="dalembert-2d")
    got_g3, got_sig = [], []
    for a, b in ((0, 5000), (5000, 8192), (8192, len(kept))):
        piece = {k: v[a:b] for k, v in st.items()}
        recs, act = _forward(piece, cfg)
        g3, sig = _rts(recs, act)
        got_g3.append(g3)
        got_sig.append(sig)
    g3, sig = np.concatenate(got_g3), np.concatenate(got_sig)
    assert np.all(est["flags"][[0, 5000, 8192]].astype(int) & 32)
    assert np.max(np.abs(est["g3_rts"] - g3) / sig) < 1e-7
    assert np.max(np.abs(est["g3_rts_sigma"] - sig) / sig) < 1e-7


def test_the_replay_gives_the_filter_the_line_as_read(gis_bin, tmp_path):
    """--smooth runs its final pass over the packed replay of the parsed line (stream_rows.h),
    without it the flight profile reads the files directly: the forward columns of the two
    runs must be equal to the last digit. The line flies a navigation-grade IMU, so its
    datasheet turns the GNSS horizontal velocity update on, and a fix every epoch's r_sigma,
    rates and flags all reach the filter through the replay: a field lost or moved in its
    packing changes g3 here."""
    scn = tmp_path / "line.ini"
    scn.write_text("[scenario]\nduration = 300\nimu_rate = 20\ngnss_rate = 5\nseed = 5\n"
                   "[trajectory]\nlat = 52\nalt = -9700\n[imu]\ngrade = navigation\n"
                   "[solution]\nrate = 5\nimu_time = gps-week-seconds\npos_time = week\n")
    d = tmp_path / "sim"
    r = run_gis(gis_bin, "sim", str(scn), "-o", str(d))
    assert r.returncode == 0, r.stderr
    rows = []
    for extra in ((), ("--smooth",)):
        out = tmp_path / f"e{len(extra)}.csv"
        r = run_gis(gis_bin, "run", str(d / "imu.csv"), "--gnss", str(d / "gnss.pos"),
                    "--profile", "flight", "-o", str(out), *extra)
        assert r.returncode == 0, r.stderr
        assert "gnss_vh_sigma = 0.05 m/s" in r.stderr, "no GNSS velocity update: nothing tested"
        rows.append(read_csv(str(out)))
    direct, replayed = rows
    for col in direct:
        assert np.array_equal(direct[col], replayed[col], equal_nan=True), col
