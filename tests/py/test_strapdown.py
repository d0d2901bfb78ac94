"""The strapdown path end to end: gis sim's body-frame log (gis-imu/1) through gis run's
front end (the flight library's analytic platform), held to the CVODE truth; the unit and
frame mistakes a user's log can carry, each refused before any output; the axes and the
rate form of the same log; the lever arm."""
import os
import re

import numpy as np
import pymap3d
import pytest

from conftest import ROOT, header_values, run_gis
from gisref.csvio import read_csv
from gistools.realistic import read_pos

SCEN = os.path.join(ROOT, "host", "scenarios")
T0 = 345600.0  # the GPS seconds of truth.csv's t = 0 (the IMU header's sim_t0)
G0 = 9.80665   # m/s^2 per g


def short_scenario(tmp_path, extra=""):
    """The shipped strapdown line cut to 600 s, without its gap, jump and float interval
    (those are the GNSS tests' business), with extra [strapdown] keys appended."""
    text = open(os.path.join(SCEN, "strapdown_fresh_north.ini")).read()
    lines = []
    for ln in text.splitlines():
        key = ln.split("=")[0].strip()
        if key == "duration":
            ln = "duration = 600"
        if key in ("gaps", "jumps", "float"):
            continue
        lines.append(ln)
    path = tmp_path / "line.ini"
    path.write_text("\n".join(lines) + "\n" + extra)
    return str(path)


def simulate(gis_bin, tmp_path, *extra_args, extra=""):
    out = tmp_path / "sim"
    r = run_gis(gis_bin, "sim", short_scenario(tmp_path, extra), "-o", str(out), *extra_args)
    assert r.returncode == 0, r.stderr
    return out


def run_line(gis_bin, imu, gnss, est, *extra):
    r = run_gis(gis_bin, "run", str(imu), "--gnss", str(gnss), "-o", str(est), "--smooth",
                *extra)
    assert r.returncode == 0, r.stderr
    return read_csv(str(est))


def g3_error_mgal(est, truth, col="g3_rts"):
    """Estimate minus truth (mGal) after the first 120 s (alignment and the filter's
    settling), at the estimate's epochs."""
    t = est["t"] - T0
    keep = t > 120.0
    g = np.interp(t[keep], truth["t"], truth["g3"])
    return (est[col][keep] - g) * 1e5


@pytest.fixture(scope="module")
def perfect(gis_bin, tmp_path_factory):
    """Error-free sensors and GNSS."""
    d = tmp_path_factory.mktemp("sd_perfect")
    sim = simulate(gis_bin, d, "--noise", "off")
    est = run_line(gis_bin, sim / "imu_body.csv", sim / "gnss.pos", d / "est.csv",
                   "--platform-out", str(d / "platform.csv"))
    return sim, est, read_csv(str(d / "platform.csv")), read_csv(str(sim / "truth.csv"))


def test_analytic_platform_equals_the_truths_platform(perfect):
    """With perfect sensors the front end's platform stream is the truth's, up to what no
    strapdown INS can know: the alignment levels the frame on the plumb line, so the
    horizontal specific force keeps the horizontal anomaly (the deflection of the vertical)
    of the 60 s alignment window as a constant offset. Tolerances: horizontal F 5e-6 m/s^2
    after that offset (a tilt of 5e-7 rad from turbulence over the window; measured 3e-6),
    F3 1e-6 m/s^2 (0.1 mGal; measured 2.8e-7), w 1e-9 rad/s (the navigation solution's
    rate from the GNSS fixes; measured 7e-11)."""
    _, _, plat, tr = perfect
    t = plat["t"] - T0
    align = tr["t"] < 60.0
    for i in (1, 2):
        offset = np.mean(tr[f"g{i}"][align])
        err = plat[f"f{i}"] - np.interp(t, tr["t"], tr[f"F{i}"])
        assert np.max(np.abs(err - offset)) < 5e-6, (i, offset, err.mean())
    err3 = plat["f3"] - np.interp(t, tr["t"], tr["F3"])
    assert np.max(np.abs(err3)) < 1e-6
    for i in (1, 2, 3):
        err = plat[f"w{i}"] - np.interp(t, tr["t"], tr[f"w{i}"])
        assert np.max(np.abs(err)) < 1e-9, i


def test_the_alignment_offset_is_the_deflection_not_a_fixed_error(perfect):
    """The check above would pass with any constant offset near zero if the anomaly were
    small; here it is not: the alignment window's horizontal anomaly is above 5e-6 m/s^2 in
    at least one axis, so the offset term is what makes the first test pass."""
    _, _, _, tr = perfect
    align = tr["t"] < 60.0
    assert max(abs(np.mean(tr["g1"][align])), abs(np.mean(tr["g2"][align]))) > 5e-6


def test_gravity_from_perfect_strapdown_sensors(perfect):
    """Error-free sensors and GNSS: what remains is the smoother's resolution of the
    anomaly and the start. Tolerance 1.2 mGal RMS, 1 mGal mean (measured 0.79 and 0.59)."""
    _, est, _, tr = perfect
    err = g3_error_mgal(est, tr)
    assert np.sqrt(np.mean(err ** 2)) < 1.2
    assert abs(err.mean()) < 1.0


