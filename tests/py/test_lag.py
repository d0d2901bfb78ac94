"""The fixed-lag smoother of g3 in the numpy reference (tools/gisref/lag.py, docs/design.md
§6b) against the Rauch–Tung–Striebel smoother of tests/py/test_rts.py on the reference
filter's records: the snapshots carried forward are, at every moment, the fixed-interval
smoothed g3 of their epochs from the data so far. Two codes: an augmented state carried
forward, a backward pass over stored records."""
import numpy as np
import pytest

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
    t_out, t_snap, z, s = next(g for g in given if abs(g[1] - t0 - 100.0) < 1e-6)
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
