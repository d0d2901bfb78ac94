"""Accuracy study over a set of flights: generate each flight, replay it through build/gis
with each scheme, score against truth and the oracle Wiener bound (docs/design.md §9).

    python -m gistools.study [--gis build/gis] [--out build/study] [--config FILE] [--set NAME] [--seeds N]
    python -m gistools.study --set realistic [--seeds N]  # imu.csv + gnss.pos lines (gis sim);
                                                          # NEES over N noise realisations
    python -m gistools.study --set strapdown [--grade tactical]  # body-frame IMU logs
                                              # (gis-imu/1) beside the same sensors on a
                                              # physical platform
    python -m gistools.study --set turns [--crab DEG]  # a survey pattern's legs against the
                                              # same legs flown without turns before them
    python -m gistools.study --set neighbour [--spacing M]  # the flight profile with what
                                              # the line flown before it over the same
                                              # field learned
    python -m gistools.study --set bank [--spacing M]  # the flight profile with four anomaly
                                              # PSDs combined by their innovations'
                                              # likelihood, on each line and its neighbour
    python -m gistools.study --set causal [--seeds N] [--jobs J] [--config INI]  # the
                                              # flight profile's causal g3 over N noise
                                              # realisations of every line, to its causal
                                              # bound, J at a time
    python -m gistools.study --set anomaly-order [--seeds N]  # the anomaly model's order
                                              # against the smoothed σ's honesty

Prints a Markdown table (mGal, and as a ratio to the bound). The set "paper" is the one
the defaults were tuned on; "unseen" are flights that were not used for tuning the flight
defaults (but were looked at while choosing the a posteriori method); "fresh" were written
after every choice was made and differ also in the anomaly field (masses: shallower and
deeper than the default set)."""
import argparse
import concurrent.futures
import os
import shutil
import subprocess
import sys

import numpy as np

from gisref.csvio import read_csv

from . import anomaly_order, flight, realistic, report, score

FLIGHTS = {
    "paper": [
        ("paper: 45N E 50 m/s 10 Hz", dict()),
    ],
    "unseen": [
        ("30N N 70 m/s 20 Hz", dict(lat_deg=30.0, heading_deg=0.0, speed=70.0, rate=20.0, gnss_rate=20.0, seed=11)),
        ("60N SE 100 m/s 50/10 Hz", dict(lat_deg=60.0, heading_deg=135.0, speed=100.0, rate=50.0, gnss_rate=10.0, seed=12)),
        ("52N WSW 60 m/s 10/1 Hz gap 60 s", dict(lat_deg=52.0, heading_deg=250.0, speed=60.0, rate=10.0, gnss_rate=1.0, gaps=[(1200.0, 1260.0)], seed=13)),
        ("40N E 50 m/s 10 Hz 5 outliers", dict(lat_deg=40.0, speed=50.0, outliers=5, seed=14)),
        ("35N NW 80 m/s 25/5 Hz gap+outliers", dict(lat_deg=35.0, heading_deg=300.0, speed=80.0, rate=25.0, gnss_rate=5.0, gaps=[(2000.0, 2060.0)], outliers=3, seed=15)),
    ],
    # masses: (time along track s, cross-track m, depth m, GM m^3/s^2)
    "fresh": [
        ("25N S 45 m/s 10 Hz shallow masses", dict(lat_deg=25.0, heading_deg=180.0, speed=45.0, seed=31,
            masses=[(600.0, 1000.0, 4000.0, 0.5e4), (1300.0, -2000.0, 7000.0, 2.0e4),
                    (2000.0, 500.0, 3000.0, -0.3e4), (2900.0, 0.0, 10000.0, 3.0e4)])),
        ("57N ENE 90 m/s 50/5 Hz 2 gaps", dict(lat_deg=57.0, heading_deg=70.0, speed=90.0, rate=50.0, gnss_rate=5.0,
            gaps=[(900.0, 960.0), (2500.0, 2530.0)], seed=32)),
        ("48N W 65 m/s 20/2 Hz 4 outliers deep masses", dict(lat_deg=48.0, heading_deg=270.0, speed=65.0, rate=20.0,
            gnss_rate=2.0, outliers=4, seed=33,
            masses=[(800.0, 0.0, 20000.0, 8.0e4), (2000.0, 3000.0, 14000.0, -4.0e4), (3000.0, -2000.0, 18000.0, 5.0e4)])),
        ("38N NNE 55 m/s 100/10 Hz mixed masses", dict(lat_deg=38.0, heading_deg=20.0, speed=55.0, rate=100.0,
            gnss_rate=10.0, seed=34,
            masses=[(720.0, 2000.0, 9000.0, 2.4e4), (1500.0, -3000.0, 6000.0, -0.9e4), (1800.0, 500.0, 2500.0, 0.15e4),
                    (2600.0, 1000.0, 12000.0, 4.0e4), (3240.0, 0.0, 15000.0, -3.0e4)])),
    ],
}
ALL_SETS = ["paper", "unseen", "fresh"]

# Realistic GNSS (host/scenarios, simulated by gis sim into imu.csv + gnss.pos): the four
# the defaults were chosen on, then two written after that choice.
SCENARIO_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "host", "scenarios")
REALISTIC = [
    ("52N 1 Hz GNSS, 50 Hz IMU, fixes off the IMU grid", "real_1hz.ini"),
    ("60N 10 Hz GNSS, 50 Hz IMU, 100 m/s", "real_10hz.ini"),
    ("35N 5 Hz GNSS, 90 s gap, 2 min float", "real_gap.ini"),
    ("40N 5 Hz GNSS, 3 height jumps, 1 min float", "real_jumps.ini"),
    ("fresh: 30S 10 Hz GNSS, 5 cm/600 s wander + random walk", "real_fresh_south.ini"),
    ("fresh: 65N 2 Hz GNSS, gap, jump, float", "real_fresh_north.ini"),
]


