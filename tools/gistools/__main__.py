"""gistools gen|score|study|report|faults|survey|survey-block ... (see --help); also
`python -m gistools`.

gen and score are defined here; study, report, faults, survey and survey-block hand their
arguments to the module of that name (gistools.study, ..., gistools.survey_block)."""
import argparse
import importlib
import json
import sys

from . import flight, score


def _gaps(text):
    out = []
    for part in text.split(","):
        if part:
            a, b = part.split(":")
            out.append((float(a), float(b)))
    return out


SUBPROGRAMS = ("study", "report", "faults", "survey", "survey-block")


def main(argv=None):
    """``gistools``: ``gen`` writes an exact-kinematics flight, ``score`` holds an estimate to its
    truth; study, report, faults, survey and survey-block are passed on to their modules.

    Parameters
    ----------
    argv : list of str, optional
        ``gen -o DIR [--lat ...]``, ``score EST TRUTH STREAM``, or a sub-program's name and its
        arguments (default: sys.argv[1:]).

    Returns
    -------
    int
        The sub-program's status, else 0.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in SUBPROGRAMS:
        return importlib.import_module(f"gistools.{argv[0].replace('-', '_')}").main(argv[1:])
    ap = argparse.ArgumentParser(prog="gistools", epilog="also: " + ", ".join(SUBPROGRAMS) +
                                 " (gistools NAME --help for each)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("gen", help="write stream.csv and truth.csv of an exact-kinematics flight")
    g.add_argument("-o", "--out-dir", required=True)
    d = flight.Flight()
    g.add_argument("--lat", type=float, default=d.lat_deg, help="geocentric start latitude, deg")
    g.add_argument("--lon", type=float, default=d.lon_deg, help="start longitude, deg")
    g.add_argument("--heading", type=float, default=d.heading_deg, help="deg from North, clockwise")
    g.add_argument("--speed", type=float, default=d.speed, help="ground speed, m/s")
    g.add_argument("--alt", type=float, default=d.alt, help="start height above a, m")
    g.add_argument("--amp", type=float, default=d.amp, help="vertical sinusoid amplitude, m")
    g.add_argument("--duration", type=float, default=d.duration, help="s")
    g.add_argument("--rate", type=float, default=d.rate, help="IMU rate, Hz")
    g.add_argument("--gnss-rate", type=float, default=None, help="GNSS rate, Hz (default: IMU rate)")
    g.add_argument("--gaps", type=_gaps, default=[], help="t0:t1[,t0:t1] seconds without GNSS")
    g.add_argument("--outliers", type=int, default=0, help="number of gross r'' errors")
    g.add_argument("--noise", choices=["on", "off"], default="on")
    g.add_argument("--seed", type=int, default=1)
    g.add_argument("--no-dw", action="store_true", help="omit dw1..dw3 columns")
    g.add_argument("--no-anomaly", action="store_true", help="normal field only (no point masses)")
    s = sub.add_parser("score", help="causal RMS against truth and the oracle Wiener bound (mGal)")
    s.add_argument("--est", required=True)
    s.add_argument("--truth", required=True)
    s.add_argument("--stream", required=True)
    a = ap.parse_args(argv)
    if a.cmd == "gen":
        fl = flight.Flight(lat_deg=a.lat, lon_deg=a.lon, heading_deg=a.heading, speed=a.speed,
                           alt=a.alt, amp=a.amp, duration=a.duration, rate=a.rate,
                           gnss_rate=a.gnss_rate if a.gnss_rate else a.rate, gaps=a.gaps,
                           outliers=a.outliers, noise=a.noise == "on", seed=a.seed,
                           with_dw=not a.no_dw, masses=[] if a.no_anomaly else None)
        flight.write(fl, a.out_dir)
        print(f"gistools gen: {a.out_dir}/stream.csv, {a.out_dir}/truth.csv "
              f"({int(round(a.duration * a.rate))} epochs)", file=sys.stderr)
    else:
        print(json.dumps(score.score(a.est, a.truth, a.stream)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
