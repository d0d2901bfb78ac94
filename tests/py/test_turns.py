"""The survey pattern: straight legs joined by 180-degree turns (host/sim/track.c). The truth
flies the prescribed track; the turn has the rate and the geometry the keys ask for; the
strapdown simulator banks the airframe as a coordinated turn does; the front end carries the
level frame through the turn; and the study's straight comparison line passes over the leg's
ground at the leg's times. Each is checked against what follows from the keys alone."""
import os
import re

import numpy as np
import pytest

from conftest import ROOT, run_gis
from gisref.csvio import read_csv
from gistools import study

SURVEY = os.path.join(ROOT, "host", "scenarios", "strapdown_survey.ini")
T0 = 345600.0       # the GPS seconds of truth.csv's t = 0 (the IMU header's sim_t0)
A_EARTH = 6378137.0
SPEED = 55.0        # m/s, the scenario's
LEG, TURN, RAMP = 150.0, 60.0, 10.0  # s: the short pattern below
OMEGA = np.pi / (TURN - RAMP)         # rad/s, the steady turn rate that turns by pi


def pattern_scenario(tmp_path, **keys):
    """The shipped survey scenario cut to two legs with one turn, with keys overridden
    (None drops a key)."""
    base = dict(duration=2 * LEG + TURN, legs=2, leg_time=LEG, turn_time=TURN, turn_ramp=RAMP)
    base.update(keys)
    out = []
    for ln in open(SURVEY).read().splitlines():
        key = ln.split("=")[0].strip()
        if key in base:
            if base[key] is None:
                continue
            ln = f"{key} = {base[key]}"
        out.append(ln)
    path = tmp_path / "pattern.ini"
    path.write_text("\n".join(out) + "\n")
    return path


def aid_off(tmp_path):
    """A --config that turns the heading aid off."""
    path = tmp_path / "aid_off.ini"
    path.write_text("[strapdown]\nheading_aid_s = 0\n")
    return path


@pytest.fixture(scope="module")
def pattern(gis_bin, tmp_path_factory):
    """Two legs and one right turn, perfect sensors and GNSS, through the front end without
    the heading aid, which would turn the frame by what it measures."""
    d = tmp_path_factory.mktemp("pattern")
    r = run_gis(gis_bin, "sim", str(pattern_scenario(d)), "-o", str(d / "sim"), "--noise", "off")
    assert r.returncode == 0, r.stderr
    sim = d / "sim"
    r = run_gis(gis_bin, "run", str(sim / "imu_body.csv"), "--gnss", str(sim / "gnss.pos"),
                "--smooth", "-o", str(d / "est.csv"), "--platform-out", str(d / "platform.csv"),
                "--config", str(aid_off(d)))
    assert r.returncode == 0, r.stderr
    return d, sim, read_csv(str(sim / "truth.csv"))


def test_the_truth_flies_the_prescribed_legs(pattern):
    """The header's leg starts are the prescribed track; the autopilot's path error there is
    below 1 mm (measured 3e-6 m), and the second leg is flown south, 180 deg from the first."""
    _, sim, tr = pattern
    legs = study.pattern_legs(str(sim / "truth.csv"))
    assert [(lg["t0"], lg["t1"]) for lg in legs] == [(0.0, LEG), (LEG + TURN, 2 * LEG + TURN)]
    assert [lg["course"] for lg in legs] == [0.0, 180.0]
    for lg in legs:
        i = np.argmin(np.abs(tr["t"] - lg["t0"]))
        d_north = np.radians(tr["lat"][i] - lg["lat"]) * A_EARTH
        d_east = np.radians(tr["lon"][i] - lg["lon"]) * A_EARTH * np.cos(np.radians(lg["lat"]))
        assert np.hypot(d_north, d_east) < 1e-3
    on_leg2 = (tr["t"] > LEG + TURN + 10) & (tr["t"] < 2 * LEG + TURN)
    assert np.all(np.diff(tr["lat"][on_leg2]) < 0)


