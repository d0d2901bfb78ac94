"""`gis run IMU.csv --gnss SOLUTION`: the RTKLIB .pos and gis-gnss/1 readers on
hand-written variants of a simulated solution, the refusal of other time and height
systems, the time bases, and the output columns in the field's convention."""
import math
import os

import numpy as np
import pytest

from conftest import run_gis
from gistools import realistic
from gisref.csvio import read_csv

SCENARIO = """
[scenario]
duration = 240
imu_rate = 10
gnss_rate = 1
seed = 5
[trajectory]
lat = 45
alt = -9700
[solution]
rate = 2
imu_time = {imu_time}
pos_time = {pos_time}
"""


def _sim(gis_bin, d, imu_time="gps-week-seconds", pos_time="calendar", extra=""):
    os.makedirs(d, exist_ok=True)
    scn = os.path.join(d, "line.ini")
    with open(scn, "w") as fh:
        fh.write(SCENARIO.format(imu_time=imu_time, pos_time=pos_time) + extra)
    r = run_gis(gis_bin, "sim", scn, "-o", d)
    assert r.returncode == 0, r.stderr
    return os.path.join(d, "imu.csv"), os.path.join(d, "gnss.pos")


@pytest.fixture(scope="module")
def line(gis_bin, tmp_path_factory):
    d = str(tmp_path_factory.mktemp("gnss"))
    imu, pos = _sim(gis_bin, d)
    return d, imu, pos


def _edit(src, dst, fn):
    with open(src) as fh:
        lines = fh.read().splitlines(keepends=True)
    with open(dst, "w") as fh:
        fh.write("".join(fn(lines)))
    return dst


def _data_index(lines, k):
    """Index of the k-th data line (not starting with %)."""
    idx = [i for i, ln in enumerate(lines) if not ln.startswith("%")]
    return idx[k]


def _set_field(lines, j, col, value):
    """Field col (0-based, blank-separated) of the j-th data line set to value."""
    k = _data_index(lines, j)
    f = lines[k].split()
    f[col] = value
    lines[k] = " ".join(f) + "\n"
    return lines


def _run(gis_bin, imu, sol, out, *extra):
    return run_gis(gis_bin, "run", imu, "--gnss", sol, "-o", out, *extra)


def test_a_simulated_solution_runs_and_writes_the_field_convention(gis_bin, line, tmp_path):
    d, imu, pos = line
    out = str(tmp_path / "est.csv")
    r = _run(gis_bin, imu, pos, out)
    assert r.returncode == 0, r.stderr
    assert "fix/PPP used" in r.stderr
    est = read_csv(out)
    for c in ("lat_gd", "lon", "h", "dg_ref", "dg", "dg_sigma"):
        assert c in est
    text = open(out).read()
    assert "positive where" in text and "mGal" in text
    ok = np.isfinite(est["g3"])
    # dg = dg_ref - 1e5 g3 (mGal), row by row
    np.testing.assert_allclose(est["dg"][ok], est["dg_ref"][ok] - 1e5 * est["g3"][ok], atol=1e-9)
    # the output's t is the IMU file's own t (week seconds), digit for digit
    imu_t = [ln.split(",")[0] for ln in open(imu) if ln[0].isdigit()]
    est_t = [ln.split(",")[0] for ln in open(out) if ln[0].isdigit()]
    assert imu_t == est_t


def test_week_tow_and_calendar_times_give_the_same_estimate(gis_bin, tmp_path):
    a_imu, a_pos = _sim(gis_bin, str(tmp_path / "cal"), pos_time="calendar")
    b_imu, b_pos = _sim(gis_bin, str(tmp_path / "week"), pos_time="week")
    assert "/" in open(a_pos).read().splitlines()[-1] and "/" not in open(b_pos).read().splitlines()[-1]
    ra = _run(gis_bin, a_imu, a_pos, str(tmp_path / "a.csv"))
    rb = _run(gis_bin, a_imu, b_pos, str(tmp_path / "b.csv"))
    assert ra.returncode == 0 and rb.returncode == 0, ra.stderr + rb.stderr
    a, b = read_csv(str(tmp_path / "a.csv")), read_csv(str(tmp_path / "b.csv"))
    np.testing.assert_array_equal(a["g3"], b["g3"])


