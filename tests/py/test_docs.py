"""Every figure of size that README.md (and the size table of docs/results.md §8) states,
held to the build it describes, so that none can go stale: sizeof(gis_filter) of the Cortex-M7 (double) and Cortex-M4F (single) builds, the text size and the
worst per-epoch stack of the Cortex-M7 and Cortex-M4F libraries (arm-none-eabi-size and
tools/stack_usage.py on the objects make test built), and the smoother's spill per epoch
(what gis run reports on a short line). kB are 1000 bytes, rounded to the one decimal the
text shows. The public headers state no size (they point at sizeof)."""
import os
import re
import subprocess

import pytest

from conftest import ROOT, run_gis

BUILD = os.path.join(ROOT, os.environ.get("BUILD", "build"))
README = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
RESULTS = open(os.path.join(ROOT, "docs", "results.md"), encoding="utf-8").read()
HEADERS = os.path.join(ROOT, "firmware", "include", "gis")


def _flat(text):
    return re.sub(r"\s+", " ", text)


def _stated(pattern, text=README):
    m = re.search(pattern, _flat(text))
    assert m, f"the text no longer states: {pattern}"
    return m.groups()


def _number(text):
    return float(text.replace(" ", ""))


def _kb(n_bytes):
    return round(n_bytes / 1000.0, 1)


def _sizeof(tmp_path, header, type_name, single):
    """sizeof(type_name) of gis/header as the Cortex-M7 (double) or Cortex-M4F (single) build
    lays it out: the size of an object of that type in a compiled object file, read by nm."""
    src = tmp_path / f"{type_name}.c"
    src.write_text(f'#include "gis/{header}"\n{type_name} size_probe;\n')
    obj = tmp_path / f"{type_name}_{'single' if single else 'double'}.o"
    arch = (["-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-DGIS_SINGLE_PRECISION"] if single
            else ["-mcpu=cortex-m7", "-mfpu=fpv5-d16"])
    subprocess.run(["arm-none-eabi-gcc", "-std=c99", "-mthumb", "-mfloat-abi=hard", "-fno-common", *arch,
                    "-I" + os.path.join(ROOT, "firmware", "include"), "-c", str(src), "-o", str(obj)], check=True)
    out = subprocess.run(["arm-none-eabi-nm", "-S", str(obj)], capture_output=True, text=True, check=True).stdout
    size_hex = next(ln.split()[1] for ln in out.splitlines() if ln.endswith(" size_probe"))
    return int(size_hex, 16)


def test_the_filter_object_size_is_the_one_stated(tmp_path):
    double, single = (_sizeof(tmp_path, "gis_filter.h", "gis_filter", p) for p in (False, True))
    (code,) = _stated(r"static gis_filter filter; /\* caller-owned, ([\d.]+) kB")
    d, s = _stated(r"One caller-owned `gis_filter` \(([\d.]+) kB in double precision, ([\d.]+) kB in single\)")
    assert float(code) == float(d) == _kb(double), (code, d, double)
    assert float(s) == _kb(single), (s, single)


def test_the_fixed_lag_smoother_size_and_stack_are_the_ones_stated(tmp_path):
    double, single = (_sizeof(tmp_path, "gis_lag.h", "gis_lag", p) for p in (False, True))
    (code,) = _stated(r"static gis_lag lag; /\* caller-owned, ([\d.]+) kB")
    d, s = _stated(r"One `gis_lag` is ([\d.]+) kB in double precision, ([\d.]+) kB in single")
    d2, s2 = _stated(r"caller-owned `gis_lag` \(([\d.]+) kB in double precision, ([\d.]+) kB in single\)")
    assert float(code) == float(d) == float(d2) == _kb(double), (code, d, double)
    assert float(s) == float(s2) == _kb(single), (s, single)
    stacks = []
    for board in ("arm", "m4f"):
        out = subprocess.run(["python3", os.path.join(ROOT, "tools", "stack_usage.py"),
                              os.path.join(BUILD, board, "fw"), "gis_lag_step"],
                             capture_output=True, text=True, check=True).stdout
        stacks.append(int(re.search(r"worst stack of gis_lag_step: (\d+) bytes", out).group(1)))
    a, b = _stated(r"`gis_lag_step` at most (\d+) B on Cortex-M7, (\d+) B on Cortex-M4F")
    c, e = _stated(r"(\d+) B and (\d+) B for `gis_lag_step`")
    assert (int(a), int(b)) == (int(c), int(e)) == tuple(stacks)