def test_the_turn_has_the_rate_and_the_ramps_asked_for(pattern):
    """In the steady part of the turn the horizontal specific force is the centripetal
    acceleration V*Omega, Omega = pi/(turn_time - turn_ramp), about what it is on the first leg
    (b: 0.03 m/s^2 of the normal field's and the Earth's rotation's horizontal parts in
    geocentric axes); tolerance 1.5e-2 m/s^2 (Coriolis, 2 Omega_E sin(lat) V = 5e-3, turns
    with the velocity). On the legs and at the turn's ends it is within 2e-2 of b: the bank
    ramps in, with no step."""
    _, _, tr = pattern
    t = tr["t"]
    fh = np.c_[tr["F1"], tr["F2"]]
    b = fh[(t > 70) & (t < LEG - 10)].mean(axis=0)
    dev = np.hypot(*(fh - b).T)
    steady = (t > LEG + RAMP + 1) & (t < LEG + TURN - RAMP - 1)
    assert np.max(np.abs(dev[steady] - SPEED * OMEGA)) < 1.5e-2, (dev[steady].min(), SPEED * OMEGA)
    legs = (t < LEG) | (t > LEG + TURN)
    assert np.max(dev[legs]) < 2e-2
    ends = (np.abs(t - LEG) < 0.05) | (np.abs(t - LEG - TURN) < 0.05)
    assert np.max(dev[ends]) < 2e-2
    # no step: the largest change over one 0.1 s truth interval is the ramp's slope
    # V Omega pi/(2 ramp) x 0.1 s, not a jump
    assert np.max(np.abs(np.diff(dev))) < 1.5 * SPEED * OMEGA * np.pi / (2 * RAMP) * 0.1


def test_the_airframe_banks_as_a_coordinated_turn(pattern):
    """The bank tan(phi) = V psi_dot / g puts the turn's centripetal force in the body's x-z
    plane: the body's lateral specific force, averaged over the steady turn, is below
    0.06 m/s^2 (the 1 deg roll turbulence moves it by 0.17 m/s^2 at its peak; over the 28 s
    it averages to a few hundredths), where the horizontal force is 2.3 m/s^2: no bank gives
    2.3, a bank to the wrong side 4.6."""
    _, sim, _ = pattern
    imu = read_csv(str(sim / "imu_body.csv"))
    t = imu["t"] - T0
    f_right = imu["dvy"] / 0.01
    steady = (t > LEG + RAMP + 1) & (t < LEG + TURN - RAMP - 1)
    assert abs(np.mean(f_right[steady])) < 0.06, np.mean(f_right[steady])
    # the bank is there: the vertical body force grows by 1/cos(bank) in the steady turn
    f_down = -imu["dvz"] / 0.01
    bank = np.arctan(SPEED * OMEGA / 9.80665)
    on_leg = (t > 70) & (t < LEG - 10)
    ratio = np.mean(f_down[steady]) / np.mean(f_down[on_leg])
    assert abs(ratio - 1.0 / np.cos(bank)) < 3e-3, (ratio, 1.0 / np.cos(bank))


