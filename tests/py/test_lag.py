"""The fixed-lag smoother of g3 in the numpy reference (tools/gisref/lag.py, docs/design.md
§6b) against the Rauch–Tung–Striebel smoother of tests/py/test_rts.py on the reference
filter's records: the snapshots carried forward are, at every moment, the fixed-interval
smoothed g3 of their epochs from the data so far. Two codes: an augmented state carried
forward, a backward pass over stored records."""
import numpy as np
import pytest

from conftest import run_gis
from gisref import filter as gf
from gisref.__main__ import inputs
from gisref.csvio import read_csv
from gisref.lag import LagFilter
from test_rts import _forward, _rts

EPOCHS = 6000  # 600 s of the paper's 10 Hz stream: a line to hold two smoothers to
SPACING_S = 5.0  # s between snapshots: every 50th epoch of the 10 Hz stream
EVERY = 50


@pytest.fixture(scope="module")
def stream(paper_line):
    st = read_csv(str(paper_line / "stream.csv"))
    return {k: v[:EPOCHS] for k, v in st.items()}


def _lagged(piece, lag_s, spacing_s=SPACING_S):
    flt = LagFilter(gf.Config(scheme="dalembert-2d"), lag_s=lag_s, spacing_s=spacing_s)
    given, longest = [], 0
    for inp in inputs(piece):
        status, out = flt.step(inp)
        assert status == gf.OK
        given += [(inp["t"],) + g for g in out["lagged"]]
        longest = max(longest, len(flt.window()))
    return flt, given, longest


def test_on_a_line_shorter_than_the_lag_it_is_the_fixed_interval_smoother(stream):
    """Every snapshot of the window against the RTS of the whole piece at its epoch, to
    1e-9 of the smoothed σ (the requirement; measured 2e-14: both are double-precision
    numpy in one process, the difference is rounding)."""
    flt, given, _ = _lagged(stream, 1e9)
    assert not given
    g3, sig = _rts(*_forward(stream, gf.Config(scheme="dalembert-2d")))
    win = flt.window()
    idx = np.arange(0, EPOCHS, EVERY)
    assert len(win) == idx.size
    z = np.array([w[1] for w in win])
    s = np.array([w[2] for w in win])
    assert np.max(np.abs(z - g3[idx]) / sig[idx]) < 1e-9
    assert np.max(np.abs(s - sig[idx]) / sig[idx]) < 1e-9
    # and a smoother, not the filter: the first snapshot moved from the filter's value of
    # its epoch by a good part of its σ
    first = _forward({k: v[:1] for k, v in stream.items()}, gf.Config(scheme="dalembert-2d"))[0]
    assert abs(z[0] - first[0]["x"][gf.model.G3]) > 0.1 * s[0]


def test_a_snapshot_given_out_is_the_smoother_of_the_data_until_then(stream):
    """With a 60 s lag the snapshot of t = 100 s is given out at 160 s: equal to the RTS of
    the piece cut at that epoch, at its own epoch (1e-9 of σ)."""
    _, given, _ = _lagged(stream, 60.0)
    t0 = stream["t"][0]
    t_out, t_snap, z, s, _s_tied = next(g for g in given if abs(g[1] - t0 - 100.0) < 1e-6)
    assert t_out - t_snap == pytest.approx(60.0, abs=1e-6)
    cut = int(np.searchsorted(stream["t"], t_out, side="right"))
    g3, sig = _rts(*_forward({k: v[:cut] for k, v in stream.items()},
                             gf.Config(scheme="dalembert-2d")))
    k = int(np.searchsorted(stream["t"], t_snap))
    assert abs(z - g3[k]) < 1e-9 * sig[k]
    assert abs(s - sig[k]) < 1e-9 * sig[k]


def test_the_window_is_bounded_by_the_lag(stream):
    """A 60 s lag with a snapshot every 5 s holds at most 60/5 snapshots after each epoch
    (the due one is given out before the new one is taken), whatever the line's length, and
    gives every snapshot out once, in order, one per epoch at its lag."""
    _, given, longest = _lagged(stream, 60.0)
    assert longest <= 12
    assert all(abs(g[0] - g[1] - 60.0) < 1e-6 for g in given)
    t_snaps = [g[1] for g in given]
    assert t_snaps == sorted(t_snaps) and len(set(t_snaps)) == len(t_snaps)
    assert len(given) == len(range(0, EPOCHS, EVERY)) - 12  # the last 60 s still in the window


