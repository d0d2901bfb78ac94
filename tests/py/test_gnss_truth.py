"""The real-GNSS path held to the truth: two shipped realistic lines simulated by `gis sim`
(an IMU log and an RTKLIB .pos with centimetre, partly correlated height errors), run
through `gis run --gnss --smooth` and `gis post`, and compared with truth.csv.

g3 is compared with the truth's anomaly directly. dg (geodesy's gravity disturbance) is
compared with a value computed independently of the code under test
(gistools.realistic.truth_disturbance, from the truth alone):

    dg_true = |G_J2 + centrifugal + g_anomaly| - gamma_WGS84(phi_gd, h)      (mGal)

with the truth's geocentric position converted to geodetic by pymap3d, gamma_WGS84 by
boule, the GM + J2 field by the numpy reference (gisref.field, docs/design.md §4) and the
truth's anomaly vector (g1, g2, g3) added before the magnitude is taken, so that its
component along the normal is what counts.

Both lines are flown with a navigation-grade IMU on a level platform ([imu] grade): its
vertical accelerometer's turn-on bias, scale factor and bias instability put a constant
offset of tens of mGal into every estimate, which a line cannot tell from gravity (a
survey's ties remove it). So the estimates are scored twice:

- about their mean, against the oracle Wiener bound of the line with the IMU's noise in it
  (docs/results.md §1.1, `gistools study --set realistic`);
- their mean, against the offset the simulated IMU's error makes, taken from the
  simulator's own output (stream.csv's f3 minus truth.csv's F3, e3): the filter's vertical
  accelerometer state f3 takes part of that error, g3 the rest (a constant offset between
  them is unobservable, docs/design.md §3: the vertical channel sees g3 − f3), so
  mean(g3 − g3_true) − f3 = −mean(e3) whatever the split.

A wrong latitude convention (geodetic where the geocentric one belongs) moves g3 by about
15 mGal and a wrong sign of dg_ref moves dg by about 9.5 mGal at 52N; every limit below is
at least ten times smaller than that."""
import os

import numpy as np
import pytest

from conftest import ROOT, run_gis
from gisref import gnss
from gistools import realistic, score
from gisref.csvio import read_csv

MGAL = 1e-5

# name: (oracle bound, mGal; measured g3_rts, mGal; measured causal g3, mGal), RMS about the
# mean
LINES = {
    "real_1hz": (1.14, 1.11, 3.15),
    "real_fresh_north": (1.49, 1.66, 4.27),
}
# the project's target for the a posteriori path on every realistic line (docs/results.md)
POST_LIMIT_X_BOUND = 1.5
# the causal filter measured 3.65-7.45x the zero-phase bound on the six realistic lines;
# 8x catches anything worse than the worst of them
CAUSAL_LIMIT_X_BOUND = 8.0
# |mean error| of g3 − f3 against the IMU's −mean(e3) over the span (module docstring):
# measured 0.12 mGal on the 1 Hz line; the filter's own white-noise response and the span's
# ends differ from e3's plain mean by that much. 0.5 mGal is a twentieth of the smaller
# convention error
OFFSET_LIMIT = 0.5
# the fixed-lag smoother on board (gis run --lag, the flight library's gis_lag), in the same
# run as the a posteriori estimate and so with its configuration: its dg given out 120 s
# after each snapshot epoch is to be within 1.3x the full a posteriori estimate's error at
# the same epochs (the target for 120 s; measured 1.00x on the 1 Hz line, 1.07x on 65N)
LAG_S = 120.0
LAG_LIMIT_X_RTS = 1.3
# the NEES about the mean of the lagged and the smoothed dg with their σ given f3: measured
# 0.36-0.67 for the lagged one with the flight profile on three realistic lines (σ 1.2-1.7x
# the error: conservative, as the filter's σ is), 0.65 and 0.93 for the smoothed one on the
# two lines here (with the bias instability's wander, docs/design.md §6; 0.79 and 0.73 on
# average over 9 realisations); one realisation of a line is a few independent samples of
# an error correlated over minutes, so the band is one that a σ off by 2.5x either way
# leaves, and the whole σ (NEES 1e-3)
NEES_TIED_RANGE = (0.15, 2.5)
# dg_ref of the run against the independent one at the truth's position: the fixes carry
# a few cm of height error (0.3 mGal/km of height: 1e-5 mGal) and dg_ref's two fields are
# smooth, so any difference beyond 0.01 mGal is a convention error
DG_REF_LIMIT = 0.01