def test_the_front_end_carries_the_level_frame_through_the_turn(pattern):
    """Perfect sensors: the front end's platform stream through the turn and on the leg after
    it is what it was on the leg before it, up to the one thing no strapdown INS measures on
    a line: its azimuth error. The heading is the GNSS course at the alignment (measured
    3.8e-6 rad off the IMU's here, from the trim and the misalignment), and an azimuth error
    turns the horizontal specific force F_h by itself. And the frame is level on the plumb
    line of the alignment window: tilted from the normal vertical by the deflection o/g
    (o: the window's horizontal anomaly, 7.3e-5 m/s^2 here), which turns F_h into F3 by
    -(o . F_h)/g: 2.6e-5 m/s^2 (2.6 mGal) at mid-turn. Tolerances: the horizontal F within
    1e-5 rad x |F_h| + 4e-6 m/s^2 (measured 3.3e-6 on the legs) of its error on the leg
    before the turn; before the turn 1.5e-5 m/s^2 about the offset o (test_strapdown's case;
    measured 9e-6 here); F3 2.5e-6 m/s^2 (0.25 mGal) about -(tilt . F_h)/g, with the tilt
    that the horizontal F shows on the leg before the turn (o plus the alignment's own 1e-6
    rad); what moves the tilt in the turn is the transport-rate error below, 1e-8 rad/s over
    the turn's 60 s times F_h (measured 1.1e-6);
    w 3e-8
    rad/s in the turn (the antenna's velocity, 1.5 m above the IMU, stands for the IMU's in
    the transport rate: 0.08 m/s at the bank's fastest rate; measured 1e-8) and 1e-9 on
    the legs."""
    d, _, tr = pattern
    plat = read_csv(str(d / "platform.csv"))
    t = plat["t"] - T0
    align = tr["t"] < 60.0
    before = (t > 70) & (t < LEG)
    after = t > LEG
    assert np.count_nonzero((t > LEG) & (t < LEG + TURN)) > 5000
    f_true = [np.interp(t, tr["t"], tr[f"F{i}"]) for i in (1, 2)]
    f_h = np.hypot(*f_true)
    offset = [np.mean(tr[f"g{i}"][align]) for i in (1, 2)]
    for i in (1, 2):
        err = plat[f"f{i}"] - f_true[i - 1] - offset[i - 1]
        assert np.max(np.abs(err[before])) < 1.5e-5, (i, np.max(np.abs(err[before])))
        moved = err - np.mean(err[before])
        assert np.all(np.abs(moved[after]) < 1e-5 * f_h[after] + 4e-6), (i, np.max(np.abs(moved[after])))
    # the frame's tilt as the leg before the turn shows it (the offset o and what the
    # alignment added to it), turned into F3 by the turn's F_h
    tilt = [np.mean((plat[f"f{i}"] - f_true[i - 1])[before]) for i in (1, 2)]
    coupled = -(tilt[0] * f_true[0] + tilt[1] * f_true[1]) / 9.80665
    err3 = plat["f3"] - np.interp(t, tr["t"], tr["F3"]) - coupled
    assert np.max(np.abs(coupled)) > 1e-5  # the coupling is what the check is about
    assert np.max(np.abs(err3)) < 2.5e-6, np.max(np.abs(err3))
    turn = (t > LEG) & (t < LEG + TURN)
    for i in (1, 2, 3):
        err = plat[f"w{i}"] - np.interp(t, tr["t"], tr[f"w{i}"])
        assert np.max(np.abs(err[turn])) < 3e-8, (i, np.max(np.abs(err[turn])))
        assert np.max(np.abs(err[~turn])) < 1e-9, (i, np.max(np.abs(err[~turn])))


def test_the_straight_comparison_line_flies_over_the_leg(gis_bin, pattern, tmp_path):
    """The study's straight line for leg 1 (flown south from the north, through the leg's
    start at the leg's start time) is within 1 mm of the pattern's track over the whole leg,
    and its anomaly is the pattern's there to 1e-6 mGal: the same Earth-fixed field."""
    _, sim, tr = pattern
    leg = study.pattern_legs(str(sim / "truth.csv"))[1]
    scn = tmp_path / "straight.ini"
    study.straight_leg_scenario(str(pattern_scenario(tmp_path)), leg, str(scn))
    text = scn.read_text()
    keys = [ln.split("=")[0].strip() for ln in text.splitlines() if "=" in ln]
    assert "legs" not in keys and "turn_time" not in keys and "heading = 180" in text
    r = run_gis(gis_bin, "sim", str(scn), "-o", str(tmp_path / "s"), "--noise", "off")
    assert r.returncode == 0, r.stderr
    st = read_csv(str(tmp_path / "s" / "truth.csv"))
    on = (tr["t"] >= leg["t0"]) & (tr["t"] <= leg["t1"])
    d_north = np.radians(st["lat"][on] - tr["lat"][on]) * A_EARTH
    d_east = np.radians(st["lon"][on] - tr["lon"][on]) * A_EARTH * np.cos(np.radians(leg["lat"]))
    assert np.max(np.hypot(d_north, d_east)) < 1e-3
    assert np.max(np.abs(st["g3"][on] - tr["g3"][on])) * 1e5 < 1e-6


