"""gistools survey: the crossover finder on hand-made geometry, the levelling on a noiseless
block with known biases and drifts, the gridding of a noiseless block against its field,
the bad inputs of a manifest, and a small simulated survey on a dask.distributed
LocalCluster with two workers against the local run."""
import math
import os
import shutil
import tomllib

import numpy as np
import pytest

from conftest import ROOT
from gistools import survey as sv
from gistools import survey_block
from gisref.csvio import read_csv

GIS = os.path.join(ROOT, os.environ.get("BUILD", "build"), "gis")
HOSTTOOLS = os.path.join(ROOT, os.environ.get("BUILD", "build"), "libgis_hosttools.so")


# ---- crossovers ------------------------------------------------------------------------

def test_a_known_crossing_is_found_where_it_is():
    a = np.array([[0.0, 0.0], [10.0, 10.0]])
    b = np.array([[0.0, 10.0], [10.0, 0.0]])
    (i, s, j, u), = sv.segment_crossings(a, b)
    p = a[i] + s * (a[i + 1] - a[i])
    assert np.allclose(p, [5.0, 5.0], atol=1e-12) and abs(u - 0.5) < 1e-12


def test_parallel_lines_do_not_cross():
    a = np.column_stack([np.linspace(0, 100, 11), np.zeros(11)])
    assert sv.segment_crossings(a, a + [0.0, 2.0]) == []
    assert sv.segment_crossings(a, a) == []  # collinear: no single crossing


def test_a_line_ending_on_another_touches_it_once():
    a = np.array([[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]])
    b = np.array([[5.0, 5.0], [5.0, 0.0]])   # ends on a's shared vertex
    assert len(sv.segment_crossings(a, b)) == 1


def test_lines_that_cross_twice_give_two_crossings():
    x = np.linspace(0.0, 10.0, 101)
    a = np.column_stack([x, np.zeros_like(x)])
    b = np.column_stack([x, 3.0 * np.sin(x * math.pi / 10.0) - 1.0])   # up through y = 0 and down again
    got = sv.segment_crossings(a, b)
    assert len(got) == 2
    xs = sorted(a[i, 0] + s * (a[i + 1, 0] - a[i, 0]) for i, s, _j, _u in got)
    want = [10.0 / math.pi * math.asin(1.0 / 3.0), 10.0 - 10.0 / math.pi * math.asin(1.0 / 3.0)]
    assert np.allclose(xs, want, atol=1e-3)  # the polyline's chords: 0.1 spacing, sine curvature


# ---- a synthetic block ------------------------------------------------------------------

def _block(field, biases, drifts, plane, n_lines=6, spacing=2000.0, length=20000.0):
    """Parallel north-south lines and two east-west ties (metres in the plane), sampled at
    1 s, dg = field(e, n) + bias + drift (t − t_mid) / 3600."""
    tracks = []
    for i in range(n_lines):
        n = np.linspace(-length / 2, length / 2, 301)
        tracks.append((np.full_like(n, (i - (n_lines - 1) / 2) * spacing), n))
    for y in (-length / 4, length / 4):
        e = np.linspace(-(n_lines / 2 + 1) * spacing, (n_lines / 2 + 1) * spacing, 201)
        tracks.append((e, np.full_like(e, y)))
    lines = []
    t0 = 0.0
    for k, (e, n) in enumerate(tracks):
        lat, lon = plane.latlon(e, n, 0.0)
        t = t0 + np.arange(e.size, dtype=float)
        t0 = t[-1] + 100.0
        tm = 0.5 * (t[0] + t[-1])
        ee, nn = plane.en(lat, lon)
        dg = field(ee, nn) + biases[k] + drifts[k] * (t - tm) / 3600.0
        lines.append(dict(name=f"S{k}", t=t, lat_gd=lat, lon=lon, h=np.zeros_like(t), dg_rts=dg,
                          dg_rts_sigma_tied=np.full_like(t, 0.5)))
    return lines