def test_no_public_header_states_a_size_of_its_own():
    for name in os.listdir(HEADERS):
        text = open(os.path.join(HEADERS, name), encoding="utf-8").read()
        assert not re.search(r"\d(\.\d)? ?kB", text), f"{name} states a size in kB: state it in README, held here"


def _text_bytes(lib):
    out = subprocess.run(["arm-none-eabi-size", "-t", lib], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(v) for v in out.strip().splitlines()[-1].split()[:3])
    return text, data, bss


def _stack_bytes(fw_dir):
    out = subprocess.run(["python3", os.path.join(ROOT, "tools", "stack_usage.py"), fw_dir, "gis_filter_step"],
                         capture_output=True, text=True, check=True).stdout
    return int(re.search(r"worst stack of gis_filter_step: (\d+) bytes", out).group(1))


def test_the_cross_libraries_sizes_and_stacks_are_the_ones_stated():
    m7, m4f = os.path.join(BUILD, "arm"), os.path.join(BUILD, "m4f")
    text7, data7, bss7 = _text_bytes(os.path.join(m7, "libgis.a"))
    text4, _d4, _b4 = _text_bytes(os.path.join(m4f, "libgis.a"))
    st7, st4 = _stack_bytes(os.path.join(m7, "fw")), _stack_bytes(os.path.join(m4f, "fw"))
    text_os, _do, _bo = _text_bytes(os.path.join(BUILD, "arm-os", "libgis.a"))
    st_os = _stack_bytes(os.path.join(BUILD, "arm-os", "fw"))
    a, a_os, b, c, d = _stated(r"Cortex-M7 library ([\d.]+) kB of text \(([\d.]+) kB built for size with -Os, "
                               r"the same numbers\), no data or bss, (\d+) B worst stack; "
                               r"Cortex-M4F \(single precision\) ([\d.]+) kB and (\d+) B")
    assert (float(a), float(a_os), int(b), float(c), int(d)) == (_kb(text7), _kb(text_os), st7, _kb(text4), st4)
    k, m = _stated(r"\| Cortex-M7, double, -Os \| (\d[\d ]*) B \| (\d+) B \|", RESULTS)
    assert (_number(k), int(m)) == (text_os, st_os)
    assert data7 == 0 and bss7 == 0
    e, f = _stated(r"At most (\d+) B for `gis_filter_step` on Cortex-M7 at -O2, (\d+) B on the Cortex-M4F")
    assert (int(e), int(f)) == (st7, st4)
    # docs/results.md §8 gives them to the byte
    g, h = _stated(r"\| Cortex-M7, double \| (\d[\d ]*) B \| (\d+) B \|", RESULTS)
    i, j = _stated(r"\| Cortex-M4F, single \| (\d[\d ]*) B \| (\d+) B \|", RESULTS)
    assert (_number(g), int(h), _number(i), int(j)) == (text7, st7, text4, st4)


def _linked_share(program):
    """What make cross's -Os link of tests/arm/PROGRAM.c takes from the library
    (tools/linked_size.py on its map): the total and the bytes per object (B)."""
    out = subprocess.run(["python3", os.path.join(ROOT, "tools", "linked_size.py"),
                          os.path.join(BUILD, "arm-os", program + ".map"), "libgis.a"],
                         capture_output=True, text=True, check=True).stdout
    linked = int(re.search(r"linked from libgis.a: (\d+) bytes", out).group(1))
    return linked, {k: int(v) for k, v in re.findall(r"(gis_\w+)\.o (\d+)", out)}