@pytest.mark.parametrize("keys,words", [
    (dict(legs=2.5), "not a whole number"),
    (dict(legs=None), "need legs >= 2"),
    (dict(leg_time=None), "needs leg_time and turn_time"),
    (dict(turn_ramp=31), "at most half of turn_time"),
    (dict(duration=200), "ends before the last leg starts"),
    (dict(first_turn="up"), "expected right or left"),
])
def test_a_pattern_that_does_not_hold_together_is_refused(gis_bin, tmp_path, keys, words):
    r = run_gis(gis_bin, "sim", str(pattern_scenario(tmp_path, **keys)), "-o", str(tmp_path / "o"))
    assert r.returncode != 0
    assert words in r.stderr, r.stderr
    assert not (tmp_path / "o" / "truth.csv").exists()


@pytest.fixture(scope="module")
def crabbed(gis_bin, tmp_path_factory):
    """The same two legs flown with a crab angle of 1°, perfect sensors and GNSS."""
    d = tmp_path_factory.mktemp("crab")
    ini = pattern_scenario(d)
    assert ini.read_text().rstrip().splitlines()[-1].startswith("lever_arm")  # [strapdown] is last
    ini.write_text(ini.read_text() + "crab = 1\n")
    r = run_gis(gis_bin, "sim", str(ini), "-o", str(d / "sim"), "--noise", "off")
    assert r.returncode == 0, r.stderr
    return d / "sim"


def _aid_deg(stderr):
    """The heading aid's total correction (deg) from gis run's line."""
    m = re.search(r"heading aid: ([-+0-9.]+) deg over (\d+) windows", stderr)
    assert m, stderr
    return float(m.group(1)), int(m.group(2))


def test_the_heading_aid_finds_a_crab_angle_in_the_first_turn(gis_bin, crabbed, tmp_path):
    """A crab angle of 1° is a heading error of 1°: the heading is the GNSS course at the end
    of the alignment. The heading aid (docs/design.md §11c) measures it in the turn and turns
    the frame by -1° (the body points 1° right of its track): -1.000° within 0.03°
    (measured -1.003°). From 15 to 30 s into the turn the horizontal force is the truth's
    turned by less than 1e-3 rad (measured 1.9e-4; later in the turn the filter's
    levelling tilts the frame by a few 1e-4, which this measure also sees), with the aid off
    by 1.5e-2 to 2e-2 (measured 1.77e-2). Without the fit's jerk correction (aid_fit_s2) the
    first window alone lost 1.4e-3 rad."""
    tr = read_csv(str(crabbed / "truth.csv"))
    out = {}
    for tag, extra in (("on", []), ("off", ["--config", str(aid_off(tmp_path))])):
        r = run_gis(gis_bin, "run", str(crabbed / "imu_body.csv"), "--gnss", str(crabbed / "gnss.pos"),
                    "-o", str(tmp_path / f"{tag}.csv"), "--platform-out", str(tmp_path / f"pl_{tag}.csv"),
                    *extra)
        assert r.returncode == 0, r.stderr
        out[tag] = r.stderr
    applied, windows = _aid_deg(out["on"])
    assert abs(applied - (-1.0)) < 0.03 and windows >= 5, (applied, windows)
    assert "heading aid: off" in out["off"]
    head = open(tmp_path / "on.csv").read(20000)
    assert "# heading aid: " in head
    for tag, limit_lo, limit_hi in (("on", 0.0, 1e-3), ("off", 1.5e-2, 2e-2)):
        plat = read_csv(str(tmp_path / f"pl_{tag}.csv"))
        t = plat["t"] - T0
        f_true = [np.interp(t, tr["t"], tr[f"F{i}"]) for i in (1, 2)]
        after = (t > LEG + 15.0) & (t < LEG + 30.0)
        # the frame's heading error from the force in the turn's steady part after the
        # first windows (|F_h| 3.4 m/s^2): its turn away from the truth's
        cross = f_true[0] * plat["f2"] - f_true[1] * plat["f1"]
        dot = f_true[0] * plat["f1"] + f_true[1] * plat["f2"]
        ang = abs(np.arctan2(np.sum(cross[after]), np.sum(dot[after])))
        assert limit_lo <= ang < limit_hi, (tag, ang)