# ---- the flight library's smoother through gis run --lag (firmware/src/gis_lag.c) ----------

def _cut(paper_line, tmp_path, seconds, gap_at=None, gap_s=12.0):
    """The first `seconds` of the paper stream; with gap_at (s) the rows from there to
    gap_at + gap_s dropped (beyond dt_max, 10 s: a restart)."""
    with open(paper_line / "stream.csv") as fh:
        lines = fh.read().splitlines(keepends=True)
    head = [ln for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if not ln.startswith("#")]
    t0 = float(body[1].split(",")[0])
    keep = [body[0]]
    for ln in body[1:]:
        t = float(ln.split(",", 1)[0]) - t0
        if t >= seconds:
            break
        if gap_at is not None and gap_at <= t < gap_at + gap_s:
            continue
        keep.append(ln)
    path = tmp_path / "stream.csv"
    path.write_text("".join(head + keep))
    return path


def test_gis_run_lag_on_a_line_shorter_than_the_lag_is_the_host_rts(gis_bin, paper_line, tmp_path):
    """A 250 s line with a 300 s lag: nothing reaches the lag, and the window given out at
    the end is the whole line's fixed-interval smoother at its snapshots, the host's RTS of
    the same run (host/post/smoother.c: stored records, a backward pass) to 1e-9 of σ.
    Two codes, one estimator: the flight library's carried snapshots and the host's
    backward pass (measured 1e-12: rounding of two orders of summation)."""
    stream = _cut(paper_line, tmp_path, 250.0)
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(stream), "-o", str(est), "--smooth", "--lag", "300",
                "--lag-spacing", "20")
    assert r.returncode == 0, r.stderr
    e = read_csv(str(est))
    rows = np.flatnonzero(np.isfinite(e["g3_lag"]))
    assert rows.size == 13  # t = 0, 20, ..., 240 s
    assert np.all(e["g3_lag_age"][rows] < 300.0)
    dev = np.abs(e["g3_lag"][rows] - e["g3_rts"][rows]) / e["g3_rts_sigma"][rows]
    assert np.max(dev) < 1e-9, dev
    assert np.max(np.abs(e["g3_lag_sigma"][rows] / e["g3_rts_sigma"][rows] - 1.0)) < 1e-9
    # and not the filter's own value there: the smoothing moved it
    assert np.max(np.abs(e["g3_lag"][rows] - e["g3"][rows]) / e["g3_rts_sigma"][rows]) > 0.1


def test_gis_run_lag_writes_each_estimate_at_its_epoch_with_its_age(gis_bin, paper_line, tmp_path):
    """600 s, lag 60 s every 10 s: a value at each 10th second's row, nan between, the age 60 s
    except for the last window (shorter, given at the end); the header says the lag."""
    stream = _cut(paper_line, tmp_path, 600.0)
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(stream), "-o", str(est), "--lag", "60")
    assert r.returncode == 0, r.stderr
    assert "fixed-lag smoother: 54 estimates of g3 given out 60 s after their epoch" in r.stderr
    e = read_csv(str(est))
    rows = np.flatnonzero(np.isfinite(e["g3_lag"]))
    t = e["t"] - e["t"][0]
    assert np.allclose(t[rows], np.arange(0.0, 600.0, 10.0), atol=1e-6)
    age = e["g3_lag_age"][rows]
    assert np.allclose(age[t[rows] < 540.0 - 1e-6], 60.0, atol=1e-6)
    assert np.allclose(age[t[rows] >= 540.0 - 1e-6], t[-1] - t[rows][t[rows] >= 540.0 - 1e-6], atol=1e-6)
    assert np.all(np.isnan(np.delete(e["g3_lag"], rows)))
    assert np.all(e["g3_lag_sigma"][rows] < e["g3_sigma"][rows])  # smoothed: below the filter's σ
    with open(est) as fh:
        head = "".join(ln for ln in fh if ln.startswith("#"))
    assert "(gis_lag) 60 s later" in head and "one\n#" in head and "snapshot every 10 s" in head