def test_the_lever_arm_moves_the_radius_to_the_imu(gis_bin, perfect, tmp_path):
    """The antenna is 1.5 m above the IMU (lever_arm z = -1.5 in frd). With the header's
    lever arm zeroed the filter takes the antenna's radius for the IMU's: 1.517 m too high
    (1.5 cos(pitch) + 0.5 sin(2 deg)), so its normal gravity is 0.3086 mGal/m * 1.517 =
    0.468 mGal too weak and g3 comes out 0.468 mGal lower. Tolerance 0.05 mGal (the
    gradient differs from 0.3086 by 0.3% at 65 deg, the pitch wanders by 0.5 deg)."""
    sim, est, _, tr = perfect
    body = (sim / "imu_body.csv").read_text()
    assert "# lever_arm=0.5,0,-1.5\n" in body
    nolever = tmp_path / "nolever.csv"
    nolever.write_text(body.replace("# lever_arm=0.5,0,-1.5\n", "# lever_arm=0,0,0\n"))
    est0 = run_line(gis_bin, nolever, sim / "gnss.pos", tmp_path / "est0.csv")
    shift = np.mean(g3_error_mgal(est0, tr) - g3_error_mgal(est, tr))
    assert abs(shift - (-0.468)) < 0.05, shift


def test_the_simulated_antenna_flies_at_the_lever_arm(perfect):
    """gnss.pos is the antenna's, gnss_imu.pos the same fixes at the IMU. Their ECEF
    difference (pymap3d), in the local axes of the geocentric vertical (the platform's), is
    C(q_bp) l: with l = (0.5, 0, -1.5) m frd and the IMU pitched 1.8 deg (2 deg of trim, -0.2
    of mounting), 0.5 cos 1.8 - 1.5 sin 1.8 = 0.4526 m along the heading and 0.5 sin 1.8 +
    1.5 cos 1.8 = 1.5150 m up; across, 1.5 sin(roll): 2.6 mm from the 0.1 deg of mounting
    roll, swinging with the roll turbulence (1 deg at 7 s and 0.5 deg at 2.6 s: RMS 0.79
    deg, 20.7 mm). Tolerances 2 mm on the means (the pitch turbulence's 0.5 deg and the
    files' 0.1 mm rounding), 10 % on the swing. A pitch of the wrong sign gives 0.547 m."""
    sim = perfect[0]
    ant, imu = read_pos(str(sim / "gnss.pos")), read_pos(str(sim / "gnss_imu.pos"))
    assert np.array_equal(ant["t"], imu["t"])
    xa = np.array(pymap3d.geodetic2ecef(ant["lat"], ant["lon"], ant["h"]))
    xi = np.array(pymap3d.geodetic2ecef(imu["lat"], imu["lon"], imu["h"]))
    d = xa - xi
    lat = np.arctan2(xi[2], np.hypot(xi[0], xi[1]))
    lon = np.radians(imu["lon"])
    east = -np.sin(lon) * d[0] + np.cos(lon) * d[1]
    north = -np.sin(lat) * np.cos(lon) * d[0] - np.sin(lat) * np.sin(lon) * d[1] + np.cos(lat) * d[2]
    up = np.cos(lat) * np.cos(lon) * d[0] + np.cos(lat) * np.sin(lon) * d[1] + np.sin(lat) * d[2]
    psi = np.radians(float(header_values(sim / "imu_body.csv", "# ")["truth_heading_deg"].split()[0]))
    along = east * np.sin(psi) + north * np.cos(psi)
    across = east * np.cos(psi) - north * np.sin(psi)  # positive to the right
    assert abs(along.mean() - 0.4526) < 2e-3, along.mean()
    assert abs(up.mean() - 1.5150) < 2e-3, up.mean()
    assert abs(across.mean() - 0.0026) < 2e-3, across.mean()
    assert abs(across.std() - 0.0207) < 0.1 * 0.0207, across.std()


def test_the_lever_arm_takes_the_antenna_to_the_imu(gis_bin, perfect, tmp_path):
    """The antenna's fixes with the log's lever arm give the line of the IMU's fixes with no
    lever arm: the antenna pass turns the lever arm with the attitude at each fix, the
    alignment window's included, and takes it off before the radius and the velocity fits.
    Tolerances: g3_rts 0.01 mGal RMS (measured 4e-4), the platform stream's horizontal F
    1e-5 m/s^2 (a tilt of 1e-6 rad; measured 1.2e-6, the platform's own turn over the
    alignment window that the pass neglects; without the pass the alignment levels the
    frame on the antenna's swing, 6e-4), the position columns 1e-8 deg and 1 mm (the
    files' rounding is 1e-9 deg and 0.1 mm)."""
    sim, est, plat, _ = perfect
    body = (sim / "imu_body.csv").read_text()
    nolever = tmp_path / "nolever.csv"
    nolever.write_text(body.replace("# lever_arm=0.5,0,-1.5\n", "# lever_arm=0,0,0\n"))
    ref = run_line(gis_bin, nolever, sim / "gnss_imu.pos", tmp_path / "ref.csv",
                   "--platform-out", str(tmp_path / "ref_platform.csv"))
    ref_plat = read_csv(str(tmp_path / "ref_platform.csv"))
    d = (est["g3_rts"] - ref["g3_rts"]) * 1e5
    assert np.sqrt(np.nanmean(d ** 2)) < 0.01
    for k in ("f1", "f2"):
        assert np.max(np.abs(plat[k] - ref_plat[k])) < 1e-5, k
    assert np.max(np.abs(est["lat_gd"] - ref["lat_gd"])) < 1e-8
    assert np.max(np.abs(est["lon"] - ref["lon"])) < 1e-8
    assert np.max(np.abs(est["h"] - ref["h"])) < 1e-3
    head = open(sim.parent / "est.csv").read(8000)
    assert "# lever arm: 0.5, 0, -1.5 m (body axes frd, IMU to antenna) taken off each" in head
    assert "# lever arm: none" in open(tmp_path / "ref.csv").read(8000)


