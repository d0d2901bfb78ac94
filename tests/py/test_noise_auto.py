"""The IMU's noise estimated from the line when its log states none (README "Sensor noise
from the line"), and the warning when the innovations contradict a stated noise: a 600 s
navigation-grade line (the shipped strapdown line cut short), its logs with the datasheet
header lines removed, scored against the CVODE truth beside the same logs told the
simulated figures."""
import os

import numpy as np
import pytest

from conftest import ROOT, header_values, run_gis
from gisref.csvio import read_csv
from gistools import score

SCEN = os.path.join(ROOT, "host", "scenarios")
T0 = 345600.0        # s: the GPS seconds of truth.csv's t = 0 (the IMU header's sim_t0)
TRUE_ARW = 0.0018    # deg/sqrt(h): the navigation grade gis sim simulates
TRUE_VRW = 10.0      # ug/sqrt(Hz)
H = 0.01             # s: the 100 Hz log
NOISE_KEYS = ("gyro_arw_deg_per_sqrt_h", "accel_vrw_ug_per_sqrt_hz")


def _short_scenario(d):
    with open(os.path.join(SCEN, "strapdown_fresh_north.ini")) as fh:
        text = fh.read()
    lines = []
    for ln in text.splitlines():
        key = ln.split("=")[0].strip()
        if key in ("gaps", "jumps", "float"):
            continue  # the GNSS faults are the GNSS tests' business
        lines.append("duration = 600" if key == "duration" else ln)
    path = d / "line.ini"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def _without_figures(src, dst):
    with open(src) as fh, open(dst, "w") as out:
        for ln in fh:
            if not any(ln.startswith(f"# {k}=") for k in NOISE_KEYS):
                out.write(ln)
    return dst


@pytest.fixture(scope="module")
def line(gis_bin, tmp_path_factory):
    d = tmp_path_factory.mktemp("noise_auto")
    r = run_gis(gis_bin, "sim", _short_scenario(d), "-o", str(d / "sim"))
    assert r.returncode == 0, r.stderr
    sim = d / "sim"
    _without_figures(sim / "imu_body.csv", d / "body_unstated.csv")
    _without_figures(sim / "imu_ref.csv", d / "ref_unstated.csv")
    return d, sim, read_csv(str(sim / "truth.csv"))


def _run(gis_bin, imu, gnss, est, *extra):
    r = run_gis(gis_bin, "run", str(imu), "--gnss", str(gnss), "-o", str(est), *extra)
    assert r.returncode == 0, r.stderr
    return r


def _tuned(est_path):
    """The '# tuned: key=value' figures of an estimate's header."""
    return {k: float(v.split()[0]) for k, v in header_values(est_path, "# tuned: ").items()}


def _config(est_path):
    return header_values(est_path, "# config: ")


def _rms_about_mean(est_path, truth):
    """mGal, g3_rts against the truth over the 5-95 % span, its mean (the bias) apart."""
    e = read_csv(str(est_path))
    t = e["t"] - T0
    m = score.span_mask(t)
    return float(np.std((e["g3_rts"][m] - np.interp(t[m], truth["t"], truth["g3"])) / score.MGAL))


@pytest.fixture(scope="module")
def strapdown_runs(gis_bin, line):
    d, sim, truth = line
    r = _run(gis_bin, d / "body_unstated.csv", sim / "gnss.pos", d / "auto.csv", "--smooth")
    _run(gis_bin, sim / "imu_body.csv", sim / "gnss.pos", d / "told.csv", "--smooth")
    return r, d / "auto.csv", d / "told.csv", truth


def test_an_unstated_strapdown_noise_is_estimated_and_recorded(strapdown_runs):
    """A gis-imu/1 log without noise figures: both estimated by the innovation likelihood,
    said on stderr and in the header, and the per-sample sigma of the header's
    configuration is the estimated figure at the log's 0.01 s (the formulas of
    imu_datasheet_apply, to the header's 15 digits)."""
    r, auto, _, _ = strapdown_runs
    assert "states no noise figure for its gyros and accelerometers" in r.stderr
    tuned = _tuned(auto)
    assert set(NOISE_KEYS) <= set(tuned), tuned
    cfg = _config(auto)
    arw, vrw = tuned["gyro_arw_deg_per_sqrt_h"], tuned["accel_vrw_ug_per_sqrt_hz"]
    for key, value in (("gyro_sigma", arw * np.pi / 180 / 60 / np.sqrt(H)),
                       ("accel_h_sigma", vrw * 9.80665e-6 / np.sqrt(H)),
                       ("accel_v_sigma", vrw * 9.80665e-6 / np.sqrt(H))):
        assert "chosen by the innovation likelihood (auto)" in cfg[key]
        # the figure is printed with 6 digits: 1e-5 relative
        assert float(cfg[key].split(";")[0]) == pytest.approx(value, rel=1e-5)