def test_the_filter_alone_takes_the_stated_share_of_the_size_build():
    """The -Os library as the smallest filter-only program links it (make cross's map of
    tests/arm/filter_only.c): the figure docs/results.md §8 states."""
    linked, share = _linked_share("filter_only")
    (stated,) = _stated(r"it takes (\d[\d ]*) B of text and constants from the library", RESULTS)
    assert _number(stated) == linked
    assert "gis_strapdown" not in share and "gis_qc" not in share  # not referenced: not linked


def test_the_whole_system_takes_the_stated_share_of_the_size_build():
    """The -Os library as a program with every module links it (make cross's map of
    tests/arm/whole_system.c): the figures docs/results.md §8 states, every module in it."""
    linked, share = _linked_share("whole_system")
    total, sd, lag, qc = _stated(r"takes (\d[\d ]*) B, of which the\s+strapdown front end is (\d[\d ]*) B, "
                                 r"the smoother (\d[\d ]*) B and the QC (\d[\d ]*) B", RESULTS)
    assert (_number(total), _number(sd), _number(lag), _number(qc)) == \
        (linked, share["gis_strapdown"], share["gis_lag"], share["gis_qc"])


SCENARIO = """
[scenario]
duration = 60
imu_rate = 10
gnss_rate = 1
seed = 3
[trajectory]
lat = 45
alt = -9700
[solution]
rate = 1
imu_time = gps-week-seconds
pos_time = week
"""


@pytest.fixture(scope="module")
def short_line(gis_bin, tmp_path_factory):
    d = tmp_path_factory.mktemp("spill")
    scn = d / "line.ini"
    scn.write_text(SCENARIO)
    r = run_gis(gis_bin, "sim", str(scn), "-o", str(d))
    assert r.returncode == 0, r.stderr
    return d


def _spill(gis_bin, *args):
    """The smoother's summary line: bytes per epoch of replay, smoothed values, dg_ref (0
    without --gnss) and checkpoints."""
    r = run_gis(gis_bin, "run", *args)
    assert r.returncode == 0, r.stderr
    m = re.search(r"bytes/epoch spilled \(replay (\d+), smoothed values (\d+),(?: dg_ref (\d+),)? "
                  r"checkpoints ([\d.]+)\)", r.stderr)
    assert m, r.stderr
    return int(m.group(1)), int(m.group(2)), int(m.group(3) or 0), float(m.group(4)), r.stderr


def test_the_smoother_spill_per_epoch_is_the_one_stated(gis_bin, short_line, tmp_path):
    d = short_line
    post = _spill(gis_bin, str(d / "stream.csv"), "--smooth", "-o", str(tmp_path / "a.csv"))
    flight = _spill(gis_bin, str(d / "stream.csv"), "--smooth", "--profile", "flight", "-o", str(tmp_path / "b.csv"))
    gnss = _spill(gis_bin, str(d / "imu.csv"), "--gnss", str(d / "gnss.pos"), "--smooth", "-o", str(tmp_path / "c.csv"))
    replay, values, more, ckpt, total, total_gnss = _stated(
        r"that is (\d+) bytes\s+of replay, (\d+) of smoothed values \((no|\d+) more with `--gnss`\) and "
        r"([\d.]+) of checkpoints\s+per epoch: (\d+) bytes per epoch, (\d+) with `--gnss`")
    for got in (post, flight):
        assert got[:3] == (int(replay), int(values), 0), got[4]
    dg_ref = 0 if more == "no" else int(more)  # the dg_ref side file, if one is kept
    assert gnss[:3] == (int(replay), int(values), dg_ref), gnss[4]
    # the checkpoints: one filter object per 4 096 epochs, stated for a long line (this one
    # has 600 epochs: one checkpoint, 7 280 / 600 bytes each)
    assert abs(float(ckpt) - 7280 / 4096) < 0.05
    assert abs(post[3] - 7280 / 600) < 0.05
    assert int(total) == int(replay) + int(values) + round(float(ckpt) - 0.3)
    assert int(total_gnss) == int(total) + int(dg_ref)


def test_the_layout_names_every_public_header():
    layout = README[README.index("## Layout"):README.index("## The flight library API")]
    missing = [h for h in sorted(os.listdir(HEADERS)) if f"`{h}`" not in layout]
    assert not missing, f"README's layout omits {missing}"
