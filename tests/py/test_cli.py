"""The command line of build/gis run (docs/design.md §7-8): formats, errors, atomic output."""
import os
import subprocess

import numpy as np
import pytest

from conftest import ROOT, run_gis
from gistools import flight, score
from gisref.csvio import read_csv


def _rewrite(src, dst, transform):
    with open(src) as fh:
        lines = fh.read().splitlines()
    with open(dst, "w") as fh:
        fh.write("\n".join(transform(lines)) + "\n")


def _data_start(lines):
    return next(i for i, s in enumerate(lines) if s and not s.startswith("#"))


def test_run_writes_one_row_per_epoch_with_documented_columns(gis_bin, short_flight, tmp_path):
    out = tmp_path / "est.csv"
    res = run_gis(gis_bin, "run", str(short_flight / "stream.csv"), "-o", str(out))
    assert res.returncode == 0, res.stderr
    est = read_csv(str(out))
    st = read_csv(str(short_flight / "stream.csv"))
    assert est["t"].size == st["t"].size
    for col in ("t", "g3", "g3_sigma", "f3", "f3_sigma", "q1", "q2", "tilt1", "tilt2", "nis", "flags"):
        assert col in est
    text = out.read_text()
    assert "# format=gis-estimate/1" in text and "m/s^2" in text
    assert np.all(est["flags"].astype(int) & 2)  # every epoch updated: GNSS at every epoch


def test_column_order_comments_and_blank_lines_do_not_change_the_result(gis_bin, short_flight, tmp_path):
    ref = tmp_path / "ref.csv"
    assert run_gis(gis_bin, "run", str(short_flight / "stream.csv"), "-o", str(ref)).returncode == 0

    def shuffle(lines):
        i = _data_start(lines)
        rows = [s.split(",") for s in lines[i:]]
        order = list(reversed(range(len(rows[0]))))
        out = ["# a comment", "", "# key=value"] + lines[:i]
        for k, r in enumerate(rows):
            out.append(" , ".join(r[j] for j in order))
            if k == 5:
                out += ["", "# comment inside the data"]
        return out

    moved = tmp_path / "moved.csv"
    _rewrite(short_flight / "stream.csv", moved, shuffle)
    est = tmp_path / "est.csv"
    res = run_gis(gis_bin, "run", str(moved), "-o", str(est))
    assert res.returncode == 0, res.stderr
    a, b = read_csv(str(ref)), read_csv(str(est))
    assert np.array_equal(a["g3"], b["g3"]) and np.array_equal(a["g3_sigma"], b["g3_sigma"])


@pytest.mark.parametrize("case, expect", [
    ("text", "'9.8x' is not a number"),
    ("missing_column", "required column 'rddot'"),
    ("time_back", ":1: column 't': t is not strictly increasing"),
    ("short_row", "fields, the header has"),
    ("empty", "no header"),
])
def test_bad_file_gives_file_line_column_and_leaves_no_output(gis_bin, short_flight, tmp_path, case, expect):
    src = short_flight / "stream.csv"
    bad = tmp_path / "bad.csv"
    out = tmp_path / "est.csv"
    out.write_text("previous content\n")

    def edit(lines):
        i = _data_start(lines)
        if case == "text":
            r = lines[i + 10].split(",")
            r[3] = "9.8x"
            lines[i + 10] = ",".join(r)
        elif case == "missing_column":
            names = lines[i].split(",")
            k = names.index("rddot")
            lines = lines[:i] + [",".join(c for j, c in enumerate(s.split(",")) if j != k) for s in lines[i:]]
        elif case == "time_back":
            lines[i + 20], lines[i + 21] = lines[i + 21], lines[i + 20]
        elif case == "short_row":
            lines[i + 7] = ",".join(lines[i + 7].split(",")[:5])
        elif case == "empty":
            lines = ["# only a comment"]
        return lines

    _rewrite(src, bad, edit)
    res = run_gis(gis_bin, "run", str(bad), "-o", str(out))
    assert res.returncode == 1
    assert expect in res.stderr, res.stderr
    assert str(bad) in res.stderr
    assert out.read_text() == "previous content\n"  # not clobbered
    assert [p.name for p in tmp_path.iterdir() if ".tmp." in p.name] == []