def test_gps_seconds_and_week_seconds_time_bases_give_the_same_estimate(gis_bin, tmp_path):
    """GPS seconds since 1980 (1.4e9 s) keep only 2.4e-7 s in a double; the run subtracts
    the whole seconds of the first epoch from the text before the library sees t, so the
    two bases give the same estimate (required: 1e-12 relative; measured: identical)."""
    a_imu, a_pos = _sim(gis_bin, str(tmp_path / "ws"), imu_time="gps-week-seconds")
    b_imu, b_pos = _sim(gis_bin, str(tmp_path / "gs"), imu_time="gps-seconds")
    assert float(next(ln for ln in open(b_imu) if ln[0].isdigit()).split(",")[0]) > 1e9
    for imu, pos, out in ((a_imu, a_pos, "a.csv"), (b_imu, b_pos, "b.csv")):
        r = _run(gis_bin, imu, pos, str(tmp_path / out), "--smooth")
        assert r.returncode == 0, r.stderr
    a, b = read_csv(str(tmp_path / "a.csv")), read_csv(str(tmp_path / "b.csv"))
    for c in ("g3", "g3_sigma", "g3_rts", "dg"):
        ok = np.isfinite(a[c])
        scale = np.max(np.abs(a[c][ok]))
        assert np.max(np.abs(a[c][ok] - b[c][ok])) <= 1e-12 * scale, c


def test_gis_gnss_csv_form_is_accepted(gis_bin, line, tmp_path):
    d, imu, pos = line
    # the .pos in the IMU's own time base: week seconds, from the calendar via numpy
    p = realistic.read_pos(pos)
    offset, _t0 = realistic.imu_time_origin(imu)
    csv = tmp_path / "gnss.csv"
    with open(csv, "w") as fh:
        fh.write("# format=gis-gnss/1\n# t s (IMU time base), lat lon deg geodetic, h m ellipsoidal, sd_h m\n")
        fh.write("t,lat,lon,h,sd_h\n")
        for k in range(p["t"].size):
            fh.write(f"{p['t'][k] - offset:.3f},{p['lat'][k]:.9f},{p['lon'][k]:.9f},{p['h'][k]:.4f},{p['sdu'][k]}\n")
    r1 = _run(gis_bin, imu, str(csv), str(tmp_path / "c.csv"))
    r2 = _run(gis_bin, imu, pos, str(tmp_path / "p.csv"))
    assert r1.returncode == 0, r1.stderr
    a, b = read_csv(str(tmp_path / "c.csv")), read_csv(str(tmp_path / "p.csv"))
    np.testing.assert_allclose(a["g3"], b["g3"], rtol=0, atol=1e-12)


def test_extra_columns_after_height_are_found_by_name(gis_bin, line, tmp_path):
    d, imu, pos = line

    def add_velocity(lines):
        out = []
        for ln in lines:
            if ln.startswith("%  GPST"):
                ln = ln.rstrip("\n") + "   vn(m/s)   ve(m/s)   vu(m/s)\n"
            elif not ln.startswith("%"):
                ln = ln.rstrip("\n") + "   0.1000   0.2000   0.0000\n"
            out.append(ln)
        return out
    sol = _edit(pos, str(tmp_path / "vel.pos"), add_velocity)
    r = _run(gis_bin, imu, sol, str(tmp_path / "v.csv"))
    assert r.returncode == 0, r.stderr


def _expect_error(gis_bin, imu, sol, out, *words):
    r = _run(gis_bin, imu, sol, out)
    assert r.returncode == 1, r.stderr
    for w in words:
        assert w in r.stderr, r.stderr
    assert not os.path.exists(out), "no output may be left on error"
    assert not [f for f in os.listdir(os.path.dirname(out)) if f.startswith(os.path.basename(out))]
    return r.stderr


