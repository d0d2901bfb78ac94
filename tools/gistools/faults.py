"""Fault campaign: faults injected into a simulated line, replayed through `gis run`
(the flight profile), and what the filter did about each.

    gistools faults [--gis build/gis] [--out build/faults] [--duration S]

For each fault, at t = 40 % of the line: the outcome (accepted with warnings, restarts,
or the file refused as malformed), the rows written against the rows read, whether any
output after the first estimate is non-finite, the time after the fault ends until the
error stays within 2σ for 60 s, and the peak error from then on (mGal). Prints a Markdown
table; `check(rows)` returns the violated expectations of EXPECT (the verdict each fault
must get, its recovery time and its peak error)."""
import argparse
import functools
import os
import subprocess
import sys

import numpy as np

from . import flight
from gisref.csvio import read_csv

MGAL = 1e-5
GNSS = ("r", "rdot", "rddot", "lat")
IMU = ("f1", "f2", "f3", "w1", "w2", "w3")


def _read_table(path):
    header, rows = None, []
    with open(path) as fh:
        for line in fh:
            if line.startswith("#"):
                continue
            if header is None:
                header = line.strip().split(",")
                continue
            rows.append([float(v) for v in line.strip().split(",")])
    return header, np.array(rows)


def _write_table(path, header, data):
    with open(path, "w") as fh:
        fh.write("# format=gis-stream/1\n# producer=gistools faults\n" + ",".join(header) + "\n")
        np.savetxt(fh, data, fmt="%.17g", delimiter=",")


def _span(d, a, b):
    return (d[:, 0] >= a) & (d[:, 0] < b)


def _outage(seconds, t_f, h, d):
    d = d.copy()
    d[np.ix_(_span(d, t_f, t_f + seconds), [h.index(c) for c in GNSS])] = np.nan
    return d


def _imu_nan(t_f, h, d):
    d = d.copy()
    d[np.ix_(_span(d, t_f, t_f + 2.0), [h.index(c) for c in IMU])] = np.nan
    return d


def _time_jump(t_f, h, d):
    d = d.copy()
    d[d[:, 0] >= t_f, 0] += 30.0  # beyond dt_max (10 s)
    return d


def _time_back(t_f, h, d):
    d = d.copy()
    k = int(np.argmax(d[:, 0] >= t_f))
    d[k, 0] = d[k - 2, 0]
    return d


def _duplicated(t_f, h, d):
    k = int(np.argmax(d[:, 0] >= t_f))
    return np.insert(d, k, d[k], axis=0)


def _frozen(t_f, h, d):
    d = d.copy()
    m = _span(d, t_f, t_f + 30.0)
    k = int(np.argmax(m))
    cols = [h.index(c) for c in IMU]
    d[np.ix_(m, cols)] = d[k - 1, cols]
    return d


def _saturated(t_f, h, d):
    d = d.copy()
    m = _span(d, t_f, t_f + 5.0)
    for c in ("f1", "f2", "f3"):
        i = h.index(c)
        d[m, i] = np.clip(d[m, i], -19.6, 9.0)  # a ±2 g range with the vertical clipped at 9 m/s²
    return d


def _gnss_jump(t_f, h, d):
    d = d.copy()
    d[_span(d, t_f, t_f + 20.0), h.index("r")] += 0.5
    return d


def _jitter(t_f, h, d):
    d = d.copy()
    rng = np.random.default_rng(7)
    d[:, 0] += rng.uniform(-1e-3, 1e-3, d.shape[0])
    return d


def faults(t_f):
    """The fault campaign's edits of a stream, each starting at t_f.

    Parameters
    ----------
    t_f : float
        s, the time the fault begins.

    Returns
    -------
    dict
        name -> (edit, duration): edit(header, data) returns the edited copy of the
        stream's data (rows × columns, header the column names); duration in s.
    """
    def at(fn, *args):
        return functools.partial(fn, *args, t_f)

    return {
        "GNSS outage 1 s": (at(_outage, 1.0), 1.0),
        "GNSS outage 10 s": (at(_outage, 10.0), 10.0),
        "GNSS outage 60 s": (at(_outage, 60.0), 60.0),
        "GNSS outage 600 s": (at(_outage, 600.0), 600.0),
        "IMU NaN burst 2 s": (at(_imu_nan), 2.0),
        "time jump +30 s (> dt_max)": (at(_time_jump), 30.0),
        "time going back": (at(_time_back), 0.0),
        "duplicated epoch": (at(_duplicated), 0.0),
        "IMU frozen 30 s": (at(_frozen), 30.0),
        "f saturated 5 s": (at(_saturated), 5.0),
        "GNSS radius jump 0.5 m for 20 s": (at(_gnss_jump), 20.0),
        "timestamp jitter ±1 ms": (at(_jitter), 0.0),
    }


WINDOW_S = 600.0  # s after the fault over which the peak error is taken