def test_levelling_recovers_known_biases_and_drifts_to_1e_9():
    """A field linear in the plane (so the crossovers' interpolation is exact), biases and
    drifts per line.
    - biases only: recovered to 1e-9 mGal, less their mean with the zero-mean datum, as
      they are with a tie;
    - biases and drifts: crossovers of perpendicular lines cannot see a surface
      c0 + c1 e + c2 n + c3 e n added to the field and taken off the lines (north-south
      lines absorb it in bias and drift, ties likewise), so the recovered corrections equal
      the true ones to 1e-9 up to such a surface, and the levelled crossovers close to
      1e-9."""
    plane = sv.Plane(50.0, 10.0)
    rng = np.random.default_rng(3)
    nl = 8
    biases = rng.uniform(-2.0, 2.0, nl)
    drifts = rng.uniform(-0.5, 0.5, nl)
    field = lambda e, n: 3.0 + 1e-4 * e - 2e-4 * n  # noqa: E731
    t_mid = None
    for with_drift in (False, True):
        lines = _block(field, biases, drifts if with_drift else np.zeros(nl), plane)
        xo = sv.find_crossovers(lines, plane)
        assert len(xo) == 12  # six lines by two ties
        t_mid = np.array([0.5 * (ln["t"][0] + ln["t"][-1]) for ln in lines])
        tilt = sv.tilt_rows(lines, plane, t_mid) if with_drift else None
        b, d, datum = sv.level(nl, xo, drift=with_drift, t_mid=t_mid, tilt=tilt)
        if not with_drift:
            assert datum.startswith("zero mean")
            assert np.max(np.abs(b - (biases - biases.mean()))) < 1e-9
            ln = lines[0]
            e, n = plane.en(ln["lat_gd"][:1], ln["lon"][:1])
            tie = dict(line=0, t=ln["t"][0], dg_line=ln["dg_rts"][0], sigma=0.5, dg=field(e[0], n[0]))
            b, d, datum = sv.level(nl, xo, [tie], t_mid=t_mid)
            assert datum == "tie values" and np.max(np.abs(b - biases)) < 1e-9
            continue
        # the difference of the corrections, sample by sample, is c0 + c1 e + c2 n + c3 e n
        diff, en = [], []
        for k, ln in enumerate(lines):
            e, n = plane.en(ln["lat_gd"], ln["lon"])
            true = biases[k] + drifts[k] * (ln["t"] - t_mid[k]) / 3600.0
            diff.append(sv.correction(b, d, k, ln["t"], t_mid) - true)
            en.append(np.column_stack([np.ones_like(e), e, n, e * n]))
        diff, en = np.concatenate(diff), np.vstack(en)
        coef, *_ = np.linalg.lstsq(en, diff, rcond=None)
        assert np.max(np.abs(diff - en @ coef)) < 1e-6
        closes = [(x["dg_rts_a"] - sv.correction(b, d, x["a"], x["t_a"], t_mid))
                  - (x["dg_rts_b"] - sv.correction(b, d, x["b"], x["t_b"], t_mid)) for x in xo]
        assert np.max(np.abs(closes)) < 1e-9


def test_gridding_a_noiseless_block_reproduces_its_field():
    """Gaussian bumps 4–8 km wide sampled on lines 2 km apart: the spline grid matches the
    field over the interior to 3 % of its range (the between-line gaps are a quarter of the
    narrowest bump's width; measured 1.4 %)."""
    plane = sv.Plane(50.0, 10.0)

    def field(e, n):
        return (20.0 * np.exp(-((e - 1500.0) ** 2 + (n + 2000.0) ** 2) / (2 * 4000.0 ** 2))
                - 12.0 * np.exp(-((e + 3000.0) ** 2 + (n - 5000.0) ** 2) / (2 * 3000.0 ** 2)))
    zeros = np.zeros(8)
    lines = _block(field, zeros, zeros, plane)
    for ln in lines:
        ln["dg_levelled"] = ln["dg_rts"]
    lats, lons, g, gh, (ge, gn) = sv.grid_levelled(lines, plane, 0.0)
    inner = sv.interior_mask(lines, plane, ge, gn)
    err = (g - field(ge, gn))[inner]
    rng = np.ptp(field(ge, gn)[inner])
    assert inner.sum() > 50
    assert np.sqrt(np.mean(err ** 2)) < 0.03 * rng