def test_a_truncated_line_is_an_error_with_its_line(gis_bin, line, tmp_path):
    d, imu, pos = line

    def cut(lines):
        k = _data_index(lines, 10)
        lines[k] = " ".join(lines[k].split()[:5]) + "\n"
        return lines
    sol = _edit(pos, str(tmp_path / "t.pos"), cut)
    k = _data_index(open(sol).read().splitlines(True), 10) + 1
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), f"t.pos:{k}:", "truncated")


def test_nan_in_a_position_is_an_error(gis_bin, line, tmp_path):
    d, imu, pos = line

    sol = _edit(pos, str(tmp_path / "n.pos"), lambda ls: _set_field(ls, 20, 4, "nan"))
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), "n.pos:", "not a finite number")


def test_an_unknown_quality_is_an_error(gis_bin, line, tmp_path):
    d, imu, pos = line

    sol = _edit(pos, str(tmp_path / "q.pos"), lambda ls: _set_field(ls, 30, 5, "7"))
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), "q.pos:", "quality Q '7'")


def test_time_going_back_is_an_error(gis_bin, line, tmp_path):
    d, imu, pos = line

    def swap(lines):
        a, b = _data_index(lines, 40), _data_index(lines, 41)
        lines[a], lines[b] = lines[b], lines[a]
        return lines
    sol = _edit(pos, str(tmp_path / "b.pos"), swap)
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), "b.pos:", "goes back")


@pytest.mark.parametrize("old,new,words", [
    ("%  GPST", "%  UTC ", ["UTC", "GPST is required"]),
    ("WGS84/ellipsoidal", "WGS84/geodetic", ["geoid"]),
    ("latitude(deg) longitude(deg)  height(m)", "x-ecef(m)     y-ecef(m)       z-ecef(m)", ["ECEF"]),
])
def test_other_time_height_or_position_systems_are_refused_by_name(gis_bin, line, tmp_path, old, new, words):
    d, imu, pos = line
    sol = _edit(pos, str(tmp_path / "x.pos"), lambda ls: [ln.replace(old, new) if ln.startswith("%") else ln for ln in ls])
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), *words)


def test_an_imu_log_without_a_time_base_is_refused_for_a_pos_file(gis_bin, line, tmp_path):
    d, imu, pos = line
    bare = _edit(imu, str(tmp_path / "imu.csv"), lambda ls: [ln for ln in ls if not ln.startswith("# time=")])
    _expect_error(gis_bin, bare, pos, str(tmp_path / "o.csv"), "time base", "gps-week-seconds")


def test_gnss_columns_in_the_stream_and_a_solution_are_refused(gis_bin, line, tmp_path):
    d, imu, pos = line
    _expect_error(gis_bin, os.path.join(d, "stream.csv"), pos, str(tmp_path / "o.csv"), "one GNSS source")


def test_float_and_poor_fixes_follow_the_quality_policy(gis_bin, line, tmp_path):
    d, imu, pos = line

    def degrade(lines):
        for j, q in ((50, "2"), (51, "2"), (60, "5"), (61, "4")):
            _set_field(lines, j, 5, q)
        return _set_field(lines, 70, 9, "0.9000")   # sdu above the 0.5 m default
    sol = _edit(pos, str(tmp_path / "q.pos"), degrade)
    r = _run(gis_bin, imu, sol, str(tmp_path / "o.csv"))
    assert r.returncode == 0, r.stderr
    assert "2 float down-weighted, 2 rejected (Q 3-5), 1 rejected (sdu > 0.5 m)" in r.stderr
    # the one other line allowed is the innovations' verdict on the flight profile's
    # configuration, which gates half of this short line's fixes (gis/gis_qc.h)
    other = [ln for ln in r.stderr.strip().splitlines()
             if not ln.startswith("gis run: warning: the innovations contradict")]
    assert len(other) == 1, "one summary line"