def rewrite(src, dst, header_fn=None, row_fn=None, names=None):
    """A copy of a gis-imu/1 file with its header lines, column names or rows changed."""
    out = []
    with open(src) as fh:
        lines = fh.read().splitlines()
    i = 0
    while lines[i].startswith("#"):
        h = header_fn(lines[i]) if header_fn else lines[i]
        if h is not None:
            out.append(h)
        i += 1
    out.append(names if names else lines[i])
    for ln in lines[i + 1:]:
        v = np.array([float(x) for x in ln.split(",")])
        if row_fn:
            v = row_fn(v)
        out.append(",".join(repr(float(x)) for x in v))
    dst.write_text("\n".join(out) + "\n")
    return dst


@pytest.fixture(scope="module")
def first_seconds(perfect, tmp_path_factory):
    """The first 70 s of the perfect log: the checks look at its first second, and the run
    needs the 60 s alignment behind it to give any output."""
    sim = perfect[0]
    d = tmp_path_factory.mktemp("sd_cut")
    src = d / "head.csv"
    with open(sim / "imu_body.csv") as fh:
        lines = []
        for ln in fh:
            lines.append(ln)
            if len(lines) > 7040:
                break
    src.write_text("".join(lines))
    return src, sim / "gnss.pos"


def refused(gis_bin, imu, gnss, tmp_path, *words):
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(imu), "--gnss", str(gnss), "-o", str(est))
    assert r.returncode != 0, r.stderr
    for w in words:
        assert w in r.stderr, r.stderr
    assert not est.exists(), "a refused run left an output file"
    return r.stderr


def test_the_cut_log_itself_is_accepted(gis_bin, first_seconds, tmp_path):
    """The refusals below are of changes to this file, which alone runs."""
    imu, gnss = first_seconds
    r = run_gis(gis_bin, "run", str(imu), "--gnss", str(gnss), "-o", str(tmp_path / "e.csv"))
    assert r.returncode == 0, r.stderr


def test_a_log_shorter_than_the_alignment_is_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    short = tmp_path / "short.csv"
    short.write_text("".join(open(imu).readlines()[:3000]))
    refused(gis_bin, short, gnss, tmp_path, "alignment")


def test_accelerometer_in_g_is_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    bad = rewrite(imu, tmp_path / "g.csv", row_fn=lambda v: np.r_[v[:4], v[4:] / G0])
    refused(gis_bin, bad, gnss, tmp_path, "in g")


def test_gyro_in_degrees_is_refused(gis_bin, first_seconds, tmp_path):
    """In turbulence (roll 1 deg at 7 s): the gyros' turn is 57 times what the
    accelerometers see."""
    imu, gnss = first_seconds
    bad = rewrite(imu, tmp_path / "deg.csv",
                  row_fn=lambda v: np.r_[v[:1], np.degrees(v[1:4]), v[4:]])
    refused(gis_bin, bad, gnss, tmp_path, "degrees")


def test_gyro_in_degrees_at_rest_is_refused(gis_bin, first_seconds, tmp_path):
    """At rest the only rate is the Earth's: read in degrees it is 4.18e-3 rad/s. The rest
    log has the perfect log's first specific force and the Earth's rate along one axis."""
    imu, gnss = first_seconds
    first = {}

    def at_rest(v):
        if not first:
            first["dv"] = v[4:].copy()
        h = 0.01
        w = np.degrees(7.292115e-5) * h
        return np.r_[v[:1], w * 0.4, w * 0.0, -w * 0.9165, first["dv"]]

    bad = rewrite(imu, tmp_path / "rest.csv", row_fn=at_rest)
    refused(gis_bin, bad, gnss, tmp_path, "Earth's rate", "degrees")


def test_rates_labelled_as_increments_are_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    bad = rewrite(imu, tmp_path / "r.csv", row_fn=lambda v: np.r_[v[:1], v[1:] / 0.01])
    refused(gis_bin, bad, gnss, tmp_path, "hold rates", "wx")


def test_increments_labelled_as_rates_are_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    bad = rewrite(imu, tmp_path / "i.csv", names="t,wx,wy,wz,ax,ay,az")
    refused(gis_bin, bad, gnss, tmp_path, "hold increments", "dthx")


