"""`gis run --qc TARGET`: the line's verdict from the flight filter's own statistics
(README "Quality control of a line"), on a 600 s navigation-grade platform line with
faults injected one at a time: a frozen IMU, a GNSS outage, a float interval. Each must
turn the verdict to RE-FLY, naming its cause, and the clean line must stay GOOD; the
verdict goes to stderr and to the output's header, and changes no row."""
import os
import re

import pytest

from conftest import ROOT, run_gis
from gisref.csvio import read_csv

SCEN = os.path.join(ROOT, "host", "scenarios")


@pytest.fixture(scope="module")
def line(gis_bin, tmp_path_factory):
    d = tmp_path_factory.mktemp("qc")
    lines = []
    with open(os.path.join(SCEN, "strapdown_fresh_north.ini")) as fh:
        text = fh.read().splitlines()
    for ln in text:
        key = ln.split("=")[0].strip()
        if key in ("gaps", "jumps", "float"):
            continue  # the faults are injected here, one at a time
        lines.append("duration = 600" if key == "duration" else ln)
    (d / "line.ini").write_text("\n".join(lines) + "\n")
    r = run_gis(gis_bin, "sim", str(d / "line.ini"), "-o", str(d / "sim"))
    assert r.returncode == 0, r.stderr
    return d / "sim"


def _split(path):
    with open(path) as fh:
        text = fh.read().splitlines(keepends=True)
    head = [ln for ln in text if ln.startswith(("#", "%"))]
    body = [ln for ln in text if not ln.startswith(("#", "%"))]
    return head, body


def _edit_imu(src, dst, t_from, t_to):
    """The IMU frozen over [t_from, t_to) s from its start: every row repeats the values of
    the first row of the interval (a logger that stopped updating its buffer)."""
    head, body = _split(src)
    t0 = float(body[1].split(",")[0])  # body[0] is the column line
    out, frozen = [body[0]], None
    for ln in body[1:]:
        f = ln.rstrip("\n").split(",")
        if t_from <= float(f[0]) - t0 < t_to:
            frozen = frozen or f[1:]
            ln = ",".join([f[0]] + frozen) + "\n"
        out.append(ln)
    dst.write_text("".join(head + out))
    return dst


def _edit_pos(src, dst, fn):
    """The solution with fn(row, k) applied to its k-th data row (None drops it)."""
    head, body = _split(src)
    out = [r for r in (fn(ln, k) for k, ln in enumerate(body)) if r is not None]
    dst.write_text("".join(head + out))
    return dst


def _qc(gis_bin, imu, pos, est, target="1", *extra):
    r = run_gis(gis_bin, "run", str(imu), "--gnss", str(pos), "-o", str(est), "--qc", target,
                *extra)
    assert r.returncode == 0, r.stderr
    verdict = next(ln for ln in r.stderr.splitlines() if ln.startswith("gis run: qc: "))
    return r, verdict[len("gis run: qc: "):]


def test_a_clean_line_is_good_and_the_verdict_is_in_the_header(gis_bin, line, tmp_path):
    """GOOD, the same text as the header's last comment line, before the column line, and
    every row as without --qc (the header is written once the verdict is known)."""
    est = tmp_path / "e.csv"
    _r, verdict = _qc(gis_bin, line / "imu_ref.csv", line / "gnss_imu.pos", est)
    assert verdict.startswith("GOOD |"), verdict
    head, body = _split(est)
    assert head[-1] == f"# qc: {verdict}\n"
    plain = tmp_path / "plain.csv"
    r = run_gis(gis_bin, "run", str(line / "imu_ref.csv"), "--gnss", str(line / "gnss_imu.pos"),
                "-o", str(plain))
    assert r.returncode == 0, r.stderr
    assert _split(plain)[1] == body


def test_the_verdict_survives_the_smoothed_merge(gis_bin, line, tmp_path):
    est = tmp_path / "e.csv"
    _r, verdict = _qc(gis_bin, line / "imu_ref.csv", line / "gnss_imu.pos", est, "1", "--smooth")
    head, body = _split(est)
    assert head[-1] == f"# qc: {verdict}\n"
    assert "g3_rts" in body[0]


