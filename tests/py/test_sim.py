"""gis sim: CVODE truth against the prescribed kinematics and eq. 2, the sensor
error models against their configured statistics, the anomaly field against harmonica,
bit-for-bit reproducibility and bad scenario files."""
import filecmp
import os

import numpy as np
import pytest

from conftest import ROOT, run_gis
from gistools import field, flight
from gisref.csvio import read_csv

SCEN = os.path.join(ROOT, "host", "scenarios")


def sim(gis_bin, scenario, out, *extra):
    r = run_gis(gis_bin, "sim", scenario, "-o", str(out), *extra)
    assert r.returncode == 0, r.stderr
    return read_csv(str(out / "stream.csv")), read_csv(str(out / "truth.csv"))


def write_scenario(path, text):
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="module")
def paper_noise_off(gis_bin, tmp_path_factory):
    d = tmp_path_factory.mktemp("paper_off")
    return sim(gis_bin, os.path.join(SCEN, "paper.ini"), d, "--noise", "off") + (d,)


@pytest.fixture(scope="module")
def paper_noise_on(gis_bin, tmp_path_factory):
    d = tmp_path_factory.mktemp("paper_on")
    return sim(gis_bin, os.path.join(SCEN, "paper.ini"), d) + (d,)


def test_dalembert_residual_vanishes_on_the_integrated_truth(paper_noise_off):
    """A rounding check, not physics: the simulator forms F3 from this balance, so z
    vanishes whatever eq. 2 says; the kinematics themselves are checked by the next test
    (the CVODE integration against the prescribed trajectory)."""
    _, tr, _ = paper_noise_off
    # eq. 2, first form, with the truth's own columns: z = r'' - w2 p1 + w1 p2 - G3 - F3
    z = tr["rddot"] - tr["w2"] * tr["p1"] + tr["w1"] * tr["p2"] - (tr["gn3"] + tr["g3"]) - tr["F3"]
    assert np.max(np.abs(z)) < 1e-8


def test_integrated_trajectory_follows_the_prescribed_kinematics(paper_noise_off):
    """CVODE (rtol 1e-12) against the analytic kinematics of gistools.flight. Tolerances:
    r 1e-5 m (measured 5e-7), angles 1e-10 deg, F 1e-8 m/s^2, p 1e-6 m/s, w 1e-14 rad/s."""
    _, tr, _ = paper_noise_off
    ex = flight.truth(flight.Flight(period=20 * np.pi))
    assert np.max(np.abs(tr["r"] - ex["r"])) < 1e-5
    assert np.max(np.abs(tr["lat"] - np.degrees(ex["lat"]))) < 1e-10
    assert np.max(np.abs(tr["lon"] - np.degrees(ex["lon"]))) < 1e-10
    for i in range(3):
        assert np.max(np.abs(tr[f"F{i + 1}"] - ex["f"][:, i])) < 1e-8
        assert np.max(np.abs(tr[f"p{i + 1}"] - ex["p"][:, i])) < 1e-6
        assert np.max(np.abs(tr[f"w{i + 1}"] - ex["w"][:, i])) < 1e-14
        assert np.max(np.abs(tr[f"g{i + 1}"] - ex["g"][:, i])) < 1e-12
    gu, gn = field.normal_up_north(tr["r"], np.radians(tr["lat"]))
    assert np.max(np.abs(tr["gn3"] - gu)) < 1e-12 and np.max(np.abs(tr["gn2"] - gn)) < 1e-12


def test_firmware_2d_ins_on_a_noise_free_stream_matches_the_truth(gis_bin, tmp_path):
    """The flight library fed a --noise off stream without anomaly: |q1|, |q2| < 1 cm over
    the hour (the INS acceptance: |q| < 1 cm after 1 h), and g3 stays at 0 within 0.01 mGal."""
    scn = write_scenario(tmp_path / "s.ini", "[anomaly]\nnone = 1\n[scenario]\nimu_rate = 10\n")
    st, tr = sim(gis_bin, scn, tmp_path / "o", "--noise", "off")
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(tmp_path / "o" / "stream.csv"), "-o", str(est))
    assert r.returncode == 0, r.stderr
    e = read_csv(str(est))
    assert np.max(np.abs(e["q1"])) < 0.01 and np.max(np.abs(e["q2"])) < 0.01
    assert np.max(np.abs(e["g3"][100:])) < 1e-7