def test_a_heading_error_in_the_turn_is_named_by_the_velocity_watch(gis_bin, pattern, crabbed,
                                                                      tmp_path):
    """With the heading aid off, the crab angle's heading error stays: in the turn the GNSS
    velocity's innovations grow far above their σ, and the warning says that a heading
    error is a cause (docs/results.md §11 measured a window mean of 709 on the full
    pattern; the level flight of the same line, 0.4). The same pattern without crab gives
    no velocity warning."""
    d, _sim, _tr = pattern
    runs = {}
    for tag, sim in (("crab", crabbed), ("none", d / "sim")):
        runs[tag] = run_gis(gis_bin, "run", str(sim / "imu_body.csv"), "--gnss", str(sim / "gnss.pos"),
                            "-o", str(tmp_path / f"{tag}.csv"), "--config", str(aid_off(tmp_path)))
        assert runs[tag].returncode == 0, runs[tag].stderr
    assert "GNSS horizontal velocity innovations: mean NIS far from 1" in runs["crab"].stderr
    assert "the strapdown heading is off" in runs["crab"].stderr
    assert "GNSS horizontal velocity innovations" not in runs["none"].stderr
    assert "the strapdown heading is off" not in runs["none"].stderr


def test_a_strapdown_variant_changes_the_grade_or_the_crab_and_nothing_else(tmp_path):
    """study.strapdown_variant (--grade, --crab): the grade line replaced, a crab key added to
    [strapdown] (or replaced), every other line as it was; a scenario without [strapdown] is
    refused by name."""
    base = open(SURVEY).read().splitlines()
    path = study.strapdown_variant(SURVEY, str(tmp_path), grade="tactical", crab=1.5)
    out = open(path).read().splitlines()
    sd = out.index("[strapdown]")
    assert out[sd + 1] == "crab = 1.5"  # in [strapdown], where gis sim reads it
    assert [ln for ln in out if ln.startswith("grade")] == ["grade = tactical"]
    assert [ln for ln in out if not ln.startswith(("grade", "crab"))] == \
        [ln for ln in base if not ln.startswith("grade")]
    again = study.strapdown_variant(path, str(tmp_path / "b"), crab=-2)
    assert [ln for ln in open(again).read().splitlines() if ln.startswith("crab")] == ["crab = -2"]
    r = run_gis(os.path.join(ROOT, os.environ.get("BUILD", "build"), "gis"), "sim", path, "-o",
                str(tmp_path / "sim"), "--noise", "off")
    assert r.returncode == 0, r.stderr
    head = open(tmp_path / "sim" / "imu_body.csv").read(4000)
    assert "# grade=perfect" in head and "crab 1.5)" in head  # --noise off: the perfect grade
    plain = tmp_path / "plain.ini"
    plain.write_text("[scenario]\nduration = 60\n")
    with pytest.raises(ValueError, match="no \\[strapdown\\] section"):
        study.strapdown_variant(str(plain), str(tmp_path), crab=1.0)