# What each fault must give (the row policy of docs/design.md §7): "ride" = exit 0, every
# row written, finite output, back within 2σ after at most recover_s and a peak error at
# most peak_x times the same line's without the fault plus peak_add mGal; "refuse" = exit 1
# naming the cause, no output. The bounds hold the figures measured on the 3600 s campaign
# (docs/results.md §6) and the 1200 s one of make test with a margin: the recovery is 0 s
# where nothing lingers, 46 s after a 5 s saturation and 86 s after a 30 s freeze (whose
# forced update after 200 rejections gives the worst peak, 95 mGal); a 600 s outage lets
# the error grow to 2.3x the line's.
RIDE = {"verdict": "ride", "recover_s": 30.0, "peak_x": 1.3, "peak_add": 1.5}
EXPECT = {
    "GNSS outage 1 s": RIDE,
    "GNSS outage 10 s": RIDE,
    "GNSS outage 60 s": RIDE,
    "GNSS outage 600 s": dict(RIDE, peak_x=3.0),
    "IMU NaN burst 2 s": RIDE,
    "time jump +30 s (> dt_max)": RIDE,
    "time going back": {"verdict": "refuse", "message": "not strictly increasing"},
    "duplicated epoch": {"verdict": "refuse", "message": "not strictly increasing"},
    "IMU frozen 30 s": dict(RIDE, recover_s=120.0, peak_x=20.0),
    "f saturated 5 s": dict(RIDE, recover_s=90.0),
    "GNSS radius jump 0.5 m for 20 s": RIDE,
    "timestamp jitter ±1 ms": RIDE,
}


def _recovery(est, truth, t_end):
    """(s until |error| < 2σ holds for 60 s after t_end; peak |error| in the WINDOW_S
    after t_end, mGal)."""
    t = est["t"]
    g = np.interp(t, truth["t"], truth["g3"])
    e = np.abs(est["g3"] - g)
    ok = e <= 2.0 * est["g3_sigma"]
    after = np.flatnonzero(t >= t_end)
    win = (t >= t_end) & (t < t_end + WINDOW_S)
    peak = float(np.nanmax(e[win])) / MGAL if np.any(win) else float("nan")
    for i in after:
        j = np.searchsorted(t, t[i] + 60.0)
        if j <= i or j > t.size:
            break
        if np.all(ok[i:j]):
            return t[i] - t_end, peak
    return float("inf"), peak


