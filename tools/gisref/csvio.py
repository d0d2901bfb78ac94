"""Read the project's CSV files (docs/design.md §7) into a dict of float arrays."""
import numpy as np


def read_csv(path):
    names = None
    with open(path) as fh:
        for line in fh:
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            names = [c.strip() for c in s.split(",")]
            break
        if names is None:
            raise ValueError(f"{path}: no header")
        data = np.genfromtxt(fh, delimiter=",", comments="#", dtype=float,
                             missing_values="", filling_values=np.nan)
    data = np.atleast_2d(data)
    return {n: data[:, i] for i, n in enumerate(names)}