@pytest.fixture(scope="module", params=sorted(LINES))
def line(request, gis_bin, tmp_path_factory):
    name = request.param
    d = str(tmp_path_factory.mktemp(name))
    r = run_gis(gis_bin, "sim", os.path.join(ROOT, "host", "scenarios", name + ".ini"), "-o", d)
    assert r.returncode == 0, r.stderr
    est, final = os.path.join(d, "est.csv"), os.path.join(d, "final.csv")
    r = run_gis(gis_bin, "run", os.path.join(d, "imu.csv"), "--gnss", os.path.join(d, "gnss.pos"),
                "--smooth", "--lag", str(LAG_S), "-o", est)
    assert r.returncode == 0, r.stderr
    r = run_gis(gis_bin, "post", est, "-o", final)
    assert r.returncode == 0, r.stderr
    tr = read_csv(os.path.join(d, "truth.csv"))
    e, f = read_csv(est), read_csv(final)
    _offset, t0 = realistic.imu_time_origin(os.path.join(d, "imu.csv"))
    assert e["t"].size == tr["t"].size and np.allclose(e["t"] - t0, tr["t"], atol=1e-6)
    dg, dg_ref = realistic.truth_disturbance(tr)
    mask = score.span_mask(tr["t"])
    st = read_csv(os.path.join(d, "stream.csv"))
    # the g3 offset the simulated IMU makes (mGal), and the part the filter's f3 state took:
    # f3 is a random constant, so its smoothed value is the forward pass's last
    imu_offset = -float(np.mean((st["f3"] - tr["F3"])[mask])) / MGAL
    f3_last = e["f3"][np.isfinite(e["f3"])][-1] / MGAL
    return {"name": name, "dir": d, "truth": tr, "est": e, "final": f, "dg_true": dg,
            "dg_ref_true": dg_ref, "mask": mask, "offset": imu_offset + f3_last,
            "imu_offset": imu_offset}


def _about_mean(a, mask):
    """(RMS about the mean, mean) over the mask's finite values."""
    a = a[mask]
    a = a[np.isfinite(a)]
    assert a.size > 0.8 * mask.sum(), "too few finite values to score"
    return float(np.std(a)), float(np.mean(a))


def test_g3_of_the_smoother_and_of_gis_post_is_within_the_bound_target(line):
    bound = LINES[line["name"]][0]
    g = line["truth"]["g3"]
    for label, est in (("g3_rts", line["est"]["g3_rts"]), ("gis post g3", line["final"]["g3"])):
        err, mean = _about_mean((est - g) / MGAL, line["mask"])
        assert err <= POST_LIMIT_X_BOUND * bound, f"{line['name']} {label}: {err:.3f} mGal"
        assert abs(mean - line["offset"]) <= OFFSET_LIMIT, \
            f"{line['name']} {label}: mean error {mean:.3f} mGal, the IMU's {line['offset']:.3f}"


def test_causal_g3_is_within_its_measured_range(line):
    bound = LINES[line["name"]][0]
    err, mean = _about_mean((line["est"]["g3"] - line["truth"]["g3"]) / MGAL, line["mask"])
    assert err <= CAUSAL_LIMIT_X_BOUND * bound, f"{line['name']} causal g3: {err:.3f} mGal"


def test_dg_of_the_smoother_and_of_gis_post_against_the_independent_disturbance(line):
    """dg = dg_ref − 1e5 g3, so its mean error is the g3 offset's with the sign turned."""
    bound = LINES[line["name"]][0]
    for label, dg in (("dg_rts", line["est"]["dg_rts"]), ("gis post dg", line["final"]["dg"])):
        err, mean = _about_mean(dg - line["dg_true"], line["mask"])
        assert err <= POST_LIMIT_X_BOUND * bound, f"{line['name']} {label}: {err:.3f} mGal"
        assert abs(mean + line["offset"]) <= OFFSET_LIMIT, \
            f"{line['name']} {label}: mean error {mean:.3f} mGal, the IMU's {-line['offset']:.3f}"