# ---- bad input ----------------------------------------------------------------------------

def _manifest(tmp_path, text):
    p = tmp_path / "survey.toml"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("text, expect", [
    ('[[line]]\nname = "A"\nimu = "nope.csv"\ngnss = "nope.pos"\n', "line A: imu file nope.csv does not exist"),
    ('[[line]]\nname = "A"\nimu = "x"\ngnss = "x"\n[[line]]\nname = "A"\nimu = "x"\ngnss = "x"\n',
     "two lines are named 'A'"),
    ('[[line]]\nname = "A"\nimu = "x"\ngnss = "x"\n[[tie]]\nlat = 50.0\nlon = 1.0\nh = 100.0\n',
     "tie 1 has no finite value for 'dg'"),
    ('[survey]\nname = "x"\n', "no [[line]] entries"),
])
def test_a_bad_manifest_names_the_problem_and_writes_nothing(tmp_path, text, expect):
    (tmp_path / "x").write_text("")
    with pytest.raises(sv.SurveyError, match=expect.replace("[", r"\[").replace("]", r"\]")):
        sv.survey(_manifest(tmp_path, text), str(tmp_path / "out"), gis=GIS)
    assert not (tmp_path / "out").exists()
    assert [p for p in os.listdir(tmp_path) if p.startswith("out")] == []


# ---- a small simulated survey -----------------------------------------------------------