def run(gis, out_dir, duration=3600.0):
    """The fault campaign (docs/results.md §6): one exact-kinematics line, each fault of
    ``faults`` applied to its stream at 40 % of the line, every edited stream through gis run.

    Parameters
    ----------
    gis : str
        The gis program.
    out_dir : str
        Where the streams and estimates go.
    duration : float
        s, the line's length.

    Returns
    -------
    list of dict
        Per fault: its name, gis run's exit status and stderr, rows in and out, the epochs
        without GNSS, restarts and skipped rows, the time to come back within 2σ (s), the peak
        error in the WINDOW_S after the fault and the same without it (mGal).
    """
    os.makedirs(out_dir, exist_ok=True)
    base = os.path.join(out_dir, "base")
    flight.write(flight.Flight(duration=duration, seed=71), base)
    header, data = _read_table(os.path.join(base, "stream.csv"))
    truth = read_csv(os.path.join(base, "truth.csv"))
    t_f = 0.4 * duration
    rows = []
    # the same line without a fault: its peak error in each window, for comparison
    bpath = os.path.join(out_dir, "no_fault.est.csv")
    r = subprocess.run([gis, "run", os.path.join(base, "stream.csv"), "-o", bpath], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    baseline = read_csv(bpath)
    for name, (edit, length) in faults(t_f).items():
        d = edit(header, data)
        slug = "".join(ch if ch.isalnum() else "_" for ch in name)
        spath = os.path.join(out_dir, slug + ".csv")
        epath = os.path.join(out_dir, slug + ".est.csv")
        _write_table(spath, header, d)
        if os.path.exists(epath):
            os.remove(epath)
        r = subprocess.run([gis, "run", spath, "-o", epath], capture_output=True, text=True)
        row = {"fault": name, "exit": r.returncode, "rows_in": d.shape[0], "stderr": r.stderr}
        if r.returncode == 0:
            est = read_csv(epath)
            first = int(np.argmax(np.isfinite(est["g3"])))
            row["rows_out"] = est["t"].size
            row["nonfinite"] = int(np.count_nonzero(~np.isfinite(est["g3"][first:])))
            row["restarts"] = r.stderr.count("filter restarted")
            row["skipped"] = int(np.count_nonzero(est["flags"].astype(int) & 64))
            row["gated"] = int(np.count_nonzero(est["flags"].astype(int) & 4))
            row["no_gnss"] = int(np.count_nonzero((est["flags"].astype(int) & 1) == 0)) - row["skipped"]
            shift = 30.0 if "time jump" in name else 0.0
            row["recover_s"], row["peak_mgal"] = _recovery(est, {"t": truth["t"] + np.where(truth["t"] >= t_f, shift, 0.0),
                                                               "g3": truth["g3"]}, t_f + length + shift)
            row["peak_no_fault"] = _recovery(baseline, truth, t_f + length)[1]
        else:
            row["rows_out"] = 0
            row["output_left"] = os.path.exists(epath)
        rows.append(row)
    return rows


def check(rows):
    """The violated expectations of the campaign (EXPECT): a crash, a fault ridden through that
    was to be refused or the reverse, a lost or duplicated row, a non-finite output, a refusal
    that leaves an output or does not name its cause, a recovery or a peak error beyond its
    bound.

    Parameters
    ----------
    rows : list of dict
        The campaign's results (``run``), one per fault.

    Returns
    -------
    list of str
        One message per violation (empty: every fault behaved as expected).
    """
    bad = []
    for r in rows:
        name = r["fault"]
        want = EXPECT.get(name)
        if want is None:
            bad.append(f"{name}: no expected verdict")
            continue
        if r["exit"] not in (0, 1):
            bad.append(f"{name}: exit status {r['exit']} (crash?)")
        elif want["verdict"] == "refuse":
            if r["exit"] != 1:
                bad.append(f"{name}: accepted (exit {r['exit']}), the row policy refuses it")
            elif r.get("output_left"):
                bad.append(f"{name}: refused but an output was left")
            elif want["message"] not in r["stderr"]:
                bad.append(f"{name}: refused without naming the cause ('{want['message']}')")
        elif r["exit"] != 0:
            bad.append(f"{name}: refused (exit {r['exit']}), it must be ridden through: "
                       f"{r['stderr'].strip()[-200:]}")
        elif r["rows_out"] != r["rows_in"]:
            bad.append(f"{name}: {r['rows_out']} rows written for {r['rows_in']} read")
        elif r["nonfinite"]:
            bad.append(f"{name}: {r['nonfinite']} non-finite g3 values")
        else:
            if not r["recover_s"] <= want["recover_s"]:
                bad.append(f"{name}: back within 2 sigma after {r['recover_s']:.0f} s "
                           f"(bound {want['recover_s']:.0f} s)")
            limit = want["peak_x"] * r["peak_no_fault"] + want["peak_add"]
            if not r["peak_mgal"] <= limit:
                bad.append(f"{name}: peak error {r['peak_mgal']:.2f} mGal (bound {limit:.2f})")
    return bad


def table(rows):
    """The campaign's results as a Markdown table.

    Parameters
    ----------
    rows : list of dict
        The campaign's results (``run``): each becomes a row.

    Returns
    -------
    str
        Header, separator and one row per fault.
    """
    out = [f"| fault | what the filter did | rows in / out | time to within 2σ after the fault | "
           f"peak error in the {WINDOW_S:.0f} s after (mGal) | the same without the fault |",
           "|---|---|---|---|---|---|"]
    for r in rows:
        if r["exit"] != 0:
            msg = r["stderr"].strip().splitlines()[-1] if r["stderr"].strip() else ""
            did = f"file refused (exit {r['exit']}, no output): {msg.split(chr(39) + 't' + chr(39) + ': ')[-1]}"
            out.append(f"| {r['fault']} | {did} | {r['rows_in']} / none | | | |")
            continue
        parts = []
        if r["no_gnss"] > 1:
            parts.append(f"mechanised {r['no_gnss']} epochs without GNSS")
        if r["restarts"]:
            parts.append(f"restarted {r['restarts']}×")
        if r["skipped"]:
            parts.append(f"{r['skipped']} epochs refused")
        if r["gated"]:
            parts.append(f"{r['gated']} updates gated")
        did = ", ".join(parts) or "accepted (nothing to detect)"
        rec = "—" if not np.isfinite(r["recover_s"]) else f"{r['recover_s']:.0f} s"
        out.append(f"| {r['fault']} | {did} | {r['rows_in']} / {r['rows_out']} | {rec} | {r['peak_mgal']:.2f} | "
                   f"{r['peak_no_fault']:.2f} |")
    return "\n".join(out)


def main(argv=None):
    """``gistools faults``: the fault campaign, its table on stdout, and the check of every
    fault's expected verdict (EXPECT).

    Parameters
    ----------
    argv : list of str, optional
        ``[--gis PATH] [--out DIR] [--duration S]``.

    Returns
    -------
    int
        1 when a fault broke its expectation (each named on stderr), 0 otherwise.
    """
    ap = argparse.ArgumentParser(prog="gistools faults")
    ap.add_argument("--gis", default="build/gis")
    ap.add_argument("--out", default="build/faults")
    ap.add_argument("--duration", type=float, default=3600.0, help="s, length of the line")
    a = ap.parse_args(argv)
    rows = run(a.gis, a.out, a.duration)
    print(table(rows))
    bad = check(rows)
    for b in bad:
        print("VIOLATED:", b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