def test_z_axis_of_the_wrong_sign_is_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    bad = rewrite(imu, tmp_path / "z.csv",
                  row_fn=lambda v: np.r_[v[:3], -v[3], v[4:6], -v[6]])
    refused(gis_bin, bad, gnss, tmp_path, "+z", "wrong sign")


def test_frd_log_said_to_be_flu_is_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    bad = rewrite(imu, tmp_path / "flu.csv",
                  header_fn=lambda h: "# axes=flu" if h == "# axes=frd" else h)
    refused(gis_bin, bad, gnss, tmp_path, "# axes=frd")


def test_a_log_without_its_axes_is_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    bad = rewrite(imu, tmp_path / "noaxes.csv",
                  header_fn=lambda h: None if h.startswith("# axes=") else h)
    refused(gis_bin, bad, gnss, tmp_path, "axes")


def test_a_missing_sample_is_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    n = {"i": 0}

    def hole(v):
        n["i"] += 1
        if n["i"] == 300:
            v = v.copy()
            v[5] = np.nan
        return v

    bad = rewrite(imu, tmp_path / "nan.csv", row_fn=hole)
    refused(gis_bin, bad, gnss, tmp_path, "not a finite number")


def test_a_strapdown_log_needs_the_gnss_solution(gis_bin, first_seconds, tmp_path):
    imu, _ = first_seconds
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(imu), "-o", str(est))
    assert r.returncode != 0
    assert "--gnss" in r.stderr, r.stderr
    assert not est.exists()


@pytest.mark.parametrize("keys,tol", [("axes = flu\n", 1e-9), ("output = rates\n", 0.05)])
def test_the_same_line_in_flu_axes_or_as_rates(gis_bin, perfect, tmp_path, keys, tol):
    """The same motion logged in flu axes is the same numbers with y and z negated: the
    estimate is the frd one to rounding (1e-9 mGal). Logged as rates, the host's trapezoid
    to increments loses the curvature of the motion within a sample (second order in the
    0.01 s interval): tolerance 0.05 mGal RMS of the difference."""
    sim, est, _, tr = perfect
    other = simulate(gis_bin, tmp_path, "--noise", "off", extra="[strapdown]\n" + keys)
    head = (other / "imu_body.csv").read_text(errors="replace")[:4000]
    assert ("axes=flu" in head) == ("flu" in keys)
    assert ("wx,wy,wz" in head) == ("rates" in keys)
    est2 = run_line(gis_bin, other / "imu_body.csv", other / "gnss.pos", tmp_path / "e.csv")
    d = g3_error_mgal(est2, tr) - g3_error_mgal(est, tr)
    assert np.sqrt(np.mean(d ** 2)) < tol


@pytest.fixture(scope="module")
def noisy(gis_bin, tmp_path_factory):
    """Navigation-grade sensors and the centimetre GNSS solution; the same line through
    the strapdown front end and through a platform stream with the same sensors' errors
    (imu_ref.csv), each told the per-sample noise of the grade."""
    d = tmp_path_factory.mktemp("sd_noisy")
    sim = simulate(gis_bin, d)
    cfg = d / "nav.ini"
    # navigation grade at 100 Hz: ARW 0.0018 deg/sqrt(h) -> 5.2e-6 rad per sample;
    # VRW 10 ug/sqrt(Hz) -> 9.8e-4 m/s^2 per sample
    cfg.write_text("[sensors]\ngyro_sigma = 5.2e-6\naccel_h_sigma = 9.8e-4\n"
                   "accel_v_sigma = 9.8e-4\n")
    sd = run_line(gis_bin, sim / "imu_body.csv", sim / "gnss.pos", d / "sd.csv",
                  "--config", str(cfg))
    pl = run_line(gis_bin, sim / "imu_ref.csv", sim / "gnss.pos", d / "pl.csv",
                  "--config", str(cfg))
    return sd, pl, read_csv(str(sim / "truth.csv"))


def test_noisy_strapdown_within_the_platforms_accuracy(noisy):
    """The analytic platform against a physical one carrying the same sensors' errors:
    a posteriori within 1.15x in RMS about the mean, and that RMS below 3 mGal against
    the truth. The mean is the vertical accelerometer's bias (25 ug of turn-on bias plus
    its instability, some 30 mGal), which no survey line separates from gravity without a
    tie to a base station; the two paths, with the same accelerometers, must agree on it
    to 1 mGal."""
    sd, pl, tr = noisy
    e_sd = g3_error_mgal(sd, tr)
    e_pl = g3_error_mgal(pl, tr)
    print("strapdown std %.3f mean %.3f; platform std %.3f mean %.3f mGal"
          % (np.std(e_sd), e_sd.mean(), np.std(e_pl), e_pl.mean()))
    assert np.std(e_sd) < 1.15 * np.std(e_pl) + 0.05, (np.std(e_sd), np.std(e_pl))
    assert np.std(e_sd) < 3.0
    assert abs(e_sd.mean() - e_pl.mean()) < 1.0


def header_config(est_path):
    """The '# config: key = value' lines and the datasheet note of an estimate's header."""
    cfg = {k: v.split(";")[0].strip() for k, v in header_values(est_path, "# config: ").items()}
    with open(est_path) as fh:
        note = next((ln for ln in fh if ln.startswith("# sensors from the IMU's datasheet:")), "")
    return cfg, note