def test_gis_post_after_gnss_keeps_gps_seconds_and_writes_dg(gis_bin, tmp_path):
    imu, pos = _sim(gis_bin, str(tmp_path / "gs"), imu_time="gps-seconds")
    est, final = str(tmp_path / "est.csv"), str(tmp_path / "final.csv")
    assert _run(gis_bin, imu, pos, est, "--smooth").returncode == 0
    r = run_gis(gis_bin, "post", est, "-o", final)
    assert r.returncode == 0, r.stderr
    e, f = read_csv(est), read_csv(final)
    assert "dg" in f and "dg_sigma" in f
    ok = np.isfinite(f["g3"])
    # the default method is the smoother: its dg is the run's dg_rts
    np.testing.assert_allclose(f["dg"][ok], e["dg_rts"][ok], rtol=0, atol=1e-9)
    np.testing.assert_allclose(f["dg_sigma"][ok], e["dg_rts_sigma"][ok], rtol=1e-12)
    # and its sigma given f3, what a survey weighs by (dg_rts_sigma_tied)
    np.testing.assert_allclose(f["dg_sigma_tied"][ok], e["dg_rts_sigma_tied"][ok], rtol=1e-12)
    assert np.all(f["dg_sigma_tied"][ok] <= f["dg_sigma"][ok])
    t_est = [ln.split(",")[0] for ln in open(est) if ln[0].isdigit()]
    t_fin = [ln.split(",")[0] for ln in open(final) if ln[0].isdigit()]
    assert t_est == t_fin and float(t_fin[0]) > 1e9


def _imu_rows(lines):
    return [i for i, ln in enumerate(lines) if ln[:1].isdigit() or ln[:1] == "-"]


def test_a_wrong_week_is_refused_at_once_with_both_spans(gis_bin, line, tmp_path):
    d, imu, pos = line
    week = int(next(ln for ln in open(imu) if ln.startswith("# time=")).split("week=")[1])
    bad = _edit(imu, str(tmp_path / "imu.csv"),
                lambda ls: [ln.replace(f"week={week}", f"week={week + 1}") for ln in ls])
    err = _expect_error(gis_bin, bad, pos, str(tmp_path / "o.csv"), "no fix of the GNSS solution lies within",
                        f"GPS week {week} ", f"GPS week {week + 1} ", "week=")
    # both spans: first and last epoch of each, in week and seconds
    assert err.count("GPS week") == 4, err


def test_a_solution_covering_less_than_half_of_the_imu_span_is_refused(gis_bin, line, tmp_path):
    d, imu, pos = line

    def first_40_percent(lines):
        data = [i for i, ln in enumerate(lines) if not ln.startswith("%")]
        keep = set(data[: int(0.4 * len(data))])
        return [ln for i, ln in enumerate(lines) if ln.startswith("%") or i in keep]
    sol = _edit(pos, str(tmp_path / "short.pos"), first_40_percent)
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), "usable GNSS fixes cover", "less than 50 %",
                  "GPS week")


def test_fixes_before_and_after_the_imu_span_are_outside_and_never_applied(gis_bin, line, tmp_path):
    d, imu, pos = line
    lines = open(imu).read().splitlines(keepends=True)
    rows = _imu_rows(lines)
    t = [float(lines[i].split(",")[0]) for i in rows]
    # the IMU log cut to [t0 + 50.05 s, t_end - 50 s]: 2 Hz fixes at whole and half seconds
    lo, hi = t[0] + 50.05, t[-1] - 50.0
    keep = {i for i, v in zip(rows, t) if lo <= v <= hi}
    cut = _edit(imu, str(tmp_path / "imu.csv"), lambda ls: [ln for i, ln in enumerate(ls) if i not in rows or i in keep])
    out = str(tmp_path / "o.csv")
    r = _run(gis_bin, cut, pos, out)
    assert r.returncode == 0, r.stderr
    p = np.array([float(v) for v in t])
    fix_t = t[0] + 0.5 * np.arange(480)            # the solution: 480 fixes at 2 Hz
    n_before = int(np.count_nonzero(fix_t < lo))
    n_after = int(np.count_nonzero(fix_t > max(v for v in p if v <= hi)))
    assert f"{n_before + n_after} outside the IMU span" in r.stderr, r.stderr
    assert "0 superseded" in r.stderr, r.stderr
    est = read_csv(out)
    # the first epoch (50.1 s) has no fix at or after the previous epoch: no GNSS there
    assert int(est["flags"][0]) & 1 == 0