def test_output_is_reproducible_bit_for_bit(gis_bin, tmp_path):
    scn = os.path.join(SCEN, "multirate.ini")
    args = ("--seed", "7")
    for d in ("a", "b"):
        r = run_gis(gis_bin, "sim", scn, "-o", str(tmp_path / d), *args)
        assert r.returncode == 0, r.stderr
    for f in ("stream.csv", "truth.csv", "masses.csv"):
        assert filecmp.cmp(tmp_path / "a" / f, tmp_path / "b" / f, shallow=False)
    r = run_gis(gis_bin, "sim", scn, "-o", str(tmp_path / "c"), "--seed", "8")
    assert not filecmp.cmp(tmp_path / "a" / "stream.csv", tmp_path / "c" / "stream.csv", shallow=False)


def test_white_errors_have_the_configured_sigma_and_are_white(paper_noise_on):
    st, tr, _ = paper_noise_on
    n = st["t"].size  # 36000: sample sigma within 3 standard errors (1.6 %)
    tol = 3.0 / np.sqrt(2 * n)
    cases = [(st["f1"] - tr["F1"], 1e-3), (st["f3"] - tr["F3"], 1e-6),
             (st["w2"] - tr["w2"], 0.001 * np.pi / 180 / 3600), (st["r"] - tr["r"], 1.0),
             (st["rdot"] - tr["rdot"], 0.01), (st["rddot"] - tr["rddot"], 5e-4)]
    for e, sigma in cases:
        assert abs(np.std(e) / sigma - 1.0) < tol
        assert abs(np.corrcoef(e[:-1], e[1:])[0, 1]) < 3.0 / np.sqrt(n)


def test_a_platform_imu_of_a_named_grade_has_its_datasheet_noise_and_says_so(gis_bin, tmp_path):
    """[imu] grade = navigation: a level platform carrying navigation-grade sensors. Their
    white noise at 50 Hz is the datasheet's random walk per sample: the accelerometers'
    10 ug/sqrt(Hz) is 10 * 9.80665e-6 * sqrt(50) = 6.93e-4 m/s^2, the gyros' 0.0018
    deg/sqrt(h) is 0.0018 * pi/180 / 60 * sqrt(50) = 3.70e-6 rad/s. First differences take
    out the turn-on bias, the scale factor on the slowly varying force and the hour-long
    bias instability (whose 0.02 s increments are 1e-4 of the white part): std(diff)/sqrt(2)
    within 3 standard errors (1.7 % over 30 000 samples). The logs' headers carry the
    figures, and gis run takes them as the IMU's datasheet."""
    scn = write_scenario(tmp_path / "nav.ini", "[scenario]\nduration = 600\nimu_rate = 50\n"
                         "gnss_rate = 1\nseed = 3\n[imu]\ngrade = navigation\n")
    st, tr = sim(gis_bin, scn, tmp_path / "out")
    n = st["t"].size
    tol = 3.0 / np.sqrt(2 * (n - 1))
    ug, rate = 9.80665e-6, 50.0
    for c, sigma in (("f", 10.0 * ug * np.sqrt(rate)),
                     ("w", 0.0018 * np.pi / 180 / 60 * np.sqrt(rate))):
        for axis in "123":
            truth = tr[(c.upper() if c == "f" else c) + axis]
            e = st[c + axis] - truth
            got = np.std(np.diff(e)) / np.sqrt(2.0)
            assert abs(got / sigma - 1.0) < tol, (c + axis, got, sigma)
    # the turn-on errors: a constant per axis of the grade's size (25 ug and 50 ppm of g on
    # the vertical: within 5 sigma of their sum, and not zero)
    e3 = float(np.mean(st["f3"] - tr["F3"]))
    assert 1e-3 * 25.0 * ug < abs(e3) < 5.0 * (25.0 + 50e-6 * 1e6) * ug, e3
    for name in ("stream.csv", "imu.csv"):
        head = {}
        for ln in open(tmp_path / "out" / name):
            if not ln.startswith("#"):
                break
            if "=" in ln:
                k, v = ln[1:].split("=", 1)
                head[k.strip()] = v.strip()
        assert head["grade"] == "navigation", name
        assert float(head["gyro_arw_deg_per_sqrt_h"]) == 0.0018
        assert float(head["accel_vrw_ug_per_sqrt_hz"]) == 10.0
        assert float(head["accel_bias_ug"]) == 25.0
        assert float(head["accel_scale_factor_ppm"]) == 50.0
        assert float(head["accel_bias_instability_ug"]) == 2.0
        assert float(head["accel_bias_instability_s"]) == 3600.0
    r = run_gis(gis_bin, "run", str(tmp_path / "out" / "stream.csv"), "-o", str(tmp_path / "e.csv"))
    assert r.returncode == 0, r.stderr
    assert "accel_h_sigma = accel_v_sigma = 0.000693 m/s^2 from 10 ug/sqrt(Hz)" in r.stderr, r.stderr
    # with --noise off the grade's sensors are perfect, and the headers say so
    st0, tr0 = sim(gis_bin, scn, tmp_path / "off", "--noise", "off")
    assert np.max(np.abs(st0["f3"] - tr0["F3"])) < 1e-12
    assert "# grade=perfect" in open(tmp_path / "off" / "imu.csv").read()