def with_datasheet(src, dst, arw, vrw, bias_ug, gyro_bias=0.002, scale_ppm=50, instab_ug=0,
                   instab_s=3600):
    def header(h):
        for key, val in (("gyro_arw_deg_per_sqrt_h", arw), ("accel_vrw_ug_per_sqrt_hz", vrw),
                         ("accel_bias_ug", bias_ug), ("gyro_bias_deg_per_h", gyro_bias),
                         ("accel_scale_factor_ppm", scale_ppm),
                         ("accel_bias_instability_ug", instab_ug),
                         ("accel_bias_instability_s", instab_s)):
            if val is None and h.startswith(f"# {key}="):
                return None
            if h.startswith(f"# {key}="):
                return f"# {key}={val}"
        return h
    return rewrite(src, dst, header_fn=header)


def run_short(gis_bin, imu, gnss, tmp_path, *extra):
    est = tmp_path / "est.csv"
    r = run_gis(gis_bin, "run", str(imu), "--gnss", str(gnss), "-o", str(est), *extra)
    return r, est


def test_datasheet_figures_of_the_log_header_become_the_per_sample_sigma(gis_bin, first_seconds,
                                                                          tmp_path):
    """ARW 0.0018 deg/sqrt(h) at 100 Hz is 0.0018 * (pi/180) / 60 / sqrt(0.01) = 5.236e-6
    rad/s; VRW 10 ug/sqrt(Hz) is 10 * 9.80665e-6 / sqrt(0.01) = 9.807e-4 m/s^2; a 25 ug bias
    and a 50 ppm scale factor (of the 1 g the vertical accelerometer carries: 50 ug, an
    independent constant) are the initial sigma of f3, sqrt(25^2 + 50^2) * 9.80665e-6 =
    5.482e-4 m/s^2; without the scale factor 2.452e-4. Relative tolerance 1e-6 (the header
    prints 15 digits; h is the mean of 100 intervals of a 0.01 s grid)."""
    imu, gnss = first_seconds
    log = with_datasheet(imu, tmp_path / "sheet.csv", 0.0018, 10, 25)
    r, est = run_short(gis_bin, log, gnss, tmp_path)
    assert r.returncode == 0, r.stderr
    cfg, note = header_config(est)
    h = 0.01
    assert float(cfg["gyro_sigma"]) == pytest.approx(0.0018 * np.pi / 180 / 60 / np.sqrt(h), rel=1e-6)
    assert float(cfg["accel_h_sigma"]) == pytest.approx(10 * 9.80665e-6 / np.sqrt(h), rel=1e-6)
    assert float(cfg["accel_v_sigma"]) == pytest.approx(10 * 9.80665e-6 / np.sqrt(h), rel=1e-6)
    assert float(cfg["f3_sigma0"]) == pytest.approx(np.hypot(25, 50) * 9.80665e-6, rel=1e-6)
    assert "from 25 ug and 50 ppm of 1 g" in note
    assert "gyro bias 0.002 deg/h recorded, not used" in note
    assert "gyro bias" in r.stderr
    log = with_datasheet(imu, tmp_path / "sheet0.csv", 0.0018, 10, 25, scale_ppm=0)
    est.unlink()
    r, est = run_short(gis_bin, log, gnss, tmp_path)
    assert r.returncode == 0, r.stderr
    assert float(header_config(est)[0]["f3_sigma0"]) == pytest.approx(25 * 9.80665e-6, rel=1e-6)
    # a bias instability's value at the start is one more independent constant: 2 ug
    log = with_datasheet(imu, tmp_path / "sheet2.csv", 0.0018, 10, 25, instab_ug=2)
    est.unlink()
    r, est = run_short(gis_bin, log, gnss, tmp_path)
    assert r.returncode == 0, r.stderr
    cfg, note = header_config(est)
    assert float(cfg["f3_sigma0"]) == pytest.approx(np.sqrt(25 ** 2 + 50 ** 2 + 2 ** 2) * 9.80665e-6,
                                                    rel=1e-6)
    assert "from 25 ug and 50 ppm of 1 g and 2 ug of instability" in note