def test_the_smoothed_sigma_given_f3_states_the_error_about_the_line_s_offset(line):
    """dg_rts_sigma_tied (σ given f3, docs/design.md §6) against dg_rts's error about its
    mean: NEES within NEES_TIED_RANGE (measured 0.65 and 0.93); the whole σ, the offset's
    48 mGal, would give 5e-4."""
    e, m = line["est"], line["mask"]
    assert np.allclose(e["dg_rts_sigma_tied"], 1e5 * e["g3_rts_sigma_tied"], rtol=1e-12,
                       equal_nan=True)
    err = (e["dg_rts"] - line["dg_true"])[m]
    err = err - np.nanmean(err)
    nees = float(np.nanmean((err / e["dg_rts_sigma_tied"][m]) ** 2))
    assert NEES_TIED_RANGE[0] <= nees <= NEES_TIED_RANGE[1], (line["name"], nees)
    assert np.nanmax(e["dg_rts_sigma_tied"][m]) < 0.2 * np.nanmin(e["dg_rts_sigma"][m])


def test_the_lagged_dg_given_out_on_board_against_the_independent_disturbance(line):
    """dg_lag at the epochs it refers to (one every 10 s, given out 120 s later) against
    dg_true from the truth alone; its σ is g3_lag's in mGal."""
    e, m = line["est"], line["mask"]
    rows = m & np.isfinite(e["g3_lag"]) & (e["g3_lag_age"] >= LAG_S - 1e-6)
    assert rows.sum() > 100
    err_lag = e["dg_lag"][rows] - line["dg_true"][rows]
    err_rts = e["dg_rts"][rows] - line["dg_true"][rows]
    rms_lag, rms_rts = np.std(err_lag), np.std(err_rts)
    assert rms_lag <= LAG_LIMIT_X_RTS * rms_rts, (line["name"], rms_lag, rms_rts)
    # the lagged estimate's offset is the smoother's: the same filter, the same f3 state
    assert abs(np.mean(err_lag) - np.mean(err_rts)) < OFFSET_LIMIT, \
        (line["name"], np.mean(err_lag), np.mean(err_rts))
    assert np.allclose(e["dg_lag_sigma"][rows], 1e5 * e["g3_lag_sigma"][rows], rtol=1e-12)
    assert np.allclose(e["dg_lag_sigma_tied"][rows], 1e5 * e["g3_lag_sigma_tied"][rows], rtol=1e-12)
    # σ given f3 states the error about the line's offset (the whole σ, some 48 mGal, is the
    # offset's): the normalised squared errors about their mean average NEES_TIED_RANGE
    about = err_lag - np.mean(err_lag)
    nees = float(np.mean((about / e["dg_lag_sigma_tied"][rows]) ** 2))
    assert NEES_TIED_RANGE[0] <= nees <= NEES_TIED_RANGE[1], (line["name"], nees)
    # at its row: dg_lag is that row's dg_ref minus the lagged g3
    assert np.allclose(e["dg_lag"][rows], e["dg_ref"][rows] - 1e5 * e["g3_lag"][rows], atol=1e-9)


def test_dg_ref_matches_boule_and_the_numpy_reference(line):
    e = line["est"]
    ok = np.isfinite(e["dg_ref"])
    # against the truth's position with boule's ellipsoid: the convention, to 0.01 mGal
    assert np.max(np.abs(e["dg_ref"][ok] - line["dg_ref_true"][ok])) <= DG_REF_LIMIT
    # against the numpy reference at the run's own position: the same formula, so to the
    # rounding of the printed columns (lat_gd to 1e-9 deg is 0.1 mm: 1e-7 mGal)
    ref = gnss.dg_ref(e["lat_gd"][ok], e["lon"][ok], e["h"][ok])
    assert np.max(np.abs(e["dg_ref"][ok] - ref)) <= 1e-5


def test_the_numpy_reference_chain_gives_the_truth_dg(line):
    """The numpy side of the same conversions: the classic chain (gistools.realistic, with
    gisref.gnss's geocentric radius and latitude) filtered at its best cut-off, turned into
    dg by gisref.gnss.disturbance, against the independent dg. On the line with a gap and
    a float interval the classic chain collapses (4.65 mGal RMS, docs/results.md), so its
    mean error is what is held: it has no f3 state, so it is the IMU's whole offset −e3
    (measured within 0.01 mGal of it on both lines); a convention error moves it by
    9.5-15 mGal."""
    tr, t, y, s = realistic.classic_observation(line["dir"])
    _tr, _imu, _t_imu, pos, t_fix = realistic.line_series(line["dir"])
    _rms_best, cut = realistic.classic_chain(t, y, s, about_mean=True)
    g3 = realistic.lowpass(y, float(np.median(np.diff(t))), cut)
    lat, lon, h = (np.interp(t, t_fix, pos[c]) for c in ("lat", "lon", "h"))
    dg = gnss.disturbance(g3, lat, lon, h)
    m = score.span_mask(t)
    bias = float(np.mean((dg - np.interp(t, tr["t"], line["dg_true"]))[m])) + line["imu_offset"]
    assert abs(bias) <= 0.3, f"{line['name']}: numpy chain's mean dg error {bias:.3f} mGal"
    g3_bias = float(np.mean((g3 - s)[m])) / MGAL - line["imu_offset"]
    assert abs(g3_bias) <= 0.3, f"{line['name']}: numpy chain's mean g3 error {g3_bias:.3f} mGal"