def test_bias_gauss_markov_and_random_walk_have_their_statistics(gis_bin, tmp_path):
    scn = write_scenario(tmp_path / "s.ini", """
[scenario]
duration = 20000
imu_rate = 1
gnss_rate = 1
[anomaly]
none = 1
[imu]
accel_h_white = 0
accel_v_white = 0
gyro_white = 0
accel_bias = 3e-5, -2e-5, 1e-5
accel_gm_sigma = 4e-5
accel_gm_tau = 100
gyro_rw = 1e-9
""")
    st, tr = sim(gis_bin, scn, tmp_path / "o")
    ea = np.stack([st[f"f{i}"] - tr[f"F{i}"] for i in (1, 2, 3)], axis=1)
    # bias + GM: mean = bias within 3 sigma of the GM mean over 200 correlation times
    se = 4e-5 * np.sqrt(2 * 100 / 20000)
    assert np.all(np.abs(ea.mean(0) - [3e-5, -2e-5, 1e-5]) < 3 * se)
    gm = ea - ea.mean(0)
    # stationary sigma within 20 % (200 correlation times), lag-tau correlation e^-1 within 0.1
    assert np.all(np.abs(gm.std(0) / 4e-5 - 1) < 0.2)
    lag = np.array([np.corrcoef(gm[:-100, i], gm[100:, i])[0, 1] for i in range(3)])
    assert np.all(np.abs(lag - np.exp(-1)) < 0.1)
    # gyro random walk: increments white with sigma 1e-9 sqrt(1 s)
    d = np.diff(np.stack([st[f"w{i}"] - tr[f"w{i}"] for i in (1, 2, 3)], axis=1), axis=0)
    assert np.all(np.abs(d.std(0) / 1e-9 - 1) < 3 / np.sqrt(2 * d.shape[0]))
    assert np.all(np.abs([np.corrcoef(d[:-1, i], d[1:, i])[0, 1] for i in range(3)]) < 3 / np.sqrt(d.shape[0]))


def test_gnss_chain_smoothing_is_exact_for_quadratics_and_respects_gaps(gis_bin, tmp_path):
    scn = write_scenario(tmp_path / "s.ini", """
[scenario]
duration = 600
[trajectory]
vertical_amplitude = 0
[gnss]
model = chain
window = 4
gaps = 200:260
""")
    st, tr = sim(gis_bin, scn, tmp_path / "o", "--noise", "off")
    have = np.isfinite(st["rddot"])
    # level flight: r is smooth on the 4 s window and the quadratic fit is exact for it; what
    # is left is the integrator's own error on r (rtol 1e-12 x 6.4e6 m allows ~1e-6 m),
    # differentiated twice over the window: < 2e-7 m/s^2 (0.02 mGal)
    assert np.max(np.abs(st["rddot"][have] - tr["rddot"][have])) < 2e-7
    assert np.max(np.abs(st["r"][have] - tr["r"][have])) < 1e-6
    t = st["t"]
    # no GNSS inside the gap nor within half a window of it or of the ends
    assert not np.any(have[(t >= 198.0) & (t < 262.0)])
    assert not have[0] and have[(t > 5) & (t < 190)].all()


def test_point_mass_anomaly_agrees_with_harmonica_to_1_microgal(paper_noise_off):
    harmonica = pytest.importorskip("harmonica")
    from choclo.constants import GRAVITATIONAL_CONST
    _, tr, d = paper_noise_off
    m = read_csv(str(d / "masses.csv"))
    pick = np.arange(0, tr["t"].size, 97)
    coords = (tr["lon"][pick], tr["lat"][pick], tr["r"][pick])
    points = (m["lon"], m["lat"], m["radius"])
    masses = m["gm"] / GRAVITATIONAL_CONST
    kw = dict(coordinate_system="spherical", parallel=False)
    # harmonica's spherical point masses give the potential and g_z (radial, downward)
    gz = harmonica.point_gravity(coords, points, masses, field="g_z", **kw)
    mgal = 1e-5
    assert np.max(np.abs(gz + tr["g3"][pick] / mgal)) < 1e-3  # 1 µGal; g_z is downward
    assert np.max(np.abs(gz)) > 10.0  # the field is there: tens of mGal