def test_the_estimated_figures_are_the_simulated_ones(strapdown_runs):
    """The accelerometer's VRW within a factor 3 of the simulated 10 ug/sqrt(Hz): the
    likelihood is flat to 0.5 within it on the hour-long line and falls by 23 at 30 (7.8
    measured here). The gyro's ARW within a factor 3 of the simulated 0.0018 deg/sqrt(h)
    (0.0015 measured): the GNSS velocity's innovations find it. The radius's alone are flat
    for a decade above the truth and gave 0.014 here, so a likelihood without the velocity's
    share fails this test."""
    _, auto, _, _ = strapdown_runs
    tuned = _tuned(auto)
    assert TRUE_VRW / 3 < tuned["accel_vrw_ug_per_sqrt_hz"] < TRUE_VRW * 3, tuned
    assert TRUE_ARW / 3 < tuned["gyro_arw_deg_per_sqrt_h"] < TRUE_ARW * 3, tuned


def test_the_estimated_noise_is_as_good_as_the_true_one(strapdown_runs):
    """The target: a posteriori within 1.25x of the same log told the simulated figures
    (measured 0.36 against 0.33 mGal, 1.10x)."""
    _, auto, told, truth = strapdown_runs
    e_auto, e_told = _rms_about_mean(auto, truth), _rms_about_mean(told, truth)
    print(f"auto {e_auto:.3f} told {e_told:.3f} mGal")
    assert e_auto < 1.25 * e_told, (e_auto, e_told)


def test_a_platform_log_takes_auto_keys(gis_bin, line):
    """The platform stream of the same sensors with `auto` in --config: the gyro's ARW
    within 1/3 to 10x of the truth (0.006 measured): the likelihood falls steeply below the
    truth (where a platform's error grows to 31 mGal at 0.0002, a Schuler oscillation) and
    is flat for a decade above it (1.47 mGal at 0.0018 and 0.018 on the hour-long line).
    The estimate within 1.25x of the log told the truth (0.28 against 0.27 mGal)."""
    d, sim, truth = line
    cfg = d / "auto.ini"
    cfg.write_text("[sensors]\ngyro_arw_deg_per_sqrt_h = auto\naccel_vrw_ug_per_sqrt_hz = auto\n")
    r = _run(gis_bin, d / "ref_unstated.csv", sim / "gnss_imu.pos", d / "ref_auto.csv", "--smooth",
             "--config", str(cfg))
    assert "states no noise figure" not in r.stderr  # the keys, not the log, asked for it
    _run(gis_bin, sim / "imu_ref.csv", sim / "gnss_imu.pos", d / "ref_told.csv", "--smooth")
    tuned = _tuned(d / "ref_auto.csv")
    assert TRUE_ARW / 3 < tuned["gyro_arw_deg_per_sqrt_h"] < TRUE_ARW * 10, tuned
    e_auto = _rms_about_mean(d / "ref_auto.csv", truth)
    e_told = _rms_about_mean(d / "ref_told.csv", truth)
    print(f"platform auto {e_auto:.3f} told {e_told:.3f} mGal")
    assert e_auto < 1.25 * e_told, (e_auto, e_told)


def test_a_platform_stream_without_figures_keeps_its_configuration(gis_bin, line, tmp_path):
    """Only a strapdown log (a real IMU's) is estimated unasked: a platform log without
    figures keeps the configured sigma, and no search is made."""
    d, sim, _ = line
    r = _run(gis_bin, d / "ref_unstated.csv", sim / "gnss_imu.pos", tmp_path / "e.csv")
    assert "tuned" not in r.stderr and "by the innovation likelihood" not in r.stderr
    assert not _tuned(tmp_path / "e.csv")