def test_with_lag_the_lagged_sigma_is_judged_against_the_target(gis_bin, line, tmp_path):
    """--lag 60: the mean σ given f3 (the line's offset apart) of the dg given out at the full
    lag is judged: a target below it turns the clean line to RE-FLY naming it, a target above
    it leaves it GOOD; the mean is that of the dg_lag_sigma_tied column at those rows, and
    far below the whole σ's, which the line's offset (the accelerometer bias) sets."""
    from gisref.csvio import read_csv
    est = tmp_path / "e.csv"
    _r, verdict = _qc(gis_bin, line / "imu_ref.csv", line / "gnss_imu.pos", est, "1000", "--lag", "60")
    assert verdict.startswith("GOOD |") and "(judged)" in verdict, verdict
    e = read_csv(str(est))
    rows = e["g3_lag_age"] >= 60.0 - 1e-6
    mean = float(e["dg_lag_sigma_tied"][rows].mean())
    assert mean < 0.2 * float(e["dg_lag_sigma"][rows].mean())
    m = re.search(r"sigma of dg lagged 60 s, the line's offset apart \(mean of (\d+)\) "
                  r"([\d.e+-]+) mGal", verdict)
    assert m and int(m.group(1)) == rows.sum() and abs(float(m.group(2)) / mean - 1) < 1e-2, verdict
    _r, verdict = _qc(gis_bin, line / "imu_ref.csv", line / "gnss_imu.pos", est, f"{0.5 * mean:.6g}",
                      "--lag", "60")
    assert verdict.startswith("RE-FLY: sigma of the lagged dg (the line's offset apart)"), verdict


def test_a_frozen_imu_turns_the_verdict(gis_bin, line, tmp_path):
    """10 s of a frozen IMU at 300 s: the radius's innovations run away (a third of the
    updates gated, measured), and the filter goes 100 s without an update."""
    imu = _edit_imu(line / "imu_ref.csv", tmp_path / "frozen.csv", 300.0, 310.0)
    _r, verdict = _qc(gis_bin, imu, line / "gnss_imu.pos", tmp_path / "e.csv")
    assert verdict.startswith("RE-FLY:"), verdict
    assert "of the updates gated" in verdict.split("|")[0]


def test_a_gnss_outage_turns_the_verdict(gis_bin, line, tmp_path):
    """90 s without fixes (the 2 Hz solution's rows 600-779), over the 30 s limit."""
    pos = _edit_pos(line / "gnss_imu.pos", tmp_path / "gap.pos",
                    lambda ln, k: None if 600 <= k < 780 else ln)
    _r, verdict = _qc(gis_bin, line / "imu_ref.csv", pos, tmp_path / "e.csv")
    assert verdict.startswith("RE-FLY:"), verdict
    m = re.search(r"(\d+) s without a GNSS update from t = (\d+) s", verdict)
    assert m and 89 <= int(m.group(1)) <= 92 and int(m.group(2)) == 300, verdict


def test_a_float_interval_turns_the_verdict(gis_bin, line, tmp_path):
    """200 s of float fixes (Q = 2, rows 400-799): a third of the fixes, over the 5 %."""
    def to_float(ln, k):
        if 400 <= k < 800:
            f = ln.split()
            assert f[5] == "1", ln  # the column of Q in RTKLIB's calendar-time form
            return re.sub(r"^((?:\S+\s+){5})1(\s)", r"\g<1>2\2", ln)
        return ln
    pos = _edit_pos(line / "gnss_imu.pos", tmp_path / "float.pos", to_float)
    _r, verdict = _qc(gis_bin, line / "imu_ref.csv", pos, tmp_path / "e.csv")
    assert verdict.startswith("RE-FLY:"), verdict
    assert "33.3 % float fixes" in verdict.split("|")[0], verdict


def test_a_target_that_is_not_a_positive_number_is_refused(gis_bin, line, tmp_path):
    est = tmp_path / "e.csv"
    for bad in ("0", "-1", "x"):
        r = run_gis(gis_bin, "run", str(line / "imu_ref.csv"), "--gnss", str(line / "gnss_imu.pos"),
                    "-o", str(est), "--qc", bad)
        assert r.returncode == 2 and "--qc" in r.stderr, r.stderr
        assert not est.exists()