@pytest.mark.parametrize("text, expect", [
    ("[scenario]\nduration = 100\nimu_rate = fast\n", ":3: [scenario] imu_rate: expected a finite number"),
    ("[trajectory]\nheading = 90\nsped = 50\n", ":3: [trajectory] sped: unknown key"),
    ("[scenario]\nimu_rate = 5000\n", ":2: [scenario] imu_rate: 5000 is outside"),
    ("[anomaly]\nmass = 1, 2, 3\n", ":2: [anomaly] mass: expected t_along"),
    ("[gnss]\ngaps = 10:5\n", ":2: [gnss] gaps: each gap needs t1 > t0"),
    ("just text\n", ":1: expected 'key = value'"),
    ("[imu]\ngrade = consumer\n", ":2: [imu] grade: expected paper (the per-sample keys), navigation"),
    ("[imu]\ngyro_white = 1e-6\ngrade = navigation\n",
     ": [imu] grade sets every sensor error of the platform IMU; give it or the per-sample keys"),
    ("[imu]\ngrade = tactical\naccel_bias = 1, 2, 3\n", ": [imu] grade sets every sensor error"),
])
def test_bad_scenario_names_line_and_key_and_writes_nothing(gis_bin, tmp_path, text, expect):
    scn = write_scenario(tmp_path / "bad.ini", text)
    out = tmp_path / "out"
    r = run_gis(gis_bin, "sim", scn, "-o", str(out))
    assert r.returncode == 1
    assert f"{scn}{expect}" in r.stderr, r.stderr
    assert not out.exists() or os.listdir(out) == []


def test_a_mass_fixed_to_the_earth_equals_the_same_mass_placed_along_the_track(gis_bin, tmp_path):
    """mass_geo (a survey's shared field) against mass (placed from the track): the same
    point, so the same truth anomaly to rounding; and a drift on the accelerometers grows
    the force error linearly."""
    line = ("[scenario]\nduration = 400\nimu_rate = 10\ngnss_rate = 10\n"
            "[trajectory]\nlat = 50\nlon = 8\nheading = 30\nspeed = 70\n")
    a = write_scenario(tmp_path / "a.ini", line + "[anomaly]\nmass = 250, 1500, 6000, 3e4\n")
    _, ta = sim(gis_bin, a, tmp_path / "a", "--noise", "off")
    m = read_csv(str(tmp_path / "a" / "masses.csv"))
    depth = 6378137.0 - m["radius"][0]
    b = write_scenario(tmp_path / "b.ini", line + "[anomaly]\nmass_geo = %.15f, %.15f, %.9f, 3e4\n"
                       % (m["lat"][0], m["lon"][0], depth))
    _, tb = sim(gis_bin, b, tmp_path / "b", "--noise", "off")
    assert np.max(np.abs(ta["g3"])) > 1e-5  # the mass is felt: more than 1 mGal
    assert np.max(np.abs(tb["g3"] - ta["g3"])) < 1e-9 * np.max(np.abs(ta["g3"])) + 1e-13
    # an accelerometer drift: the stream's f3 moves by drift·t against the same line without
    # (sensor errors on, the same seed, so everything but the drift cancels)
    c = write_scenario(tmp_path / "c.ini", line + "[anomaly]\nnone = 1\n[imu]\naccel_drift = 0, 0, 1e-8\n")
    d = write_scenario(tmp_path / "d.ini", line + "[anomaly]\nnone = 1\n")
    sc, _ = sim(gis_bin, c, tmp_path / "c")
    sd, _ = sim(gis_bin, d, tmp_path / "d")
    assert np.allclose(sc["f3"] - sd["f3"], 1e-8 * sc["t"], rtol=0.0, atol=1e-12)