def test_innovations_that_contradict_the_stated_noise_are_warned(gis_bin, line, tmp_path):
    """The platform log told a gyro 760x better than its own (the paper's default figure
    against navigation grade: a Schuler oscillation the filter believes impossible): the
    GNSS velocity's innovations over 300 s windows average far above 1 (5e5 measured on the
    hour-long line), and gis run says so. Told the truth, it does not."""
    d, sim, _ = line
    cfg = tmp_path / "tiny.ini"
    cfg.write_text("[sensors]\ngyro_arw_deg_per_sqrt_h = 0.0000024\n")
    r = _run(gis_bin, sim / "imu_ref.csv", sim / "gnss_imu.pos", tmp_path / "e.csv", "--config", str(cfg))
    assert "warning: the innovations contradict the configuration: GNSS horizontal velocity" in r.stderr
    assert "1 warnings" in r.stderr
    r = _run(gis_bin, sim / "imu_ref.csv", sim / "gnss_imu.pos", tmp_path / "f.csv")
    assert "contradict" not in r.stderr, r.stderr


@pytest.mark.parametrize("text, words", [
    ("[sensors]\naccel_bias_ug = auto\n", "expected a finite number >= 0"),
    ("[sensors]\naccel_scale_factor_ppm = -50\n", "expected a finite number >= 0"),
    ("[sensors]\ngyro_arw_deg_per_sqrt_h = automatic\n", "expected a finite number >= 0 or auto"),
    ("[sensors]\ngyro_sigma = 3e-5\ngyro_arw_deg_per_sqrt_h = auto\n", "keep one"),
])
def test_auto_keys_are_refused_where_they_mean_nothing(gis_bin, line, tmp_path, text, words):
    d, sim, _ = line
    cfg = tmp_path / "c.ini"
    cfg.write_text(text)
    est = tmp_path / "e.csv"
    r = run_gis(gis_bin, "run", str(sim / "imu_body.csv"), "--gnss", str(sim / "gnss.pos"),
                "-o", str(est), "--config", str(cfg))
    assert r.returncode != 0 and words in r.stderr, r.stderr
    assert not est.exists()


def test_a_survey_pattern_s_turns_do_not_inflate_the_accelerometers(gis_bin, tmp_path):
    """Two 300 s legs of the shipped survey pattern joined by one 90 s turn: the VRW within
    a factor 3 of the simulated 10 ug/sqrt(Hz) (13 measured) and the estimate within 1.25x
    of the log told the truth (1.52 against 1.56 mGal). The VRW is searched on the
    radius's innovations alone: with the velocity's, whose fits err in the turn, it came out
    at 110 (docs/design.md §7c)."""
    with open(os.path.join(SCEN, "strapdown_survey.ini")) as fh:
        text = fh.read().splitlines()
    swap = {"duration": "duration = 690", "legs": "legs = 2", "leg_time": "leg_time = 300"}
    scn = tmp_path / "pattern.ini"
    scn.write_text("\n".join(swap.get(ln.split("=")[0].strip(), ln) for ln in text) + "\n")
    r = run_gis(gis_bin, "sim", str(scn), "-o", str(tmp_path / "sim"))
    assert r.returncode == 0, r.stderr
    sim = tmp_path / "sim"
    nospec = _without_figures(sim / "imu_body.csv", tmp_path / "unstated.csv")
    _run(gis_bin, nospec, sim / "gnss.pos", tmp_path / "auto.csv", "--smooth")
    _run(gis_bin, sim / "imu_body.csv", sim / "gnss.pos", tmp_path / "told.csv", "--smooth")
    tuned = _tuned(tmp_path / "auto.csv")
    assert TRUE_VRW / 3 < tuned["accel_vrw_ug_per_sqrt_hz"] < TRUE_VRW * 3, tuned
    truth = read_csv(str(sim / "truth.csv"))
    e_auto = _rms_about_mean(tmp_path / "auto.csv", truth)
    e_told = _rms_about_mean(tmp_path / "told.csv", truth)
    print(f"pattern auto {e_auto:.3f} told {e_told:.3f} mGal")
    assert e_auto < 1.25 * e_told, (e_auto, e_told)