def test_no_usable_fix_is_an_error_with_the_count_of_every_class(gis_bin, line, tmp_path):
    d, imu, pos = line

    def spp(lines):
        return [ln if ln.startswith("%") else " ".join(ln.split()[:5] + ["5"] + ln.split()[6:]) + "\n"
                for ln in lines]
    sol = _edit(pos, str(tmp_path / "spp.pos"), spp)
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), "no usable GNSS fix", "480 rejected for quality Q 3-5",
                  "0 rejected for sdu", "0 outside")


def test_few_usable_fixes_warn_on_stderr_and_in_the_summary(gis_bin, line, tmp_path):
    d, imu, pos = line

    def mostly_spp(lines):
        out, k = [], 0
        for ln in lines:
            if not ln.startswith("%"):
                f = ln.split()
                if k % 12:
                    f[5] = "5"
                ln = " ".join(f) + "\n"
                k += 1
            out.append(ln)
        return out
    sol = _edit(pos, str(tmp_path / "few.pos"), mostly_spp)
    r = _run(gis_bin, imu, sol, str(tmp_path / "o.csv"))
    assert r.returncode == 0, r.stderr
    assert "warning: only 40 of the 480 GNSS fixes within the IMU span are usable (8.3 %)" in r.stderr
    assert "(warning: few usable fixes)" in r.stderr.strip().splitlines()[-1]


def test_a_week_rollover_inside_a_week_seconds_log_is_refused_by_name(gis_bin, line, tmp_path):
    d, imu, pos = line
    lines = open(imu).read().splitlines(keepends=True)
    rows = _imu_rows(lines)

    def roll(ls):
        for i in rows[1000:]:
            f = ls[i].split(",")
            f[0] = f"{float(f[0]) - 345000.0:.3f}"
            ls[i] = ",".join(f)
        return ls
    bad = _edit(imu, str(tmp_path / "imu.csv"), roll)
    _expect_error(gis_bin, bad, pos, str(tmp_path / "o.csv"), f"imu.csv:{rows[1000] + 1}:", "week rollover",
                  "continuing past 604800")


def test_dalembert_2d_with_a_gnss_solution_is_refused(gis_bin, line, tmp_path):
    d, imu, pos = line
    out = str(tmp_path / "o.csv")
    r = _run(gis_bin, imu, pos, out, "--scheme", "dalembert-2d")
    assert r.returncode == 2 and "rddot" in r.stderr and "radius-3d" in r.stderr, r.stderr
    assert not os.path.exists(out)
    cfg = tmp_path / "f.ini"
    cfg.write_text("[filter]\nscheme = dalembert-2d\n")
    r = _run(gis_bin, imu, pos, out, "--config", str(cfg))
    assert r.returncode == 1 and "rddot" in r.stderr and "f.ini" in r.stderr, r.stderr


def _to_commas(lines, spaced):
    """The blank-separated .pos as RTKLIB writes it with the field separator ',': the
    calendar time stays one field ("YYYY/MM/DD HH:MM:SS.SSS"); spaced keeps RTKLIB's
    right-aligned padding after each comma, else the fields are bare."""
    out = []
    for ln in lines:
        if ln.startswith("%  GPST"):
            names = ln[1:].split()
            ln = "%  " + f"{names[0]:<23}," + ",".join(f"{n:>14}" if spaced else n for n in names[1:]) + "\n"
        elif not ln.startswith("%"):
            f = ln.split()
            head = [f"{f[0]} {f[1]}"] if "/" in f[0] else [f[0], f[1]]
            ln = ",".join(head + [f"{v:>14}" if spaced else v for v in f[2:]]) + "\n"
        out.append(ln)
    return out