def test_the_neighbouring_line_moves_every_mass_across_the_track_only(gis_bin, tmp_path):
    """gistools.realistic.neighbour_scenario: the line flown 4 km to the side. As gis sim
    places them, every mass of the neighbour is 4 km from the line's same mass, at the
    same depth (radius) and square to the heading (pymap3d's ENU at the mass), and the
    noise seed is another."""
    pymap3d = pytest.importorskip("pymap3d")
    from gistools import realistic
    scn = os.path.join(SCEN, "real_fresh_north.ini")  # heading 200°
    nb = str(tmp_path / "neighbour.ini")
    realistic.neighbour_scenario(scn, nb, 4000.0)
    text = open(nb).read()
    assert "seed = 1052" in text and "seed = 52\n" not in text
    sim(gis_bin, scn, tmp_path / "line")
    sim(gis_bin, nb, tmp_path / "nb")
    a, b = (read_csv(str(tmp_path / d / "masses.csv")) for d in ("line", "nb"))
    assert a["x"].size == b["x"].size == 4
    heading = np.radians(200.0)
    along = np.array([np.sin(heading), np.cos(heading)])  # east, north
    for i in range(4):
        lat0, lon0, h0 = pymap3d.ecef2geodetic(a["x"][i], a["y"][i], a["z"][i], deg=True)
        e, n, u = pymap3d.ecef2enu(b["x"][i], b["y"][i], b["z"][i], lat0, lon0, h0, deg=True)
        # 4 km horizontally at the line's mass; up only by the curvature over 4 km
        assert abs(np.hypot(e, n) - 4000.0) < 10.0, (i, e, n)
        assert abs(u) < 5.0, (i, u)
        assert abs(np.dot([e, n], along)) < 10.0, (i, e, n)
        assert abs(b["radius"][i] - a["radius"][i]) < 5.0
    with open(tmp_path / "geo.ini", "w") as fh:
        fh.write("[scenario]\nseed = 1\n[anomaly]\nmass_geo = 45, 30, 20000, 1e4\n")
    with pytest.raises(ValueError, match="mass_geo"):
        realistic.neighbour_scenario(str(tmp_path / "geo.ini"), str(tmp_path / "x.ini"), 4000.0)
    # without a seed of its own the neighbour would repeat the line's noise: refused
    with open(tmp_path / "noseed.ini", "w") as fh:
        fh.write("[scenario]\nduration = 100\n[anomaly]\nmass = 50, 0, 20000, 1e4\n")
    with pytest.raises(ValueError, match="no seed"):
        realistic.neighbour_scenario(str(tmp_path / "noseed.ini"), str(tmp_path / "y.ini"), 4000.0)


def test_a_scenario_states_one_seed_for_the_realisations_drawn_from_it(tmp_path):
    """gistools.realistic.scenario_seed, which the causal study's realisations start from:
    the shipped 65N line's seed, and a refusal for none or two (the study would not know
    which one the line is drawn with)."""
    from gistools import realistic
    assert realistic.scenario_seed(os.path.join(SCEN, "real_fresh_north.ini")) == 52
    for name, text in (("none.ini", "[scenario]\nduration = 100\n"),
                       ("two.ini", "[scenario]\nseed = 3\n[gnss]\nseed = 4 ; another\n")):
        with open(tmp_path / name, "w") as fh:
            fh.write(text)
        with pytest.raises(ValueError, match="seed = lines"):
            realistic.scenario_seed(str(tmp_path / name))


def test_the_causal_bound_of_a_realisation_is_drawn_with_its_noise(gis_bin, tmp_path):
    """gistools.realistic.causal_reference with a seed (the causal study's realisations):
    the clean line whose observation the causal bound filters is drawn with the line's own
    noise (the same IMU log to the last digit: the faults are in the GNSS only), the others
    of the bound's noise spectrum with noise of their own; without a seed, the scenario's."""
    from gistools import realistic
    text = open(os.path.join(SCEN, "real_fresh_north.ini")).read()
    text = text.replace("duration = 3600", "duration = 700").replace("jumps = 2000:5:0.25", "jumps = 400:5:0.25")
    scn = write_scenario(tmp_path / "short.ini", text.replace("float = 3000:3100", "float = 500:550"))

    def data_rows(path):
        return [ln for ln in open(path) if not ln.startswith("#")]
    for seed in (777, None):
        work = tmp_path / f"w{seed}"
        ref = realistic.causal_reference(gis_bin, scn, str(work), seed=seed)
        assert np.isfinite(ref["bound"]) and ref["bound"] > 0.0
        line = data_rows(work / "line" / "imu.csv")
        assert data_rows(work / "bound0" / "imu.csv") == line
        assert data_rows(work / "bound1" / "imu.csv") != line
    assert data_rows(tmp_path / "w777" / "line" / "imu.csv") != data_rows(tmp_path / "wNone" / "line" / "imu.csv")