LAGS_S = (60.0, 120.0)


def lag_study(a):
    """Gravity on board a fixed time behind: every realistic line's fixed-lag estimate at 60
    and 120 s (gis run --lag, the flight library's gis_lag) against its final a posteriori
    estimate (gis run --smooth) at the same epochs, in two configurations an aircraft can
    fly with: the flight profile, and the configuration the previous line of the list ran
    with (its gis run --smooth --config-out; the first line takes the last's), which
    learned the anomaly model on another line, never on the one flown. Printed as a
    Markdown table (RMS mGal, ratio to the final estimate).

    Parameters
    ----------
    a : argparse.Namespace
        gis, out.

    Returns
    -------
    int
        0.
    """
    lines = []
    for label, name in REALISTIC:
        work = os.path.join(a.out, "lag-" + name.replace(".ini", ""))
        d = os.path.join(work, "line")
        os.makedirs(d, exist_ok=True)
        tr, final = realistic.run_line(a.gis, os.path.join(SCENARIO_DIR, name), d,
                                       extra=["--config-out", os.path.join(work, "next.ini")])
        _offset, t0 = realistic.imu_time_origin(os.path.join(d, "imu.csv"))
        te = final["t"] - t0
        rts = score.rms(final["g3_rts"] - np.interp(te, tr["t"], tr["g3"]), score.span_mask(te),
                        about_mean=True)
        lines.append((label, work, d, tr, final, t0, rts / score.MGAL))
        print(f"done: a posteriori {label}", file=sys.stderr, flush=True)
    print("RMS of g3 about the mean, mGal, over the 5-95 % span at the epochs given out at the "
          "full lag (ratio to the final a posteriori estimate at the same epochs); causal over "
          "the span")
    print("| line | final (rts) | flight profile: causal | lag 60 s | lag 120 s | previous "
          "line's configuration: causal | lag 60 s | lag 120 s |")
    print("|---|---|---|---|---|---|---|---|")
    for i, (label, work, d, tr, final, t0, rts) in enumerate(lines):
        prev = os.path.join(lines[i - 1][1], "next.ini")
        cells = []
        for config, tag in ((None, "flight"), (prev, "prev")):
            causal = None
            for lag_s in LAGS_S:
                est = realistic.on_board(a.gis, d, f"onboard-{tag}-{lag_s:.0f}.csv", lag_s, config)
                if causal is None:
                    te = est["t"] - t0
                    causal = score.rms(est["g3"] - np.interp(te, tr["t"], tr["g3"]),
                                       score.span_mask(te), about_mean=True) / score.MGAL
                    cells.append(f"{causal:.2f}")
                v, ratio = realistic.lag_score(est, final, tr, t0, lag_s)
                cells.append(f"{v:.2f} ({ratio:.2f})")
        print(f"| {label} | {rts:.2f} | " + " | ".join(cells) + " |", flush=True)
    return 0


def neighbour_study(a):
    """What the flight profile gains on board from the line flown before it over the same
    field: every realistic line's causal g3 with the flight profile, and with the
    configuration learned on its neighbour (``realistic.neighbour_scenario``, a.spacing m
    to the side, its own noise; ``gis run --smooth --profile flight`` with the random-walk
    PSD ``auto`` and ``--config-out``), against the line's causal bound over the steady span
    (``realistic.evaluate``'s scoring). Printed as a Markdown table.

    Parameters
    ----------
    a : argparse.Namespace
        gis, out, spacing.

    Returns
    -------
    int
        0.
    """
    print(f"RMS of the causal g3 about the mean, mGal, over the steady span (ratio to the causal "
          f"bound); the neighbour flown {a.spacing:g} m to the side over the same masses")
    print("| line | causal bound | flight profile | learned on the neighbour: PSD ((m/s²)²/m) | causal |")
    print("|---|---|---|---|---|")
    for label, name in REALISTIC:
        scn = os.path.join(SCENARIO_DIR, name)
        work = os.path.join(a.out, "neighbour-" + name.replace(".ini", ""))
        dn = os.path.join(work, "neighbour")
        os.makedirs(dn, exist_ok=True)
        nb_scn, auto_cfg, learned = (os.path.join(work, f) for f in ("neighbour.ini", "auto.ini", "next.ini"))
        realistic.neighbour_scenario(scn, nb_scn, a.spacing)
        with open(auto_cfg, "w") as fh:
            fh.write("[anomaly]\ng3_psd_per_m = auto\n")
        realistic.run_line(a.gis, nb_scn, dn, config=auto_cfg, extra=["--profile", "flight", "--config-out", learned])
        psd = next(ln.split("=")[1].split(";")[0].strip() for ln in open(learned) if ln.startswith("g3_psd_per_m"))
        ref = realistic.causal_reference(a.gis, scn, work)
        cells = []
        for config, tag in ((None, "flight"), (learned, "learned")):
            est = realistic.on_board(a.gis, ref["d"], f"onboard-{tag}.csv", None, config)
            cells.append("{:.2f} ({:.2f})".format(*realistic.causal_score(ref, est["t"], est["g3"])))
        print(f"| {label} | {ref['bound']:.2f} | {cells[0]} | {float(psd):.3g} | {cells[1]} |", flush=True)
    return 0


