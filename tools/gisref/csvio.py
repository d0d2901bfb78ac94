"""Read the project's CSV files (docs/design.md §7) into a dict of float arrays."""
import numpy as np


def read_csv(path):
    """Read one of the project's CSV files (docs/design.md §7): '#' comment lines, one header
    line of column names, rows of numbers; an empty field reads as NaN.

    Parameters
    ----------
    path : str
        A gis-stream/1, gis-truth/1 or gis-estimate/1 file (or any of the same form).

    Returns
    -------
    dict of str to numpy.ndarray
        Column name to its values (float).

    Raises
    ------
    ValueError
        When the file has no header line.
    """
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
