"""python -m gisref run STREAM.csv -o EST.csv [--scheme NAME] [--config FILE]

Same input (gis-stream/1), configuration and output columns as `build/gis run`, and the
same row policy (README.md): bad IMU rows are skipped with a warning, out-of-range GNSS is
dropped for the epoch, a gap beyond dt_max restarts the filter."""
import argparse
import math
import os
import sys
import tempfile

import numpy as np

from .csvio import read_csv

from . import filter as gf

COLUMNS = ["t", "g3", "g3_sigma", "f3", "f3_sigma", "g1", "g2", "q1", "q2", "q1_sigma", "q2_sigma",
           "q3_sigma", "p1_sigma", "p2_sigma", "p3_sigma", "tilt1", "tilt2", "innovation",
           "innovation_sigma", "nis", "flags"]


def inputs(st):
    """The filter inputs of a stream, row by row (gis-stream/1, docs/design.md §7): an empty or
    NaN GNSS field means no GNSS at that row, and ω̇ is used when all its columns are given.

    Parameters
    ----------
    st : dict of str to numpy.ndarray
        The stream as ``read_csv`` gives it.

    Yields
    ------
    dict
        t (s), f (3, m/s²), w (3, rad/s), dw (3, rad/s²), has_dw, has_gnss, r (m), rdot (m/s),
        rddot (m/s²), lat (rad), r_sigma (m).
    """
    n = st["t"].size
    has_dw_col = all(c in st for c in ("dw1", "dw2", "dw3"))
    for k in range(n):
        dw = np.array([st[c][k] for c in ("dw1", "dw2", "dw3")]) if has_dw_col else np.zeros(3)
        has_dw = has_dw_col and not np.any(np.isnan(dw))
        g = [st[c][k] for c in ("r", "rdot", "rddot", "lat")]
        r_sigma = st["r_sigma"][k] if "r_sigma" in st else 0.0
        yield dict(t=st["t"][k], f=np.array([st["f1"][k], st["f2"][k], st["f3"][k]]),
                   w=np.array([st["w1"][k], st["w2"][k], st["w3"][k]]),
                   dw=dw if has_dw else np.zeros(3), has_dw=has_dw,
                   has_gnss=not any(math.isnan(v) for v in g),
                   r=g[0], rdot=g[1], rddot=g[2], lat=math.radians(g[3]),
                   r_sigma=0.0 if math.isnan(r_sigma) else r_sigma)


def run(st, cfg, keep_state=False, flt=None):
    """The filter over a whole stream with the row policy of gis run (README "Row policy"):
    out-of-range GNSS values → the epoch without GNSS; a gap beyond dt_max → a restart; a
    refused epoch repeats the last estimate, flagged skipped.

    Parameters
    ----------
    st : dict of str to numpy.ndarray
        The stream.
    cfg : Config
    keep_state : bool
        Also keep x, its covariance's diagonal and the correction per row.
    flt : Filter, optional
        The filter to step (default: a new ``Filter(cfg)``), e.g. a ``LagFilter``.

    Returns
    -------
    list of dict
        One output per row (the columns of gis-estimate/1).
    """
    flt = gf.Filter(cfg) if flt is None else flt
    rows, last = [], None
    for inp in inputs(st):
        status, out = flt.step(inp)
        if status in (gf.ERR_RANGE, gf.ERR_NONFINITE) and inp["has_gnss"]:
            inp2 = dict(inp, has_gnss=False)
            s2, o2 = flt.step(inp2)
            if s2 == gf.OK:
                status, out = s2, o2
        if status == gf.ERR_TIME:
            flt.restart()
            status, out = flt.step(inp)
        if status == gf.OK:
            last = out
            rows.append(out)
        else:
            skipped = dict(last) if last else {c: math.nan for c in COLUMNS}
            if last is None:
                skipped["x"] = np.full(gf.model.NX, math.nan)
                skipped["p_diag"] = np.full(gf.model.NX, math.nan)
                skipped["correction"] = np.full(6, math.nan)
            skipped["t"] = inp["t"]
            skipped["flags"] = gf.FLAG_SKIPPED
            if "lagged" in skipped:
                skipped["lagged"], skipped["lag_closed"] = [], False  # a refused epoch gives nothing out
            rows.append(skipped)
    return rows


def write_estimate(rows, path, scheme, source):
    """Write rows as a gis-estimate/1 file, complete or not at all (a temporary renamed into
    place).

    Parameters
    ----------
    rows : list of dict
        From ``run``.
    path : str
    scheme : str
    source : str
        The stream's path, for the header.
    """
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".tmp.", dir=d)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(f"# format=gis-estimate/1\n# producer=gisref (numpy reference)\n# source={source}\n"
                     f"# scheme={scheme}\n# columns and units as build/gis run (README.md)\n")
            fh.write(",".join(COLUMNS) + "\n")
            for r in rows:
                fh.write(",".join(repr(float(r[c])) if c != "flags" else str(int(r[c])) for c in COLUMNS) + "\n")
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main(argv=None):
    """``gisref run STREAM -o EST [--scheme S] [--config INI]``: the causal estimate of a stream
    through the numpy reference.

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        The exit status.
    """
    ap = argparse.ArgumentParser(prog="gisref")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="causal estimate through the numpy reference")
    r.add_argument("stream")
    r.add_argument("-o", "--output", required=True)
    r.add_argument("--scheme", choices=["dalembert-2d", "radius-3d"])
    r.add_argument("--config")
    a = ap.parse_args(argv)
    cfg = gf.Config()
    if a.config:
        cfg = gf.load_config(a.config, cfg)
    if a.scheme:
        cfg.scheme = a.scheme
    st = read_csv(a.stream)
    rows = run(st, cfg)
    write_estimate(rows, a.output, cfg.scheme, a.stream)
    print(f"gisref run: {len(rows)} epochs -> {a.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