# Seeds of the causal study's noise realisations: the scenario's own, then its seed plus
# multiples of this step (apart from the neighbour's offset, realistic.NEIGHBOUR_SEED_OFFSET,
# and from the bound's spectra, seed + 7919 k)
REALISATION_SEED_STEP = 301
# The causal targets (ratio to the causal bound): clean lines, and lines with gaps or jumps
CAUSAL_TARGET_CLEAN, CAUSAL_TARGET_FAULTS = 1.2, 1.3
FAULTED_LINES = ("real_gap.ini", "real_jumps.ini", "real_fresh_north.ini")


def _causal_realisation(a, label, name, j):
    """Realisation j of one line for ``causal_study``: simulated, flown by the flight
    profile (a.config), scored; its directory removed (50-150 MB: only the scores are kept).

    Parameters
    ----------
    a : argparse.Namespace
        gis, out, seeds, config.
    label, name : str
        The line's label and scenario file (REALISTIC).
    j : int
        The realisation: 0 the scenario's own seed s, else s + REALISATION_SEED_STEP j.

    Returns
    -------
    (int, float, float)
        The seed, the causal bound and the flight profile's RMS (mGal).
    """
    scn = os.path.join(SCENARIO_DIR, name)
    seed = realistic.scenario_seed(scn) + REALISATION_SEED_STEP * j
    work = os.path.join(a.out, "causal-" + name.replace(".ini", ""), f"r{j}")
    ref = realistic.causal_reference(a.gis, scn, work, None if j == 0 else seed)
    est = realistic.on_board(a.gis, ref["d"], "flight.csv", None, a.config)
    err = realistic.causal_score(ref, est["t"], est["g3"])[0]
    shutil.rmtree(work)
    print(f"{label}: realisation {j + 1} of {a.seeds} done", file=sys.stderr, flush=True)
    return seed, ref["bound"], err


def causal_study(a):
    """The flight profile's causal g3 over a.seeds noise realisations of every realistic
    line (the field, the track and the faults the same; the sensor and GNSS noise drawn
    anew: seeds s, s + 301, s + 602, … with s the scenario's), each realisation scored
    against its own causal bound over the steady span (``realistic.causal_reference``,
    ``causal_score``), a line's ratio that of the RMS pooled over its realisations
    (``realistic.pooled_ratio``). Printed as a Markdown table with the realisations' own
    ratios (median, range), the pooled ratio's bootstrap interval
    (``realistic.pooled_ratio_interval``) and how many miss the target; every realisation's figures in
    a.out/causal.csv, written whole at the end. a.jobs realisations run at once (each is a
    chain of gis runs; the figures do not depend on it).

    Parameters
    ----------
    a : argparse.Namespace
        gis, out, seeds, jobs, config (a --config for the flight profile's runs; None: its
        defaults).

    Returns
    -------
    int
        0.
    """
    rows = []
    print(f"Causal g3 of the flight profile ({a.config or 'defaults'}), RMS about the mean over "
          f"the steady span, mGal, pooled over {a.seeds} noise realisation(s) of each line; the "
          f"ratio of the pooled RMS to the pooled causal bound; the realisations' own ratios; "
          f"the target {CAUSAL_TARGET_CLEAN} on clean lines, {CAUSAL_TARGET_FAULTS} with gaps or jumps")
    print("| line | causal bound | flight profile | ratio | 90 % interval (bootstrap over the realisations) "
          "| realisations: median [min–max] | over the target |")
    print("|---|---|---|---|---|---|---|")
    for label, name in REALISTIC:
        target = CAUSAL_TARGET_FAULTS if name in FAULTED_LINES else CAUSAL_TARGET_CLEAN
        with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
            done = list(pool.map(lambda j: _causal_realisation(a, label, name, j), range(a.seeds)))
        for j, (seed, bound, err) in enumerate(done):
            rows.append(f"{name},{j},{seed},{bound:.4f},{err:.4f},{err / bound:.4f}\n")
        b, e = np.array([d[1] for d in done]), np.array([d[2] for d in done])
        rat = e / b
        low, high = realistic.pooled_ratio_interval(e, b)
        print(f"| {label} | {np.sqrt(np.mean(b ** 2)):.2f} | {np.sqrt(np.mean(e ** 2)):.2f} | "
              f"{realistic.pooled_ratio(e, b):.3f} | {low:.2f}–{high:.2f} | {np.median(rat):.2f} "
              f"[{rat.min():.2f}–{rat.max():.2f}] | {int(np.sum(rat > target))} of {a.seeds} |", flush=True)
    path = os.path.join(a.out, "causal.csv")
    with open(path + ".part", "w") as fh:
        fh.write(f"# gistools study --set causal, the flight profile with {a.config or 'its defaults'}: "
                 "scenario; realisation; seed (gis sim --seed);\n# bound, flight mGal (RMS about the mean "
                 "over the steady span: the causal bound, the causal g3); ratio = flight / bound\n"
                 "scenario,realisation,seed,bound,flight,ratio\n" + "".join(rows))
    os.replace(path + ".part", path)
    return 0


# The bank's models: the flight profile's random-walk PSD of g3 ((m/s²)²/m, 7e-13) and
# factors of about 3 on either side of it; the bank's windows (s)
BANK_PSDS = (2e-13, 7e-13, 2e-12, 6e-12)
BANK_WINDOWS_S = (120.0, 300.0)