def test_bad_number_names_line_and_character_column(gis_bin, short_flight, tmp_path):
    bad = tmp_path / "bad.csv"

    def edit(lines):
        i = _data_start(lines)
        r = lines[i + 1].split(",")
        r[2] = "abc"
        lines[i + 1] = ",".join(r)
        return lines

    _rewrite(short_flight / "stream.csv", bad, edit)
    lines = bad.read_text().splitlines()
    i = _data_start(lines)
    col = len(",".join(lines[i + 1].split(",")[:2])) + 2
    res = run_gis(gis_bin, "run", str(bad), "-o", str(tmp_path / "e.csv"))
    assert f"{bad}:{i + 2}:{col}: column 'f2': 'abc' is not a number" in res.stderr, res.stderr
    assert not (tmp_path / "e.csv").exists()


def test_nan_and_empty_gnss_fields_mean_no_gnss(gis_bin, short_flight, tmp_path):
    src = tmp_path / "gaps.csv"

    def edit(lines):
        i = _data_start(lines)
        names = lines[i].split(",")
        for k in range(i + 100, i + 160):
            r = lines[k].split(",")
            r[names.index("r")] = "nan" if k % 2 else ""
            lines[k] = ",".join(r)
        return lines

    _rewrite(short_flight / "stream.csv", src, edit)
    out = tmp_path / "est.csv"
    res = run_gis(gis_bin, "run", str(src), "-o", str(out))
    assert res.returncode == 0, res.stderr
    flags = read_csv(str(out))["flags"].astype(int)
    assert np.all((flags[99:159] & 1) == 0) and np.all(flags[160:] & 1)
    assert "60 without GNSS" in res.stderr


@pytest.mark.parametrize("smooth", [[], ["--smooth"]])
def test_epochs_before_the_first_gnss_have_no_estimate(gis_bin, short_flight, tmp_path, smooth):
    """The filter starts at the first epoch with GNSS: the rows before it are flagged
    skipped with no estimate (nan, not a zeroed one), without a warning, in the pass over
    the line and in the rows the smoother's merge reads again."""
    src = tmp_path / "late.csv"

    def edit(lines):
        i = _data_start(lines)
        names = lines[i].split(",")
        for k in range(i + 1, i + 21):
            r = lines[k].split(",")
            r[names.index("r")] = "nan"
            lines[k] = ",".join(r)
        return lines

    _rewrite(short_flight / "stream.csv", src, edit)
    out = tmp_path / "est.csv"
    res = run_gis(gis_bin, "run", str(src), "-o", str(out), *smooth)
    assert res.returncode == 0, res.stderr
    est = read_csv(str(out))
    assert np.all(est["flags"][:20].astype(int) == 64) and np.all(np.isnan(est["g3"][:20]))
    assert np.all(np.isfinite(est["g3"][20:])) and ": warning" not in res.stderr


def test_non_finite_imu_value_is_a_warning_naming_the_line_and_the_epoch_is_flagged(gis_bin, short_flight, tmp_path):
    src = tmp_path / "imu.csv"

    def edit(lines):
        i = _data_start(lines)
        r = lines[i + 50].split(",")
        r[1] = "nan"
        lines[i + 50] = ",".join(r)
        return lines

    _rewrite(short_flight / "stream.csv", src, edit)
    lines = src.read_text().splitlines()
    out = tmp_path / "est.csv"
    res = run_gis(gis_bin, "run", str(src), "-o", str(out))
    assert res.returncode == 0, res.stderr
    assert f"{src}:{_data_start(lines) + 51}: warning" in res.stderr
    est = read_csv(str(out))
    assert int(est["flags"][49]) == 64 and est["g3"][49] == est["g3"][48]
    assert np.all(np.isfinite(est["g3"]))


def test_options_are_checked(gis_bin, short_flight, tmp_path):
    s = str(short_flight / "stream.csv")
    assert run_gis(gis_bin, "run", s).returncode == 2
    assert run_gis(gis_bin, "run", s, "-o", str(tmp_path / "e"), "--bogus").returncode == 2
    r = run_gis(gis_bin, "run", s, "-o", str(tmp_path / "e"), "--scheme", "nope")
    assert r.returncode == 2 and "unknown scheme" in r.stderr
    assert run_gis(gis_bin, "frobnicate").returncode == 2
    assert run_gis(gis_bin, "run", str(tmp_path / "missing.csv"), "-o", str(tmp_path / "e")).returncode == 1