def test_the_bias_instability_wanders_into_the_smoothed_sigma_given_f3(gis_bin, first_seconds,
                                                                       tmp_path):
    """With a 2 ug instability over 3600 s stated, gis run --smooth's g3_rts_sigma_tied² grows
    by the instability's departure from the line's mean at each row (bias_drift.h,
    test_bias_drift.py: its closed form against a quadrature and a Monte Carlo), computed
    here from the rows' times alone; everything else is as without it (the same f3_sigma0,
    kept equal by stating it). Tolerance: 1e-6 of the added variance (the columns print 15
    digits; their difference of squares loses up to 4 of them)."""
    imu, gnss = first_seconds
    cfg_file = tmp_path / "f3.ini"
    cfg_file.write_text("[anomaly]\nf3_sigma0 = 5e-4\n")
    runs = {}
    for label, bi in (("with", 2), ("without", 0)):
        log = with_datasheet(imu, tmp_path / f"{label}.csv", 0.0018, 10, 0, scale_ppm=0,
                             instab_ug=bi)
        est = tmp_path / f"{label}_est.csv"
        r = run_gis(gis_bin, "run", str(log), "--gnss", str(gnss), "-o", str(est), "--smooth",
                    "--config", str(cfg_file), "--config-out", str(tmp_path / f"{label}.ini"))
        assert r.returncode == 0, r.stderr
        runs[label] = read_csv(str(est))
        # the run's summary states the mean of the column (3 significant digits)
        stated = re.search(r"smoothed g3: mean sigma given f3 ([\d.e+-]+) mGal", r.stderr)
        assert stated, r.stderr
        col = runs[label]["g3_rts_sigma_tied"]
        assert float(stated.group(1)) == pytest.approx(1e5 * np.nanmean(col), rel=5e-3)
    a, b = runs["with"], runs["without"]
    # the next line's configuration keeps the instability (it is no per-sample sigma): the
    # platform stream of this log run with it alone gives the same smoothed sigma given f3
    nxt = (tmp_path / "with.ini").read_text()
    assert "accel_bias_instability_ug = 2\n" in nxt and "accel_bias_instability_s = 3600\n" in nxt
    assert "accel_bias_instability" not in (tmp_path / "without.ini").read_text()
    r = run_gis(gis_bin, "run", str(tmp_path / "without.csv"), "--gnss", str(gnss), "-o",
                str(tmp_path / "again.csv"), "--smooth", "--config", str(tmp_path / "with.ini"))
    assert r.returncode == 0, r.stderr
    again = read_csv(str(tmp_path / "again.csv"))
    assert np.allclose(again["g3_rts_sigma_tied"], a["g3_rts_sigma_tied"], rtol=1e-12, equal_nan=True)
    assert np.array_equal(a["g3_rts"], b["g3_rts"], equal_nan=True)
    assert np.array_equal(a["g3_rts_sigma"], b["g3_rts_sigma"], equal_nan=True)
    t = a["t"]
    sigma, tau = 2 * 9.80665e-6, 3600.0
    u, w, L = (t - t[0]) / tau, (t[-1] - t) / tau, (t[-1] - t[0]) / tau
    # E[(b(t) - mean)^2] = s^2 - 2 Cov(b(t), mean) + Var(mean), each term from the
    # autocovariance s^2 exp(-|t - s|/tau) integrated over the span
    cov = sigma ** 2 * tau / (t[-1] - t[0]) * (2 - np.exp(-u) - np.exp(-w))
    var_mean = 2 * sigma ** 2 * tau / (t[-1] - t[0]) * (1 - (1 - np.exp(-L)) / L)
    want = sigma ** 2 - 2 * cov + var_mean
    ok = np.isfinite(a["g3_rts_sigma_tied"])
    assert ok.sum() > 900  # the 10 s after the alignment at 100 Hz
    got = a["g3_rts_sigma_tied"][ok] ** 2 - b["g3_rts_sigma_tied"][ok] ** 2
    assert np.allclose(got, want[ok], rtol=1e-6, atol=1e-6 * want.max()), \
        np.max(np.abs(got - want[ok])) / want.max()


@pytest.mark.parametrize("sheet, words", [
    ({"instab_ug": 2, "instab_s": None}, "accel_bias_instability_ug needs accel_bias_instability_s"),
    ({"instab_ug": 2, "instab_s": 0}, "accel_bias_instability_ug needs accel_bias_instability_s"),
    ({"instab_ug": None, "instab_s": 3600}, "accel_bias_instability_s is the correlation time"),
])
def test_a_bias_instability_without_its_correlation_time_is_refused(gis_bin, first_seconds,
                                                                    tmp_path, sheet, words):
    imu, gnss = first_seconds
    log = with_datasheet(imu, tmp_path / "sheet.csv", 0.0018, 10, 25, **sheet)
    refused(gis_bin, log, gnss, tmp_path, words, "sheet.csv")


def test_configuration_keys_override_the_log_header(gis_bin, first_seconds, tmp_path):
    """A --config datasheet figure replaces the header's; a --config per-sample sigma keeps
    the header's figure for it from being used; both forms of one figure in a file are
    refused."""
    imu, gnss = first_seconds
    log = with_datasheet(imu, tmp_path / "sheet.csv", 0.0018, 10, 25)
    cfg_file = tmp_path / "c.ini"
    cfg_file.write_text("[sensors]\ngyro_arw_deg_per_sqrt_h = 0.1\n")
    r, est = run_short(gis_bin, log, gnss, tmp_path, "--config", str(cfg_file))
    assert r.returncode == 0, r.stderr
    cfg, _ = header_config(est)
    assert float(cfg["gyro_sigma"]) == pytest.approx(0.1 * np.pi / 180 / 60 / 0.1, rel=1e-6)
    assert float(cfg["accel_h_sigma"]) == pytest.approx(10 * 9.80665e-6 / 0.1, rel=1e-6)
    cfg_file.write_text("[sensors]\ngyro_sigma = 3e-5\n")
    est.unlink()
    r, est = run_short(gis_bin, log, gnss, tmp_path, "--config", str(cfg_file))
    assert r.returncode == 0, r.stderr
    cfg, _ = header_config(est)
    assert float(cfg["gyro_sigma"]) == pytest.approx(3e-5, rel=1e-9)
    assert float(cfg["accel_h_sigma"]) == pytest.approx(10 * 9.80665e-6 / 0.1, rel=1e-6)
    cfg_file.write_text("[sensors]\ngyro_sigma = 3e-5\ngyro_arw_deg_per_sqrt_h = 0.1\n")
    est.unlink()
    r, est = run_short(gis_bin, log, gnss, tmp_path, "--config", str(cfg_file))
    assert r.returncode != 0 and "keep one" in r.stderr, r.stderr
    assert not est.exists()