def bank_study(a):
    """A causal multiple-model bank on board: every realistic line, and its neighbour over
    the same field (``realistic.neighbour_scenario``, a.spacing m to the side, its own
    noise: a second realisation that no choice here was made on), flown by the flight
    profile with each of BANK_PSDS, the four causal g3 combined by the likelihood of each
    one's own innovations over the last W s (``realistic.likelihood_bank``), against the
    line's causal bound over the steady span. Printed as a Markdown table.

    Parameters
    ----------
    a : argparse.Namespace
        gis, out, spacing.

    Returns
    -------
    int
        0.
    """
    print("RMS of the causal g3 about the mean, mGal, over the steady span (ratio to the causal "
          "bound): the flight profile with each random-walk PSD of g3 ((m/s²)²/m; 7e-13 is its "
          f"default), and the bank of the four; each line, then its neighbour {a.spacing:g} m to the side")
    head = " | ".join(f"PSD {p:.0e}" for p in BANK_PSDS)
    wins = " | ".join(f"bank, W = {w:g} s" for w in BANK_WINDOWS_S)
    print(f"| line | causal bound | {head} | {wins} |")
    print("|---|---|" + "---|" * (len(BANK_PSDS) + len(BANK_WINDOWS_S)))
    for label, name in REALISTIC:
        work0 = os.path.join(a.out, "bank-" + name.replace(".ini", ""))
        os.makedirs(work0, exist_ok=True)
        nb_scn = os.path.join(work0, "neighbour.ini")
        realistic.neighbour_scenario(os.path.join(SCENARIO_DIR, name), nb_scn, a.spacing)
        for scn, tag in ((os.path.join(SCENARIO_DIR, name), label), (nb_scn, "  its neighbour")):
            ref = realistic.causal_reference(a.gis, scn, os.path.join(work0, "line" if scn != nb_scn else "neighbour"))
            ests = []
            for psd in BANK_PSDS:
                cfg = os.path.join(ref["d"], f"psd-{psd:.0e}.ini")
                with open(cfg, "w") as fh:
                    fh.write(f"[anomaly]\ng3_psd_per_m = {psd:.6g}\n")
                ests.append(realistic.on_board(a.gis, ref["d"], f"onboard-psd-{psd:.0e}.csv", None, cfg))
            combined = [e["g3"] for e in ests] + [realistic.likelihood_bank(ests, w) for w in BANK_WINDOWS_S]
            cells = ["{:.2f} ({:.2f})".format(*realistic.causal_score(ref, ests[0]["t"], g3)) for g3 in combined]
            print(f"| {tag} | {ref['bound']:.2f} | " + " | ".join(cells) + " |", flush=True)
    return 0