def test_config_errors_name_file_line_and_key(gis_bin, short_flight, tmp_path):
    cfg = tmp_path / "f.ini"
    cfg.write_text("[sensors]\nrddot_sigma = 5e-4\n\n[anomaly]\ng3_psd = 1\n")
    r = run_gis(gis_bin, "run", str(short_flight / "stream.csv"), "-o", str(tmp_path / "e"), "--config", str(cfg))
    assert r.returncode == 1 and f"{cfg}:5: [anomaly] g3_psd: unknown key" in r.stderr
    cfg.write_text("[sensors]\nrddot_sigma = fast\n")
    r = run_gis(gis_bin, "run", str(short_flight / "stream.csv"), "-o", str(tmp_path / "e"), "--config", str(cfg))
    assert r.returncode == 1 and f"{cfg}:2: [sensors] rddot_sigma: expected a finite number" in r.stderr
    assert not (tmp_path / "e").exists()


def test_config_values_reach_the_filter(gis_bin, short_flight, tmp_path):
    s = str(short_flight / "stream.csv")
    cfg = tmp_path / "f.ini"
    cfg.write_text("[sensors]\nrddot_sigma = 5e-3\n")
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run_gis(gis_bin, "run", s, "-o", str(a)).returncode == 0
    assert run_gis(gis_bin, "run", s, "-o", str(b), "--config", str(cfg)).returncode == 0
    sa, sb = read_csv(str(a))["innovation_sigma"], read_csv(str(b))["innovation_sigma"]
    # S = HPHᵀ + R: a ten times larger σ(r'') gives at least ten times the innovation σ
    assert np.all(sb[10:] >= 9.9 * 5e-4)
    assert np.all(sa[10:] < 2 * 5e-4)


def test_paper_flight_accuracy_and_the_schemes_compared(gis_bin, tmp_path):
    """Regression guard on the paper's experiment (docs/design.md §5, 3600 s at 10 Hz): the
    causal estimate within 3x the oracle Wiener bound, and the D'Alembert scheme better
    than the radius scheme, the paper's claim.

    Why 3x: the bound is zero-phase and knows the anomaly's spectrum; a causal estimator
    cannot reach it. For the filter's own model (a random walk seen in white noise) the
    steady-state causal error is sqrt(2) times the fixed-interval one, and the point-mass
    anomaly is not a random walk, which costs more: 2.7x is measured. 3x is that
    measurement plus 10 %: a regression threshold, not a derived bound."""
    flight.write(flight.Flight(), str(tmp_path))
    res = {}
    for scheme in ("dalembert-2d", "radius-3d"):
        out = tmp_path / f"{scheme}.csv"
        r = run_gis(gis_bin, "run", str(tmp_path / "stream.csv"), "-o", str(out), "--scheme", scheme)
        assert r.returncode == 0, r.stderr
        res[scheme] = score.score(str(out), str(tmp_path / "truth.csv"), str(tmp_path / "stream.csv"))
    assert res["dalembert-2d"]["ratio"] < 3.0, res
    assert res["radius-3d"]["causal_rms_mgal"] > res["dalembert-2d"]["causal_rms_mgal"], res


def test_version_names_the_build(gis_bin):
    r = run_gis(gis_bin, "--version")
    assert r.returncode == 0
    assert r.stdout.startswith("gis ") and "double precision" in r.stdout and "12 states" in r.stdout


def test_output_that_is_the_input_is_refused_by_inode(gis_bin, short_flight, tmp_path):
    import shutil
    stream = tmp_path / "stream.csv"
    shutil.copy(os.path.join(short_flight, "stream.csv"), stream)
    before = stream.read_bytes()
    link = tmp_path / "other-name.csv"
    os.link(stream, link)
    for out in (stream, link, tmp_path / "." / "stream.csv"):
        r = run_gis(gis_bin, "run", str(stream), "-o", str(out))
        assert r.returncode == 2 and "one of the inputs" in r.stderr, r.stderr
    assert stream.read_bytes() == before
    r = run_gis(gis_bin, "post", str(stream), "-o", str(link))
    assert r.returncode == 2 and "is the input" in r.stderr


def test_a_utf8_byte_order_mark_is_accepted(gis_bin, short_flight, tmp_path):
    src = open(os.path.join(short_flight, "stream.csv"), "rb").read()
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + src)
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run_gis(gis_bin, "run", os.path.join(short_flight, "stream.csv"), "-o", str(a)).returncode == 0
    r = run_gis(gis_bin, "run", str(bom), "-o", str(b))
    assert r.returncode == 0, r.stderr
    assert [ln for ln in a.read_text().splitlines() if not ln.startswith("#")] == \
        [ln for ln in b.read_text().splitlines() if not ln.startswith("#")]