def test_a_bad_datasheet_figure_in_the_header_is_refused(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    log = with_datasheet(imu, tmp_path / "sheet.csv", -0.5, 10, 25)
    refused(gis_bin, log, gnss, tmp_path, "gyro_arw_deg_per_sqrt_h=-0.5", "finite number >= 0")


def test_zero_figures_keep_the_configured_sigma(gis_bin, first_seconds, tmp_path):
    """A perfect sensor's header (gis sim --noise off writes 0) leaves the configuration's
    sigma, since the filter needs sigma > 0: the paper's default gyro sigma, 0.001 deg/h."""
    imu, gnss = first_seconds
    r, est = run_short(gis_bin, imu, gnss, tmp_path)
    assert r.returncode == 0, r.stderr
    cfg, _ = header_config(est)
    assert float(cfg["gyro_sigma"]) == pytest.approx(0.001 * np.pi / 180 / 3600, rel=1e-6)


def test_the_platform_stream_takes_the_datasheet_keys(gis_bin, perfect, tmp_path):
    """The same keys in --config for a platform IMU log (gis sim's imu.csv, 100 Hz)."""
    sim = perfect[0]
    cfg_file = tmp_path / "c.ini"
    cfg_file.write_text("[sensors]\ngyro_arw_deg_per_sqrt_h = 0.0018\naccel_vrw_ug_per_sqrt_hz = 10\n")
    r, est = run_short(gis_bin, sim / "imu.csv", sim / "gnss.pos", tmp_path, "--config", str(cfg_file))
    assert r.returncode == 0, r.stderr
    cfg, note = header_config(est)
    assert float(cfg["gyro_sigma"]) == pytest.approx(0.0018 * np.pi / 180 / 60 / 0.1, rel=1e-6)
    assert "0.01 s interval" in note


def as_kfgins(src, dst):
    """The rows of a gis-imu/1 log (frd increments, GPS seconds of week) as KF-GINS text:
    seven blank-separated columns, no header."""
    with open(src) as fh:
        rows = [ln.strip().replace(",", "   ") for ln in fh if ln[:1].isdigit()]
    dst.write_text("\n".join(rows) + "\n")
    return dst


def test_kfgins_text_is_the_same_log(gis_bin, first_seconds, tmp_path):
    """The same increments as KF-GINS text (--imu-format kfgins --week N), with the lever arm
    and the datasheet of the log's header given by --config (KF-GINS text has no header),
    give the estimate of the gis-imu/1 log to the last digit: the same numbers reach the
    same code."""
    imu, gnss = first_seconds
    kf = as_kfgins(imu, tmp_path / "imu.txt")
    keys = ("gyro_arw_deg_per_sqrt_h", "gyro_bias_deg_per_h", "accel_vrw_ug_per_sqrt_hz",
            "accel_bias_ug", "accel_scale_factor_ppm", "accel_bias_instability_ug",
            "accel_bias_instability_s")
    sheet = {k: ln.split("=", 1)[1].strip() for ln in open(imu) if ln.startswith("# ")
             for k in keys if ln[2:].startswith(k + "=")}
    assert len(sheet) == 7, sheet
    cfg_file = tmp_path / "lever.ini"
    cfg_file.write_text("[strapdown]\nlever_arm = 0.5, 0, -1.5\n[sensors]\n"
                        + "".join(f"{k} = {v}\n" for k, v in sheet.items()))
    r1 = run_gis(gis_bin, "run", str(kf), "--imu-format", "kfgins", "--week", "2345", "--gnss",
                 str(gnss), "--config", str(cfg_file), "-o", str(tmp_path / "kf.csv"))
    assert r1.returncode == 0, r1.stderr
    r2 = run_gis(gis_bin, "run", str(imu), "--gnss", str(gnss), "-o", str(tmp_path / "csv.csv"))
    assert r2.returncode == 0, r2.stderr
    rows = [[ln for ln in open(tmp_path / name) if not ln.startswith("#")]
            for name in ("kf.csv", "csv.csv")]
    assert len(rows[0]) > 1000 and rows[0] == rows[1]


def test_the_config_lever_arm_overrides_the_header(gis_bin, first_seconds, tmp_path):
    """[strapdown] lever_arm = 0, 0, 0 over the header's (0.5, 0, -1.5): the estimate is that
    of the log with its header's lever arm zeroed, and no longer the original's."""
    imu, gnss = first_seconds
    zero_hdr = rewrite(imu, tmp_path / "z.csv",
                       header_fn=lambda h: "# lever_arm=0,0,0" if h.startswith("# lever_arm=") else h)
    cfg_file = tmp_path / "lever.ini"
    cfg_file.write_text("[strapdown]\nlever_arm = 0 0 0\n")
    outs = {}
    for name, log, extra in (("cfg", imu, ["--config", str(cfg_file)]), ("hdr", zero_hdr, []),
                             ("orig", imu, [])):
        r = run_gis(gis_bin, "run", str(log), "--gnss", str(gnss), "-o", str(tmp_path / f"{name}.csv"),
                    *extra)
        assert r.returncode == 0, r.stderr
        outs[name] = [ln for ln in open(tmp_path / f"{name}.csv") if not ln.startswith("#")]
    assert outs["cfg"] == outs["hdr"]
    assert outs["cfg"] != outs["orig"]


def test_kfgins_refusals(gis_bin, first_seconds, tmp_path):
    imu, gnss = first_seconds
    kf = as_kfgins(imu, tmp_path / "imu.txt")
    est = tmp_path / "e.csv"
    r = run_gis(gis_bin, "run", str(kf), "--imu-format", "kfgins", "--gnss", str(gnss), "-o", str(est))
    assert r.returncode == 2 and "--week" in r.stderr, r.stderr
    # a CSV log given as KF-GINS text: named as not that format
    r = run_gis(gis_bin, "run", str(imu), "--imu-format", "kfgins", "--week", "2345", "--gnss",
                str(gnss), "-o", str(est))
    assert r.returncode == 1 and "not a KF-GINS IMU text file" in r.stderr, r.stderr
    # six columns
    six = tmp_path / "six.txt"
    six.write_text("\n".join(" ".join(ln.split()[:6]) for ln in kf.read_text().splitlines()) + "\n")
    r = run_gis(gis_bin, "run", str(six), "--imu-format", "kfgins", "--week", "2345", "--gnss",
                str(gnss), "-o", str(est))
    assert r.returncode == 1 and "has 6 fields, expected 7" in r.stderr, r.stderr
    # a row cut short in the middle of the file
    lines = kf.read_text().splitlines()
    lines[500] = " ".join(lines[500].split()[:5])
    cut = tmp_path / "cut.txt"
    cut.write_text("\n".join(lines) + "\n")
    r = run_gis(gis_bin, "run", str(cut), "--imu-format", "kfgins", "--week", "2345", "--gnss",
                str(gnss), "-o", str(est))
    assert r.returncode == 1 and ":501: 5 fields, expected 7" in r.stderr, r.stderr
    # the wrong week: no fix within the IMU's span
    r = run_gis(gis_bin, "run", str(kf), "--imu-format", "kfgins", "--week", "2344", "--gnss",
                str(gnss), "-o", str(est))
    assert r.returncode == 1, r.stderr
    assert not est.exists()
    # a lever arm for a platform log
    cfg_file = tmp_path / "lever.ini"
    cfg_file.write_text("[strapdown]\nlever_arm = 0.5, 0, -1.5\n")
    sim = first_seconds[1].parent
    r = run_gis(gis_bin, "run", str(sim / "imu.csv"), "--gnss", str(gnss), "--config", str(cfg_file),
                "-o", str(est))
    assert r.returncode == 1 and "applies to a strapdown IMU log" in r.stderr, r.stderr


def test_the_heading_aid_key(gis_bin, perfect, tmp_path):
    """[strapdown] heading_aid_s: 0 turns the aid off (said on stderr and in the output's
    header, the key echoed with the configuration); a window beyond 600 s or a negative one
    is refused by name; on a platform log the key is refused, as lever_arm is. On this
    straight line the aid finds no turn: nothing is applied."""
    sim = perfect[0]
    cases = {"off": "heading_aid_s = 0", "long": "heading_aid_s = 700", "neg": "heading_aid_s = -1"}
    runs = {}
    for tag, line in cases.items():
        cfg = tmp_path / f"{tag}.ini"
        cfg.write_text(f"[strapdown]\n{line}\n")
        runs[tag] = run_gis(gis_bin, "run", str(sim / "imu_body.csv"), "--gnss", str(sim / "gnss.pos"),
                            "-o", str(tmp_path / f"{tag}.csv"), "--config", str(cfg))
    assert runs["off"].returncode == 0, runs["off"].stderr
    assert "heading aid: off" in runs["off"].stderr
    head = (tmp_path / "off.csv").read_text()[:20000]
    assert "# heading aid: off" in head and "heading_aid_s = 0" in head
    for tag in ("long", "neg"):
        assert runs[tag].returncode != 0
        assert "expected the heading aid's window in s, 0 (off) to 600" in runs[tag].stderr
        assert not (tmp_path / f"{tag}.csv").exists()
    r = run_gis(gis_bin, "run", str(sim / "imu_ref.csv"), "--gnss", str(sim / "gnss.pos"),
                "-o", str(tmp_path / "pl.csv"), "--config", str(tmp_path / "off.ini"))
    assert r.returncode != 0 and "heading_aid_s applies to a strapdown IMU log" in r.stderr
    r = run_gis(gis_bin, "run", str(sim / "imu_body.csv"), "--gnss", str(sim / "gnss.pos"),
                "-o", str(tmp_path / "on.csv"))
    assert r.returncode == 0, r.stderr
    assert re.search(r"heading aid: [+-]0\.000 deg over 0 windows", r.stderr), r.stderr