def realistic_study(a):
    """The realistic set: every shipped realistic scenario through ``realistic.evaluate``, printed
    as a Markdown table (RMS, ratio to the bound, NEES).

    Parameters
    ----------
    a : argparse.Namespace
        gis, out, config and seeds.

    Returns
    -------
    int
        0.
    """
    print("RMS mGal about the mean over the 5-95 % span (ratio to the oracle bound of the same "
          "line without gaps, jumps and float intervals, with the IMU's noise in it); the mean "
          "of g3_rts's error (the vertical accelerometer's bias, for the survey's ties); NEES "
          "of g3, g3_rts and dg_rts (1 when the σ says what the whole error is) and of dg_rts "
          "about its mean with σ given f3 (what a survey weighs by), averaged over "
          f"{a.seeds} noise realisation(s)")
    print("| line | bound | default a posteriori (rts) | classic chain, best cut-off | causal "
          "bound | causal (to the causal bound; both after the bound's memory) | causal, flight "
          "profile (on board) | mean | NEES g3 | NEES g3_rts | NEES dg_rts | NEES dg_rts given f3 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for label, name in REALISTIC:
        work = os.path.join(a.out, "realistic-" + name.replace(".ini", ""))
        r = realistic.evaluate(a.gis, os.path.join(SCENARIO_DIR, name), work, a.config, seeds=a.seeds)
        b = r["bound"]
        print(f"| {label} | {b:.2f} | {r['rts']:.2f} ({r['rts'] / b:.2f}) | "
              f"{r['classic']:.2f} ({r['classic'] / b:.2f}) at {r['classic_cutoff_s']} s | "
              f"{r['bound_causal']:.2f} | {r['causal_steady']:.2f} "
              f"({r['causal_steady'] / r['bound_causal']:.2f}) | {r['causal_flight']:.2f} "
              f"({r['causal_flight'] / r['bound_causal']:.2f}) | {r['mean']:+.1f} | "
              f"{r['nees_g3']:.2f} | {r['nees_rts']:.2f} | "
              f"{r['nees_dg']:.2f} | {r['nees_tied']:.2f} |", flush=True)
    return 0


# The reduced channel's measurement rate: faster solutions are averaged to it (their white σ
# divided by the square root of the ratio), which keeps six lines of nine realisations to
# minutes; 2 Hz is above the anomaly's band by two decades
ANOMALY_ORDER_RATE_HZ = 2.0


def anomaly_order_study(a):
    """The anomaly model's order against the honesty of the smoothed σ on every realistic
    line (``gistools.anomaly_order``): NEES and RMS of g3 for the second-order model, the
    third-order one and both together, mean over the realisations, printed as a table.

    Parameters
    ----------
    a : argparse.Namespace
        gis, out and seeds (the shipped seed is not used: the reduced channel draws its own
        noise, realisations 0 … seeds − 1).

    Returns
    -------
    int
        0.
    """
    print(f"Reduced vertical channel, {a.seeds} noise realisation(s) per line; NEES (1 when σ "
          "says what the error is) and RMS (mGal) of the smoothed g3 over the 5-95 % span, "
          "each model's PSD chosen per realisation by the innovation likelihood")
    print("| line | second order: NEES | RMS | third order: NEES | RMS | both: NEES | RMS | "
          "both: median choice, slope and curvature PSD (time units) |")
    print("|---|---|---|---|---|---|---|---|")
    for label, name in REALISTIC:
        work = os.path.join(a.out, "order-" + name.replace(".ini", ""))
        os.makedirs(work, exist_ok=True)
        subprocess.run([a.gis, "sim", os.path.join(SCENARIO_DIR, name), "-o", work], check=True,
                       capture_output=True)
        truth = read_csv(os.path.join(work, "truth.csv"))
        sol_rate, white, gm_sigma, gm_tau, walk = anomaly_order.simulated_height_noise(
            os.path.join(work, "gnss.pos"), truth)
        rate = min(sol_rate, ANOMALY_ORDER_RATE_HZ)
        noise = (anomaly_order.averaged_white_sigma(white, sol_rate, rate), gm_sigma, gm_tau, walk)
        res = anomaly_order.line_scores(truth["t"], truth["g3"], rate, noise, range(a.seeds))
        cells = " | ".join(f"{res[m][:, 2].mean():.2f} | {np.sqrt(np.mean(res[m][:, 3] ** 2)):.2f}"
                           for m in ("second", "third", "both"))
        both = np.median(res["both"][:, :2], axis=0)
        print(f"| {label} | {cells} | {both[0]:.1e}, {both[1]:.1e} |", flush=True)
    return 0


# Strapdown IMUs (host/scenarios/strapdown_*.ini): the realistic lines flown with a
# navigation-grade body-frame IMU at 100 Hz, scored beside imu_ref.csv, a physical platform
# carrying the same sensors' errors (gis sim writes both).
STRAPDOWN = [
    ("65N 2 Hz GNSS, gap, jump, float", "strapdown_fresh_north.ini"),
    ("30S 10 Hz GNSS, 5 cm/600 s wander + random walk", "strapdown_fresh_south.ini"),
    ("35N 5 Hz GNSS, 90 s gap, 2 min float", "strapdown_gap.ini"),
    ("40N 5 Hz GNSS, 3 height jumps, 1 min float", "strapdown_jumps.ini"),
]


def _sim_t0(imu_path):
    with open(imu_path) as fh:
        for line in fh:
            if line.startswith("# sim_t0="):
                return float(line.split("=")[1].split()[0])
            if not line.startswith("#"):
                break
    raise ValueError(f"{imu_path}: no '# sim_t0=' header line")


def strapdown_variant(scn_path, work, grade=None, crab=None):
    """A copy of a strapdown scenario in work with its IMU grade or its crab angle (the
    heading error ``gis run`` takes with the GNSS course) replaced; the truth, the GNSS and
    the seeds unchanged.

    Parameters
    ----------
    scn_path : str
        A scenario with a [strapdown] section (and a ``grade =`` line there for grade).
    work : str
    grade : str, optional
        gis sim's grade name (navigation, tactical, perfect).
    crab : float, optional
        deg, heading − course.

    Returns
    -------
    str
        The copy's path.

    Raises
    ------
    ValueError
        When the scenario has no [strapdown] section, or no grade line for grade.
    """
    with open(scn_path) as fh:
        lines = fh.read().splitlines()
    section, sd_at, keys = None, None, {}
    for k, ln in enumerate(lines):
        st = ln.split(";")[0].strip()
        if st.startswith("["):
            section = st.strip("[]")
            sd_at = k if section == "strapdown" else sd_at
        elif section == "strapdown" and "=" in st:
            keys[st.split("=")[0].strip()] = k
    if sd_at is None:
        raise ValueError(f"{scn_path}: no [strapdown] section")
    tag = []
    if grade is not None:
        if "grade" not in keys:
            raise ValueError(f"{scn_path}: no 'grade =' line in [strapdown]")
        lines[keys["grade"]] = f"grade = {grade}"
        tag.append(grade)
    if crab is not None:
        if "crab" in keys:
            lines[keys["crab"]] = f"crab = {crab:g}"
        else:
            lines.insert(sd_at + 1, f"crab = {crab:g}")
        tag.append(f"crab{crab:g}")
    os.makedirs(work, exist_ok=True)
    out = os.path.join(work, os.path.basename(scn_path).replace(".ini", "." + ".".join(tag or ["copy"]) + ".ini"))
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return out


def strapdown_line(gis, scn_path, work, config=None, grade=None):
    """One strapdown line: simulated, run through the strapdown front end (imu_body.csv) and
    as a platform log (imu_ref.csv), both a posteriori; scored against the truth over the
    5-95 % span.

    Parameters
    ----------
    gis, scn_path, work : str
    config : str, optional
        A filter configuration for both runs (default: the logs' datasheet headers).
    grade : str, optional
        Fly the line with this IMU grade instead of the scenario's (``strapdown_variant``).

    Returns
    -------
    dict
        mGal: rts_sd, causal_sd, mean_sd (the strapdown path: RMS about the mean, and the
        mean) and rts_pl, causal_pl, mean_pl (the platform).
    """
    os.makedirs(work, exist_ok=True)
    if grade is not None:
        scn_path = strapdown_variant(scn_path, work, grade=grade)
    subprocess.run([gis, "sim", scn_path, "-o", work], check=True, capture_output=True)
    _run_both(gis, work, config)
    tr = read_csv(os.path.join(work, "truth.csv"))
    t0 = _sim_t0(os.path.join(work, "imu_body.csv"))
    out = {}
    for tag in ("sd", "pl"):
        est = read_csv(os.path.join(work, f"est_{tag}.csv"))
        t = est["t"] - t0
        m = score.span_mask(t)
        g = np.interp(t[m], tr["t"], tr["g3"])
        e_rts = (est["g3_rts"][m] - g) / score.MGAL
        e_c = (est["g3"][m] - g) / score.MGAL
        out[f"rts_{tag}"] = float(np.std(e_rts))
        out[f"causal_{tag}"] = float(np.std(e_c))
        out[f"mean_{tag}"] = float(np.mean(e_rts))
    for name in os.listdir(work):
        if name.endswith(".csv") and name.startswith(("imu", "stream", "truth")):
            os.remove(os.path.join(work, name))  # 100-300 MB a line: only the scores are kept
    # the oracle bound with the IMU's noise in it: the direct observation with the vertical
    # accelerometer of the same sensors on a physical platform (its mean over each fix
    # interval), the rates of the truth, RMS about the mean as the estimates are scored
    os.makedirs(os.path.join(work, "bound"), exist_ok=True)
    out["bound"] = realistic.oracle_bound(gis, scn_path, os.path.join(work, "bound"),
                                          imu_name="imu_ref.csv", about_mean=True) / score.MGAL
    shutil.rmtree(os.path.join(work, "bound"), ignore_errors=True)
    return out


def strapdown_study(a):
    """The strapdown set, printed as a Markdown table: the analytic platform against a physical
    one with the same sensors, a posteriori and causal (RMS about the mean: the mean is the
    vertical accelerometer's bias, which a line cannot separate from gravity).

    Parameters
    ----------
    a : argparse.Namespace
        gis, out, config, grade (None: the scenarios' own, navigation).

    Returns
    -------
    int
        0.
    """
    print("RMS mGal about the mean over the 5-95 % span; strapdown (imu_body.csv through the "
          "front end) against the same sensors on a physical platform (imu_ref.csv)"
          + (f"; every line flown with a {a.grade}-grade IMU" if a.grade else ""))
    print("| line | bound | a posteriori strapdown (to the bound) | platform | ratio | causal "
          "strapdown | platform | ratio | mean (bias) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, name in STRAPDOWN:
        r = strapdown_line(a.gis, os.path.join(SCENARIO_DIR, name),
                           os.path.join(a.out, name.replace(".ini", "") + (f".{a.grade}" if a.grade else "")),
                           a.config, a.grade)
        print(f"| {label} | {r['bound']:.2f} | {r['rts_sd']:.2f} ({r['rts_sd'] / r['bound']:.2f}) | "
              f"{r['rts_pl']:.2f} | {r['rts_sd'] / r['rts_pl']:.2f} | "
              f"{r['causal_sd']:.2f} | {r['causal_pl']:.2f} | {r['causal_sd'] / r['causal_pl']:.2f} | "
              f"{r['mean_sd']:.1f} |", flush=True)
    return 0


# A survey pattern (host/scenarios/strapdown_survey.ini): straight legs joined by 180° turns,
# each leg scored against the same leg flown as one straight line (no turns before it or
# after it) over the same Earth-fixed field, with the same sensors and GNSS errors.
TURNS = "strapdown_survey.ini"
# the trajectory keys of a survey pattern, dropped to fly one of its legs as a straight line
PATTERN_KEYS = ("legs", "leg_time", "turn_time", "turn_ramp", "first_turn", "lat", "lon",
                "heading")
A_EARTH = 6378137.0  # m: the sphere the scenario's alt is measured from
LEG_MARGIN_S = 30.0  # s trimmed from each end of a leg: the roll-in and roll-out of the bank


def pattern_legs(truth_path):
    """The legs of a survey pattern, from the ``# leg=`` lines of truth.csv's header.

    Parameters
    ----------
    truth_path : str

    Returns
    -------
    list of dict
        t0, t1 (s, truth.csv's t), course (deg), lat, lon (deg, geocentric: the prescribed
        track at t0).

    Raises
    ------
    ValueError
        When the file has no leg lines (not a survey pattern).
    """
    legs = []
    with open(truth_path) as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            if line.startswith("# leg="):
                _k, t0, t1, course, lat, lon = (float(v) for v in line.split("=", 1)[1].split(","))
                legs.append(dict(t0=t0, t1=t1, course=course, lat=lat, lon=lon))
    if not legs:
        raise ValueError(f"{truth_path}: no '# leg=' header lines (not a survey pattern)")
    return legs


def _ini_value(text, section, key):
    current = None
    for line in text.splitlines():
        s = line.split(";")[0].strip()
        if s.startswith("["):
            current = s.strip("[]")
        elif current == section and "=" in s and s.split("=")[0].strip() == key:
            return float(s.split("=", 1)[1])
    raise ValueError(f"no [{section}] {key}")


def straight_leg_scenario(pattern_ini, leg, dst):
    """The pattern's scenario with one leg flown as a rhumb line for the whole duration: at
    the leg's course, through the leg's start at the leg's start time.

    Going back along a meridian leg by V t0 from its start gives the line's start:
    :math:`\\varphi_s = \\varphi_k - V t_0 \\cos\\psi_k / r_0`, with :math:`r_0 = a + alt`. On a
    meridian the pattern's track and the rhumb line are the same curve, so the straight line
    flies over the leg's ground at the leg's times.

    Parameters
    ----------
    pattern_ini : str
    leg : dict
        One of ``pattern_legs``.
    dst : str
        The scenario to write.

    Raises
    ------
    ValueError
        When the leg is not along a meridian.
    """
    text = open(pattern_ini).read()
    course = leg["course"] % 360.0
    if min(abs(course), abs(course - 180.0), abs(course - 360.0)) > 1e-9:
        raise ValueError(f"{pattern_ini}: leg at {course} deg: the straight comparison line "
                         "needs meridian legs (course 0 or 180)")
    speed = _ini_value(text, "trajectory", "speed")
    r0 = A_EARTH + _ini_value(text, "trajectory", "alt")
    lat = leg["lat"] - np.degrees(speed * leg["t0"] * np.cos(np.radians(course)) / r0)
    out, section = [], None
    for line in text.splitlines():
        s = line.split(";")[0].strip()
        if s.startswith("["):
            section = s.strip("[]")
            out.append(line)
            if section == "trajectory":
                out += [f"lat = {lat:.17g}", f"lon = {leg['lon']:.17g}",
                        f"heading = {0.0 if abs(course - 180.0) > 1e-9 else 180.0:g}"]
            continue
        if section == "trajectory" and "=" in s and s.split("=")[0].strip() in PATTERN_KEYS:
            continue
        out.append(line)
    with open(dst, "w") as fh:
        fh.write("\n".join(out) + "\n")


def _leg_scores(work, tags, legs, duration):
    """RMS about the leg's mean and the mean (mGal) of g3_rts and g3 on each leg."""
    tr = read_csv(os.path.join(work, "truth.csv"))
    t0 = _sim_t0(os.path.join(work, "imu_body.csv"))
    out = {}
    for tag in tags:
        est = read_csv(os.path.join(work, f"est_{tag}.csv"))
        t = est["t"] - t0
        g = np.interp(t, tr["t"], tr["g3"])
        rows = []
        for lg in legs:
            lo = max(lg["t0"] + LEG_MARGIN_S, 0.05 * duration)
            hi = min(lg["t1"] - LEG_MARGIN_S, 0.95 * duration)
            m = (t >= lo) & (t <= hi) & np.isfinite(est["g3_rts"])
            e = (est["g3_rts"][m] - g[m]) / score.MGAL
            ec = (est["g3"][m] - g[m]) / score.MGAL
            rows.append(dict(rts=float(np.std(e)), mean=float(np.mean(e)), causal=float(np.std(ec))))
        out[tag] = rows
    return out


def _run_both(gis, work, config):
    """gis run on imu_body.csv with the antenna's gnss.pos (its lever arm taken off by the
    front end) and on imu_ref.csv with gnss_imu.pos (the same fixes at the IMU: a platform
    stream has no attitude to take a lever arm off with), side by side, a posteriori
    (est_sd.csv and est_pl.csv); RuntimeError with gis's message when either fails."""
    procs = {}
    for tag, name, pos in (("sd", "imu_body.csv", "gnss.pos"), ("pl", "imu_ref.csv", "gnss_imu.pos")):
        cmd = [gis, "run", os.path.join(work, name), "--gnss", os.path.join(work, pos),
               "--smooth", "-o", os.path.join(work, f"est_{tag}.csv")]
        if config:
            cmd += ["--config", config]
        procs[tag] = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    for tag, p in procs.items():
        _out, err = p.communicate()
        if p.returncode != 0:
            raise RuntimeError(f"gis run ({tag}) in {work}: {err}")


def turns_study(a):
    """The survey pattern's legs against the same legs flown without turns, printed as a
    Markdown table (strapdown front end and the physical platform with the same sensors;
    RMS of g3_rts about each leg's mean, and the mean).

    Parameters
    ----------
    a : argparse.Namespace
        gis, out, config, crab (deg or None: a heading error flown on the pattern and on the
        straight legs alike).

    Returns
    -------
    int
        0.
    """
    pattern_ini = os.path.join(SCENARIO_DIR, TURNS)
    base = os.path.join(a.out, "turns" + (f".crab{a.crab:g}" if a.crab is not None else ""))
    if a.crab is not None:
        pattern_ini = strapdown_variant(pattern_ini, base, crab=a.crab)
    work = os.path.join(base, "pattern")
    os.makedirs(work, exist_ok=True)
    subprocess.run([a.gis, "sim", pattern_ini, "-o", work], check=True, capture_output=True)
    _run_both(a.gis, work, a.config)
    legs = pattern_legs(os.path.join(work, "truth.csv"))
    duration = _ini_value(open(pattern_ini).read(), "scenario", "duration")
    pattern = _leg_scores(work, ("sd", "pl"), legs, duration)
    print(f"{TURNS}" + (f" with a heading error (crab) of {a.crab:g} deg" if a.crab is not None else "")
          + f": each leg (trimmed {LEG_MARGIN_S:g} s at each end, within the 5-95 % span) "
          "against the same leg flown as one straight line; RMS of g3_rts about the leg's mean, "
          "mGal (mean in brackets)")
    print("| leg | strapdown, pattern | straight | ratio | platform, pattern | straight | ratio |")
    print("|---|---|---|---|---|---|---|")
    for k, lg in enumerate(legs):
        sw = os.path.join(base, f"straight{k}")
        os.makedirs(sw, exist_ok=True)
        scn = os.path.join(sw, "straight.ini")
        straight_leg_scenario(pattern_ini, lg, scn)
        subprocess.run([a.gis, "sim", scn, "-o", sw], check=True, capture_output=True)
        _run_both(a.gis, sw, a.config)
        straight = _leg_scores(sw, ("sd", "pl"), [lg], duration)
        cells = []
        for tag in ("sd", "pl"):
            p, s_ = pattern[tag][k], straight[tag][0]
            cells.append(f"{p['rts']:.2f} ({p['mean']:+.1f}) | {s_['rts']:.2f} ({s_['mean']:+.1f}) | "
                         f"{p['rts'] / s_['rts']:.2f}")
        print(f"| {k} ({lg['t0']:.0f}-{lg['t1']:.0f} s, {lg['course']:.0f} deg) | "
              + " | ".join(cells) + " |", flush=True)
    return 0


def run_one(gis, label, kw, out_dir, schemes, config):
    """One exact-kinematics line through gis run with each scheme, scored.

    Parameters
    ----------
    gis : str
    label : str
    kw : dict
        The ``flight.Flight`` arguments.
    out_dir : str
    schemes : list of str
    config : str or None

    Returns
    -------
    dict
        flight: the label, and the score of each scheme (``score.score``).

    Raises
    ------
    RuntimeError
        When gis run fails.
    """
    d = os.path.join(out_dir, label.split(":")[0].replace(" ", "_").replace("/", "-"))
    flight.write(flight.Flight(**kw), d)
    row = {"flight": label}
    for scheme in schemes:
        est = os.path.join(d, f"est-{scheme}.csv")
        cmd = [gis, "run", os.path.join(d, "stream.csv"), "-o", est, "--scheme", scheme]
        if config:
            cmd += ["--config", config]
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            raise RuntimeError(res.stderr)
        s = score.score(est, os.path.join(d, "truth.csv"), os.path.join(d, "stream.csv"))
        row[scheme] = s
    return row


def post_study(a):
    """The a posteriori set: every study line through ``report.evaluate``, printed as a table.

    Parameters
    ----------
    a : argparse.Namespace

    Returns
    -------
    int
        0.
    """
    rows, labels = [], []
    for name in (ALL_SETS if a.set == "all" else [a.set]):
        for label, kw in FLIGHTS[name]:
            d = os.path.join(a.out, "post-" + label.split(":")[0].replace(" ", "_").replace("/", "-"))
            flight.write(flight.Flight(**kw), d)
            res, _ = report.evaluate(d, a.gis, a.config)
            rows.append(res)
            labels.append(label)
            print(f"done: {label}", file=sys.stderr, flush=True)
    print(f"filter configuration: {a.config or 'defaults'}; RMS mGal (ratio to the bound)")
    print(report.table(rows, labels))
    return 0


def main(argv=None):
    """``gistools study``: a set of lines (paper, realistic, post or all) through gis run,
    scored, printed as Markdown tables.

    Parameters
    ----------
    argv : list of str, optional
        ``[--gis PATH] [--out DIR] [--config INI] [--set NAME] [--seeds N] [--grade G] [--crab DEG] [--post]``.

    Returns
    -------
    int
        0 (a failed gis run raises).
    """
    ap = argparse.ArgumentParser(prog="gistools.study")
    ap.add_argument("--gis", default="build/gis")
    ap.add_argument("--out", default="build/study")
    ap.add_argument("--config", default=None)
    ap.add_argument("--set", default="all", choices=["all", "realistic", "strapdown", "turns", "lag", "neighbour", "bank", "causal", "anomaly-order"] + ALL_SETS)
    ap.add_argument("--seeds", type=int, default=1, help="noise realisations per flight (mean, min-max)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="--set causal: realisations run at once (default: the machine's cores)")
    ap.add_argument("--grade", default=None, choices=["navigation", "tactical"],
                    help="--set strapdown: fly every line with this IMU grade (default: the scenarios', navigation)")
    ap.add_argument("--crab", type=float, default=None,
                    help="--set turns: fly the pattern and its straight legs with this heading error (deg)")
    ap.add_argument("--spacing", type=float, default=4000.0,
                    help="--set neighbour, bank: m between the line and the one flown beside it")
    ap.add_argument("--post", action="store_true",
                    help="a posteriori table instead: every gis post method, the classic chain, the bound")
    a = ap.parse_args(argv)
    if a.seeds < 1:
        ap.error(f"--seeds {a.seeds}: at least one noise realisation")
    if a.jobs < 1:
        ap.error(f"--jobs {a.jobs}: at least one")
    if a.set == "realistic":
        return realistic_study(a)
    if a.set == "lag":
        return lag_study(a)
    if a.set == "neighbour":
        return neighbour_study(a)
    if a.set == "bank":
        return bank_study(a)
    if a.set == "causal":
        return causal_study(a)
    if a.set == "anomaly-order":
        return anomaly_order_study(a)
    if a.set == "strapdown":
        return strapdown_study(a)
    if a.set == "turns":
        return turns_study(a)
    if a.post:
        return post_study(a)
    schemes = ("dalembert-2d", "radius-3d")
    sets = ALL_SETS if a.set == "all" else [a.set]
    print(f"| flight | bound (mGal) | dalembert-2d causal (mGal) | ratio | radius-3d causal (mGal) | ratio |"
          f"{'  (mean over ' + str(a.seeds) + ' seeds, [min-max] of the ratio)' if a.seeds > 1 else ''}")
    print("|---|---|---|---|---|---|")
    for name in sets:
        for label, kw in FLIGHTS[name]:
            rows = []
            for k in range(a.seeds):
                kk = dict(kw)
                kk["seed"] = kw.get("seed", 1) + 1000 * k
                rows.append(run_one(a.gis, label, kk, a.out, schemes, a.config))
            cell = {}
            for sc in schemes:
                rat = np.array([r[sc]["ratio"] for r in rows])
                cell[sc] = (np.mean([r[sc]["causal_rms_mgal"] for r in rows]), rat.mean(), rat.min(), rat.max())
            bound = np.mean([r["dalembert-2d"]["wiener_bound_mgal"] for r in rows])
            def fmt(c):
                return f"{c[0]:.2f} | {c[1]:.2f}" + (f" [{c[2]:.2f}-{c[3]:.2f}]" if a.seeds > 1 else "")
            print(f"| {label} | {bound:.2f} | {fmt(cell['dalembert-2d'])} | {fmt(cell['radius-3d'])} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
