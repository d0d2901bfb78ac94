"""Golden fixtures for the C flight library (issue 4).

    python -m gisref.fixtures OUT_DIR          # make fixtures: OUT_DIR = tests/fixtures
    python -m gisref.fixtures --check DIR      # exit 1 if regeneration would change DIR

Each fixture is a short stream (gis-stream/1) NAME.stream.csv and the reference's
per-epoch result NAME.ref.csv: flags, the state x0..x9, the covariance diagonal
p0..p9, innovation, its sigma and the NIS (units of the state layout, gis_state.h)."""
import argparse
import math
import os
import sys
import tempfile

import numpy as np

from gistools import flight
from gistools.csvio import read_csv

from . import __main__ as runner
from . import filter as gf

FIXTURES = {
    # name: (flight keywords, scheme, stream edits)
    "paper_short": (dict(duration=250.0, seed=21), "dalembert-2d", None),
    "lowrate_gap": (dict(duration=150.0, rate=20.0, gnss_rate=2.0, gaps=[(60.0, 120.0)], heading_deg=30.0,
                         lat_deg=55.0, speed=80.0, seed=22), "dalembert-2d", None),
    "outliers_bad_row": (dict(duration=250.0, outliers=4, seed=23), "dalembert-2d", "nan_imu_row"),
    "radius3d": (dict(duration=250.0, heading_deg=200.0, seed=24), "radius-3d", None),
    "no_dw_north": (dict(duration=250.0, heading_deg=0.0, lat_deg=35.0, with_dw=False, seed=25),
                    "dalembert-2d", None),
}
REF_COLUMNS = (["t", "flags"] + [f"x{i}" for i in range(10)] + [f"p{i}" for i in range(10)]
               + ["innovation", "innovation_sigma", "nis"])
TOLERANCE = 1e-12  # relative change that counts as a changed fixture on regeneration


def _write_stream(fl, path, edit):
    tr = flight.truth(fl)
    st = flight.stream(fl, tr)
    names = ["t", "f1", "f2", "f3", "w1", "w2", "w3", "r", "rdot", "rddot", "lat"]
    cols = [st["t"], *st["f"].T, *st["w"].T, st["r"], st["rdot"], st["rddot"], st["lat"]]
    if fl.with_dw:
        names += ["dw1", "dw2", "dw3"]
        cols += [*st["dw"].T]
    data = np.column_stack(cols)
    if edit == "nan_imu_row":
        data[777, 1] = np.nan  # f1 not finite on one row: the epoch is refused
    with open(path, "w") as fh:
        fh.write("# format=gis-stream/1\n# producer=gisref.fixtures (gistools.flight exact kinematics)\n")
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, data, fmt="%.15g", delimiter=",")


def _write_ref(rows, path, scheme):
    with open(path, "w") as fh:
        fh.write(f"# format=gisref-fixture/1\n# scheme={scheme}\n# config=defaults\n"
                 "# x0..x9: state (gis_state.h units), p0..p9: covariance diagonal, flags as gis run\n")
        fh.write(",".join(REF_COLUMNS) + "\n")
        for r in rows:
            vals = [r["t"], r["flags"], *r["x"], *r["p_diag"], r["innovation"], r["innovation_sigma"], r["nis"]]
            fh.write(",".join("%d" % v if i == 1 else "%.15e" % v for i, v in enumerate(vals)) + "\n")


def generate(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    for name, (kw, scheme, edit) in FIXTURES.items():
        fl = flight.Flight(**kw)
        spath = os.path.join(out_dir, f"{name}.stream.csv")
        _write_stream(fl, spath, edit)
        cfg = gf.Config(scheme=scheme)
        rows = runner.run(read_csv(spath), cfg)
        _write_ref(rows, os.path.join(out_dir, f"{name}.ref.csv"), scheme)
        print(f"fixture {name}: {len(rows)} epochs, {scheme}", file=sys.stderr)


def _same(a, b):
    x, y = read_csv(a), read_csv(b)
    if x.keys() != y.keys():
        return False
    for k in x:
        u, v = x[k], y[k]
        if u.shape != v.shape or not np.array_equal(np.isnan(u), np.isnan(v)):
            return False
        m = ~np.isnan(u)
        if np.any(np.abs(u[m] - v[m]) > TOLERANCE * np.maximum(np.abs(u[m]), 1e-300)):
            return False
    return True


def check(directory):
    with tempfile.TemporaryDirectory() as tmp:
        generate(tmp)
        changed = [f for f in sorted(os.listdir(tmp))
                   if not os.path.exists(os.path.join(directory, f)) or not _same(os.path.join(tmp, f), os.path.join(directory, f))]
    for f in changed:
        print(f"fixture changed on regeneration: {f} (run make fixtures and review the diff)", file=sys.stderr)
    return 1 if changed else 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="gisref.fixtures")
    ap.add_argument("dir")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args(argv)
    return check(a.dir) if a.check else generate(a.dir) or 0


if __name__ == "__main__":
    sys.exit(main())