def test_the_header_carries_the_build_and_reproduces_the_run(gis_bin, short_flight, tmp_path):
    """Every key of the effective configuration, defaults included, is in the header;
    those lines alone, as a --config file, give the same estimate."""
    stream = os.path.join(short_flight, "stream.csv")
    cfg = tmp_path / "c.ini"
    cfg.write_text("[sensors]\nrddot_sigma = 6e-4\n[anomaly]\ng3_psd_per_m = 9e-13\n")
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run_gis(gis_bin, "run", stream, "-o", str(a), "--config", str(cfg)).returncode == 0
    head = [ln for ln in a.read_text().splitlines() if ln.startswith("#")]
    assert any(ln.startswith("# gis ") and "precision" in ln for ln in head)
    conf = [ln[len("# config: "):] for ln in head if ln.startswith("# config: ")]
    assert "rddot_sigma = 0.0006" in conf and "g3_psd_per_m = 9e-13" in conf and "align_s = 60" in conf
    repro = tmp_path / "repro.ini"
    repro.write_text("\n".join(conf) + "\n")
    assert run_gis(gis_bin, "run", stream, "-o", str(b), "--config", str(repro)).returncode == 0
    assert [ln for ln in a.read_text().splitlines() if not ln.startswith("#")] == \
        [ln for ln in b.read_text().splitlines() if not ln.startswith("#")]


def test_smooth_defaults_to_the_a_posteriori_profile(gis_bin, short_flight, tmp_path):
    stream = os.path.join(short_flight, "stream.csv")
    a, b, c = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "c.csv"
    assert run_gis(gis_bin, "run", stream, "-o", str(a), "--smooth").returncode == 0
    assert run_gis(gis_bin, "run", stream, "-o", str(b), "--smooth", "--profile", "flight").returncode == 0
    assert run_gis(gis_bin, "run", stream, "-o", str(c), "--smooth", "--config",
                   os.path.join(ROOT, "host", "configs", "flight.ini")).returncode == 0
    ta, tb, tc = a.read_text(), b.read_text(), c.read_text()
    assert "# profile=postprocess" in ta and "model = second_order" in ta and "# tuned:" in ta
    assert "# profile=flight" in tb and "model = random_walk" in tb
    body = lambda t: [ln for ln in t.splitlines() if not ln.startswith("#")]
    assert body(tb) == body(tc)   # flight.ini is the flight profile written out


# Every command parses its options through one table-driven parser (host/cli/cli_args.c):
# each malformed value is refused with exit 2 and a message naming the option, before any
# file is opened (the inputs below do not exist).
@pytest.mark.parametrize("args, option", [
    (["run", "in.csv", "-o", "out.csv", "--profile", "quick"], "--profile"),
    (["run", "in.csv", "-o", "out.csv", "--week", "-1"], "--week"),
    (["run", "in.csv", "-o", "out.csv", "--week", "12x"], "--week"),
    (["run", "in.csv", "-o", "out.csv", "--gnss-max-sdu", "0"], "--gnss-max-sdu"),
    (["run", "in.csv", "-o", "out.csv", "--gnss-max-sdu", "inf"], "--gnss-max-sdu"),
    (["run", "in.csv", "-o", "out.csv", "--gnss-format", "nmea"], "--gnss-format"),
    (["run", "in.csv", "-o"], "-o"),
    (["sim", "s.ini", "-o", "d", "--seed", "-3"], "--seed"),
    (["sim", "s.ini", "-o", "d", "--seed", "99999999999999999999999"], "--seed"),
    (["sim", "s.ini", "-o", "d", "--noise", "maybe"], "--noise"),
    (["post", "e.csv", "-o", "f.csv", "--levels", "0"], "--levels"),
    (["post", "e.csv", "-o", "f.csv", "--cutoff", "-5"], "--cutoff"),
    (["post", "e.csv", "-o", "f.csv", "--threshold", "medium"], "--threshold"),
    (["post", "e.csv", "-o", "f.csv", "--mode", "zero"], "--mode"),
    (["post", "e.csv", "f.csv"], "'f.csv'"),
    (["sim", "s.ini", "--frob"], "--frob"),
])
def test_a_malformed_option_is_refused_by_name(gis_bin, tmp_path, args, option):
    r = subprocess.run([gis_bin] + args, cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    first = r.stderr.splitlines()[0]
    assert first.startswith(f"gis {args[0]}: ") and option in first, r.stderr
    assert "usage: gis " + args[0] in r.stderr
    assert not any(tmp_path.iterdir()), "a refused command wrote a file"


@pytest.mark.parametrize("cmd", ["run", "sim", "post"])
def test_help_prints_the_usage_and_exits_0(gis_bin, cmd):
    r = subprocess.run([gis_bin, cmd, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr.startswith("usage: gis " + cmd)