def test_the_study_s_evaluation_reports_rms_bound_and_nees_over_seeds(gis_bin, tmp_path):
    """gistools.realistic.evaluate (the study and make demo) on a short line with two noise
    realisations: every figure present and finite, the NEES a mean of positive values."""
    scn = tmp_path / "line.ini"
    scn.write_text("[scenario]\nduration = 400\nimu_rate = 10\ngnss_rate = 2\nseed = 9\n"
                   "[trajectory]\nlat = 45\nalt = -9700\n[solution]\nrate = 2\n"
                   "imu_time = gps-week-seconds\npos_time = week\n")
    r = realistic.evaluate(gis_bin, str(scn), str(tmp_path / "work"), seeds=2)
    for key in ("rts", "causal", "classic", "bound", "bound_causal", "causal_steady",
                "causal_flight", "nees_g3",
                "nees_rts", "nees_dg", "nees_tied"):
        assert np.isfinite(r[key]) and r[key] > 0.0, (key, r[key])
    assert np.isfinite(r["mean"])
    # no causal estimate reaches the zero-phase oracle, which sees the future as well
    assert r["bound_causal"] > r["bound"], (r["bound_causal"], r["bound"])
    assert r["seeds"] == 2
    assert r["causal_memory_s"] == pytest.approx(200.0, rel=0.01)  # half the 400 s line
    assert not os.path.exists(tmp_path / "work" / "seed1"), "an extra realisation's files are removed"


# the σ-honesty check over realisations (docs/results.md §1.6 measures it on the six shipped
# lines over 9 realisations each, 20 min; here a 600 s line over 32, under a minute): the
# whole σ is the line's offset's, a constant drawn once per realisation, so each
# realisation's NEES is one sample of a χ²₁ and the mean of 32 has a spread of √(2/32) =
# 0.25 about 1; measured 1.40 (causal g3: a 600 s line has no steady state), 0.80 (g3_rts)
# and 0.80 (dg_rts). The band is 2.4 spreads about 1, which a σ off by 1.6x either way
# leaves (f3's prior from the bias alone, without the scale factor, is 2.2x too small).
# σ given f3 about the mean is measured on the errors about each line's mean, many
# samples a line: measured 1.00, and a σ off by 1.2x either way leaves (0.7, 1.4).
HONEST_REALISATIONS = 32
HONEST_WHOLE_RANGE = (0.5, 1.6)
HONEST_TIED_RANGE = (0.7, 1.4)


def test_sigma_states_the_error_on_average_over_realisations_of_a_short_line(gis_bin, tmp_path):
    scn = tmp_path / "line.ini"
    scn.write_text("[scenario]\nduration = 600\nimu_rate = 10\ngnss_rate = 2\nseed = 11\n"
                   "[trajectory]\nlat = 50\nalt = -9700\n[imu]\ngrade = navigation\n"
                   "[solution]\nrate = 2\nimu_time = gps-week-seconds\npos_time = week\n")
    nees = []
    for k in range(HONEST_REALISATIONS):
        d = tmp_path / f"seed{k}"
        tr, est = realistic.run_line(gis_bin, str(scn), str(d), seed=200 + k)
        nees.append(realistic.consistency(est, tr))
    mean = {key: float(np.mean([n[key] for n in nees])) for key in nees[0]}
    for key in ("nees_g3", "nees_rts", "nees_dg"):
        assert HONEST_WHOLE_RANGE[0] <= mean[key] <= HONEST_WHOLE_RANGE[1], mean
    assert HONEST_TIED_RANGE[0] <= mean["nees_tied"] <= HONEST_TIED_RANGE[1], mean