@pytest.mark.parametrize("spaced", [True, False], ids=["comma-space", "comma"])
@pytest.mark.parametrize("pos_time", ["calendar", "week"])
def test_rtklib_comma_separated_output_gives_the_blank_separated_estimate(gis_bin, tmp_path, spaced, pos_time):
    imu, pos = _sim(gis_bin, str(tmp_path / "s"), pos_time=pos_time)
    sol = _edit(pos, str(tmp_path / "c.pos"), lambda ls: _to_commas(ls, spaced))
    text = open(sol).read()
    assert ", latitude(deg)" not in text or spaced
    assert "latitude(deg),longitude(deg)" in text or spaced
    ra, rb = _run(gis_bin, imu, pos, str(tmp_path / "a.csv")), _run(gis_bin, imu, sol, str(tmp_path / "b.csv"))
    assert ra.returncode == 0 and rb.returncode == 0, ra.stderr + rb.stderr
    assert "480 fix/PPP used" in rb.stderr
    np.testing.assert_array_equal(read_csv(str(tmp_path / "a.csv"))["g3"], read_csv(str(tmp_path / "b.csv"))["g3"])


def test_the_rtklib_2_4_2_comma_example_is_read_as_decimal_degrees(gis_bin, line, tmp_path):
    """The header and row RTKLIB 2.4.2 writes with the field separator ','."""
    sol = tmp_path / "e.pos"
    sol.write_text(
        "% program   : RTKPOST ver.2.4.2\n"
        "%  GPST                , latitude(deg),longitude(deg), height(m),  Q, ns,  sdn(m),  sde(m),  sdu(m),"
        " sdne(m), sdeu(m), sdun(m),age(s), ratio\n"
        "2019/02/28 13:03:16.000, -25.929392083, -65.878133118, 1691.4933,  2,  6,  0.4894,  0.4527,  1.3187,"
        " -0.1698, -0.1257, -0.2275,-14.00,   1.2\n")
    d, imu, _pos = line
    r = _run(gis_bin, imu, str(sol), str(tmp_path / "o.csv"))
    # read (not refused as degrees-minutes-seconds), then refused for its time: 2019 is not
    # the simulated line's
    assert r.returncode == 1 and "degrees-minutes-seconds" not in r.stderr, r.stderr
    assert "no fix of the GNSS solution lies within" in r.stderr and "GPS week 2042" in r.stderr, r.stderr


def test_an_empty_field_in_a_comma_separated_line_is_an_error_with_its_column(gis_bin, line, tmp_path):
    d, imu, pos = line

    def hole(lines):
        lines = _to_commas(lines, False)
        k = _data_index(lines, 7)
        f = lines[k].split(",")
        f[4] = ""
        lines[k] = ",".join(f)
        return lines
    sol = _edit(pos, str(tmp_path / "h.pos"), hole)
    lines = open(sol).read().splitlines(True)
    k = _data_index(lines, 7)
    col = len(",".join(lines[k].split(",")[:5])) + 1
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), f"h.pos:{k + 1}:{col}:", "empty field")


def test_degrees_minutes_seconds_are_refused_in_the_comma_form_too(gis_bin, line, tmp_path):
    d, imu, pos = line

    def dms(lines):
        return [ln.replace("latitude(deg)", "latitude(d'\")") if ln.startswith("%  GPST") else ln
                for ln in _to_commas(lines, True)]
    sol = _edit(pos, str(tmp_path / "d.pos"), dms)
    _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), "degrees-minutes-seconds")