@pytest.fixture(scope="module")
def small_block(gis_bin, tmp_path_factory):
    """Three lines and one tie of the block generator, simulated by gis sim."""
    import subprocess
    d = tmp_path_factory.mktemp("block")
    survey_block.write_block(str(d), n_lines=3, n_ties=1, seed=11, hosttools=HOSTTOOLS)
    for ini in sorted(p for p in os.listdir(d) if p.endswith(".ini")):
        r = subprocess.run([gis_bin, "sim", str(d / ini), "-o", str(d / ini[:-4])], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    return d


def test_a_line_that_crosses_nothing_or_is_too_short_is_refused(small_block, tmp_path, gis_bin):
    import subprocess
    d = tmp_path / "b"
    shutil.copytree(small_block, d)
    # L02 alone (no tie): it crosses nothing
    man = d / "survey.toml"
    text = man.read_text()
    keep = text.split("[[line]]")
    lone = keep[0] + "[[line]]" + [s for s in keep[1:] if 'name = "L02"' in s][0].split("[[tie]]")[0]
    man.write_text(lone + '\n[[line]]\nname = "L03"\nimu = "L03/imu.csv"\ngnss = "L03/gnss.pos"\n')
    with pytest.raises(sv.SurveyError, match="line L02: crosses no other line"):
        sv.survey(str(man), str(tmp_path / "out"), gis=gis_bin)
    assert not (tmp_path / "out").exists()
    # a 200 s line: shorter than the filter's convergence
    ini = (d / "L01.ini").read_text()
    ini = "\n".join("duration = 200" if l.startswith("duration") else l for l in ini.splitlines()) + "\n"
    (d / "short.ini").write_text(ini)
    r = subprocess.run([gis_bin, "sim", str(d / "short.ini"), "-o", str(d / "short")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    man.write_text(text + '\n[[line]]\nname = "short"\nimu = "short/imu.csv"\ngnss = "short/gnss.pos"\n')
    with pytest.raises(sv.SurveyError, match="line short: .* shorter than the filter's convergence"):
        sv.survey(str(man), str(tmp_path / "out"), gis=gis_bin)
    assert not (tmp_path / "out").exists()


def test_a_dask_cluster_gives_the_local_run_s_outputs(small_block, tmp_path, gis_bin):
    """The same survey on a dask.distributed LocalCluster with two workers: lines.csv,
    crossovers.csv, report.md's numbers and grid.nc equal the local run's."""
    from dask.distributed import Client, LocalCluster
    import xarray as xr
    man = str(small_block / "survey.toml")
    local = sv.survey(man, str(tmp_path / "local"), gis=gis_bin, hosttools=HOSTTOOLS, log=lambda m: None)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        messages = []
        dist = sv.survey(man, str(tmp_path / "dask"), gis=gis_bin, scheduler=client, hosttools=HOSTTOOLS,
                         log=messages.append)
    assert sum("on the cluster" in m for m in messages) == 4  # progress for every line
    for f in ("lines.csv", "crossovers.csv"):
        assert (tmp_path / "local" / f).read_text() == (tmp_path / "dask" / f).read_text()
    a = xr.open_dataset(tmp_path / "local" / "grid.nc")
    b = xr.open_dataset(tmp_path / "dask" / "grid.nc")
    assert np.array_equal(a["dg"].values, b["dg"].values, equal_nan=True)
    assert a["dg"].attrs["units"] == "mGal" and "height_m" in a.attrs
    assert set(a["dg"].dims) == {"latitude", "longitude"}
    assert local["after"] == dist["after"] and local["n_crossovers"] == 3
    # levelling did its work on the simulated biases
    assert local["after"] < local["before"]
    for f in ("map.png", "report.md"):
        assert (tmp_path / "local" / f).stat().st_size > 0


def test_grid_nc_read_back_holds_the_field_at_its_own_coordinates(tmp_path):
    """grid.nc as a user reads it (xarray): dimensions (latitude, longitude) in that order,
    CF units, increasing axes, and at every interior node the value of an analytic field
    at that node's own latitude and longitude. The field is a ramp rising to the north-east
    plus a bump, so a swapped or reversed axis moves values by its slope (0.5 mGal/km over
    a 20 km block) far beyond the tolerance: 3 % of the field's range, as for the gridding
    above (measured 1.4 %)."""
    import xarray as xr
    plane = sv.Plane(50.0, 10.0)

    def field(e, n):
        return 0.5e-3 * e + 0.25e-3 * n + 15.0 * np.exp(-((e - 2000.0) ** 2 + (n + 3000.0) ** 2) / (2 * 4000.0 ** 2))
    zeros = np.zeros(8)
    lines = _block(field, zeros, zeros, plane)
    for ln in lines:
        ln["dg_levelled"] = ln["dg_rts"]
    lats, lons, g, gh, (ge, gn) = sv.grid_levelled(lines, plane, 0.0)
    sv.write_outputs(str(tmp_path), sv.LevelledSurvey(
        "T", lines, [], zeros, zeros, "zero mean", 0.0, 0.0, (lats, lons, g, gh), 0.0, None,
        {"lines": 0.0, "sum": 0.0, "total": 0.0}, 0))
    ds = xr.open_dataset(tmp_path / "grid.nc")
    assert ds["dg"].dims == ("latitude", "longitude")
    assert ds["dg"].attrs["units"] == "mGal"
    assert ds["latitude"].attrs["units"] == "degrees_north" and ds["longitude"].attrs["units"] == "degrees_east"
    la, lo = ds["latitude"].values, ds["longitude"].values
    assert np.all(np.diff(la) > 0) and np.all(np.diff(lo) > 0)
    # the block spans the plane's origin: the axes cover it
    assert la[0] < 50.0 < la[-1] and lo[0] < 10.0 < lo[-1]
    glon, glat = np.meshgrid(lo, la)
    e, n = plane.en(glat, glon)
    inner = sv.interior_mask(lines, plane, e, n) & np.isfinite(ds["dg"].values)
    want = field(e, n)
    err = ds["dg"].values[inner] - want[inner]
    assert inner.sum() > 50
    assert np.sqrt(np.mean(err ** 2)) < 0.03 * np.ptp(want[inner])
    ds.close()


# ---- a strapdown block -----------------------------------------------------------------

def test_a_strapdown_block_names_body_frame_logs_and_moves_its_base_values_past_the_alignment(tmp_path):
    """survey-block --strapdown: the same lines, field and seeds as the platform block, each
    flown with the grade's strapdown IMU at 100 Hz; the manifest points at imu_body.csv, and
    each base value lies 180 s along its tie line (the strapdown estimate starts after the
    60 s alignment), on the line's own track."""
    plat, sd = tmp_path / "plat", tmp_path / "sd"
    survey_block.write_block(str(plat), n_lines=3, n_ties=1, seed=11, hosttools=HOSTTOOLS)
    survey_block.write_block(str(sd), n_lines=3, n_ties=1, seed=11, hosttools=HOSTTOOLS, strapdown="tactical")
    a, b = (plat / "L02.ini").read_text(), (sd / "L02.ini").read_text()
    assert "[strapdown]" not in a and "[strapdown]\ngrade = tactical\n" in b
    assert "imu_rate = 50" in a and "imu_rate = 100" in b and "[imu]" not in b
    same = [ln for ln in a.splitlines() if ln.startswith(("mass_geo", "lat", "lon", "heading", "seed", "duration"))]
    assert same and all(ln in b.splitlines() for ln in same)
    # the manifest as written (load_manifest wants the simulated files too)
    man_p, man_s = (tomllib.loads((p / "survey.toml").read_text()) for p in (plat, sd))
    assert all(ln["imu"].endswith("/imu.csv") for ln in man_p["line"])
    assert all(ln["imu"].endswith("/imu_body.csv") for ln in man_s["line"])
    (tp,), (ts,) = man_p["tie"], man_s["tie"]
    # the tie line T1 runs east at the block's speed: 180 s along it, the same latitude
    b0 = survey_block.Block(n_lines=3, n_ties=1)
    east = (ts["lon"] - tp["lon"]) * math.radians(1.0) * b0.r0 * math.cos(math.radians(tp["lat"]))
    assert east == pytest.approx(survey_block.STRAPDOWN_TIE_AFTER_S * b0.speed, rel=5e-3)
    assert ts["lat"] == pytest.approx(tp["lat"], abs=1e-4)
    with pytest.raises(ValueError, match="strapdown grade 'consumer'"):
        survey_block.write_block(str(tmp_path / "x"), strapdown="consumer")


def test_a_simulated_strapdown_block_is_surveyed_through_its_body_frame_logs(gis_bin, tmp_path):
    """Four lines and two ties flown with a navigation-grade strapdown IMU, taken by gistools
    survey through the manifest as any other block: the lines' turn-on biases (tens of mGal)
    are levelled out, and the map's shape (the error about its mean: the datum's offset is
    the base values' point error) is held to the truth. (Three lines would leave the ties
    shorter than the filter's convergence once the 60 s alignment is taken.)"""
    import subprocess
    d = tmp_path / "block"
    survey_block.write_block(str(d), n_lines=4, n_ties=2, seed=11, hosttools=HOSTTOOLS, strapdown="navigation")
    for ini in sorted(p for p in os.listdir(d) if p.endswith(".ini")):
        r = subprocess.run([gis_bin, "sim", str(d / ini), "-o", str(d / ini[:-4])], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    res = sv.survey(str(d / "survey.toml"), str(tmp_path / "out"), gis=gis_bin, hosttools=HOSTTOOLS,
                    log=lambda m: None)
    assert res["n_crossovers"] == 8
    # measured: crossovers 54.7 -> 0.78 mGal; about the mean 2.47 along the lines (800 s
    # lines: the minutes after the alignment weigh in), 1.50 on the map; the datum 2.2-2.5.
    # The limits are those with some 20-30 % of margin; a sign or frame error of the
    # strapdown path is tens to hundreds of mGal (docs/results.md §11)
    assert res["before"] > 10.0 and res["after"] < 1.2
    assert res["truth"]["line_rms_about_mean"] < 3.0
    assert res["truth"]["map_rms_about_mean"] < 2.0
    report = (tmp_path / "out" / "report.md").read_text()
    assert "the mean is the datum's offset" in report