def test_gis_run_lag_across_a_restart_gives_the_stretch_out_early(gis_bin, paper_line, tmp_path):
    """A 12 s gap (beyond dt_max, 10 s) at 300 s restarts the filter: the snapshots of the
    stretch before it not yet given out (240 ... 290 s) are final and drain one per epoch
    from the restart's first epoch (312 s) on; none is lost, none is moved by the new
    stretch (its smoothing is that of the data before the gap)."""
    stream = _cut(paper_line, tmp_path, 600.0, gap_at=300.0)
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(stream), "-o", str(est), "--lag", "60")
    assert r.returncode == 0, r.stderr
    assert "1 restarts" in r.stderr
    e = read_csv(str(est))
    t = e["t"] - e["t"][0]
    rows = np.flatnonzero(np.isfinite(e["g3_lag"]))
    before = rows[t[rows] < 300.0]
    assert np.allclose(t[before], np.arange(0.0, 300.0, 10.0), atol=1e-6)
    closed = before[t[before] >= 240.0 - 1e-6]
    given_at = 312.0 + 0.1 * np.arange(closed.size)
    assert np.allclose(e["g3_lag_age"][closed], given_at - t[closed], atol=1e-6)
    # the same values as a run that ends at the gap (the window then given out at its end)
    est2 = tmp_path / "est2.csv"
    r = run_gis(gis_bin, "run", str(_cut(paper_line, tmp_path, 300.0)), "-o", str(est2), "--lag", "60")
    assert r.returncode == 0, r.stderr
    e2 = read_csv(str(est2))
    assert np.array_equal(e2["g3_lag"][before], e["g3_lag"][before])


def test_gis_run_lag_refuses_what_the_library_cannot_hold(gis_bin, paper_line, tmp_path):
    stream = _cut(paper_line, tmp_path, 60.0)
    r = run_gis(gis_bin, "run", str(stream), "-o", str(tmp_path / "e.csv"), "--lag", "120",
                "--lag-spacing", "1")
    assert r.returncode == 1
    assert "needs 121 snapshots" in r.stderr and "--lag-spacing of at least 8 s" in r.stderr
    assert not (tmp_path / "e.csv").exists()
    r = run_gis(gis_bin, "run", str(stream), "-o", str(tmp_path / "e.csv"), "--lag-spacing", "5")
    assert r.returncode == 2 and "--lag-spacing needs --lag" in r.stderr
    r = run_gis(gis_bin, "run", str(stream), "-o", str(tmp_path / "e.csv"), "--lag", "-3")
    assert r.returncode == 2


def test_config_out_is_the_configuration_of_the_next_line(gis_bin, paper_line, tmp_path):
    """gis run --smooth --config-out: every key the line ran with, its auto key as chosen
    on it, as a --config file; the next line run with it (on board: no --smooth) runs
    exactly that configuration, with nothing left to tune."""
    stream = _cut(paper_line, tmp_path, 600.0)
    est, nxt = tmp_path / "est.csv", tmp_path / "next.ini"
    r = run_gis(gis_bin, "run", str(stream), "-o", str(est), "--smooth", "--config-out", str(nxt))
    assert r.returncode == 0, r.stderr
    text = nxt.read_text()
    assert text.startswith("; ") and "model = second_order" in text
    tuned = next(ln for ln in open(est) if ln.startswith("# tuned:")).split("=")[1].split()[0]
    psd = next(ln for ln in text.splitlines() if ln.startswith("g3_slope_psd_per_m3"))
    assert abs(float(psd.split("=")[1].split(";")[0]) / float(tuned) - 1.0) < 1e-5
    est2 = tmp_path / "est2.csv"
    r = run_gis(gis_bin, "run", str(stream), "-o", str(est2), "--lag", "60", "--config", str(nxt))
    assert r.returncode == 0, r.stderr
    assert "by the innovation likelihood" not in r.stderr

    def keys(lines):
        return [ln.split(";")[0].strip() for ln in lines if ln.strip() and not ln.startswith(";")]
    ran = [ln[len("# config: "):] for ln in open(est2) if ln.startswith("# config: ")]
    assert keys(ran) == keys(text.splitlines())
    # a path that cannot be written stops the run before any output
    r = run_gis(gis_bin, "run", str(stream), "-o", str(tmp_path / "e3.csv"), "--config-out",
                str(tmp_path / "no" / "such" / "dir.ini"))
    assert r.returncode == 1 and "dir.ini" in r.stderr
    assert not (tmp_path / "e3.csv").exists()