def _to_sow7(pos_path, dst):
    """The .pos as the seven-column seconds-of-week text of the KF-GINS and OB_GINS data
    sets: SOW, lat, lon (deg), h (m), sdN, sdE, sdU (m); returns the GPS week."""
    p = realistic.read_pos(pos_path)
    week = int(p["t"][0] // realistic.GPS_WEEK_S)
    sow = p["t"] - week * realistic.GPS_WEEK_S
    with open(dst, "w") as fh:
        for k in range(sow.size):
            fh.write(f"{sow[k]:14.3f} {p['lat'][k]:15.9f} {p['lon'][k]:15.9f} {p['h'][k]:10.4f}"
                     f" 0.0150 0.0150 {p['sdu'][k]:.4f}\n")
    return week



def test_a_seconds_of_week_text_is_refused_by_default_naming_the_accepted_forms(gis_bin, line, tmp_path):
    d, imu, pos = line
    sol = str(tmp_path / "gnss.txt")
    _to_sow7(pos, sol)
    err = _expect_error(gis_bin, imu, sol, str(tmp_path / "o.csv"), "gnss.txt:1:1:", "not a GNSS solution of a known form",
                        "RTKLIB .pos", "gis-gnss/1", "--gnss-format sow7 --week N")
    assert "header column" not in err


def test_a_seconds_of_week_text_is_read_with_gnss_format_sow7(gis_bin, line, tmp_path):
    d, imu, pos = line
    sol = str(tmp_path / "gnss.txt")
    week = _to_sow7(pos, sol)
    a, b = str(tmp_path / "a.csv"), str(tmp_path / "b.csv")
    ra = _run(gis_bin, imu, pos, a)
    rb = _run(gis_bin, imu, sol, b, "--gnss-format", "sow7", "--week", str(week))
    assert ra.returncode == 0 and rb.returncode == 0, ra.stderr + rb.stderr
    assert "sow7 text" in open(b).read(4000)
    # the text keeps the .pos's digits (1e-9 deg, 0.1 mm): the same estimate to rounding
    np.testing.assert_allclose(read_csv(a)["g3"], read_csv(b)["g3"], rtol=0, atol=1e-9)
    # a wrong week is caught by the span check
    rc = _run(gis_bin, imu, sol, str(tmp_path / "c.csv"), "--gnss-format", "sow7", "--week", str(week - 1))
    assert rc.returncode == 1 and "no fix of the GNSS solution lies within" in rc.stderr


@pytest.mark.parametrize("edit,words", [
    (lambda f: f[:6], ["6 fields", "7"]),
    (lambda f: f[:3] + ["x"] + f[4:], ["height 'x' is not a finite number"]),
    (lambda f: ["700000.000"] + f[1:], ["not in [0, 604800)"]),
])
def test_a_bad_sow7_line_is_an_error_with_line_column_and_reason(gis_bin, line, tmp_path, edit, words):
    d, imu, pos = line
    sol = str(tmp_path / "gnss.txt")
    week = _to_sow7(pos, sol)
    lines = open(sol).read().splitlines(True)
    lines[9] = " ".join(edit(lines[9].split())) + "\n"
    open(sol, "w").write("".join(lines))
    out = str(tmp_path / "o.csv")
    r = _run(gis_bin, imu, sol, out, "--gnss-format", "sow7", "--week", str(week))
    assert r.returncode == 1 and "gnss.txt:10:" in r.stderr, r.stderr
    for w in words:
        assert w in r.stderr, r.stderr
    assert not os.path.exists(out)


def test_a_csv_of_unknown_columns_is_refused_naming_the_accepted_forms(gis_bin, line, tmp_path):
    d, imu, pos = line
    sol = tmp_path / "g.csv"
    sol.write_text("time,latitude,longitude,height\n345600,45.1,30.0,1000\n")
    _expect_error(gis_bin, imu, str(sol), str(tmp_path / "o.csv"), "g.csv:1:1:", "not a GNSS solution of a known form",
                  "RTKLIB .pos", "sow7")
