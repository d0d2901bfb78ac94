import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))

from gistools import flight  # noqa: E402


@pytest.fixture(scope="session")
def gis_bin():
    path = os.environ.get("GIS_BIN", os.path.join(ROOT, "build", "gis"))
    if not os.path.isabs(path):
        path = os.path.join(ROOT, path)
    assert os.path.exists(path), f"{path} not built (run make)"
    return path


def header_values(path, prefix):
    """The 'PREFIXkey = value' lines of a gis output's header (before its column line), as
    key -> the value's text (stripped; a '; note' after it kept)."""
    out = {}
    with open(path) as fh:
        for ln in fh:
            if not ln.startswith("#"):
                break
            if ln.startswith(prefix) and "=" in ln:
                k, v = ln[len(prefix):].split("=", 1)
                out[k.strip()] = v.strip()
    return out


def run_gis(gis_bin, *args):
    return subprocess.run([gis_bin, *args], capture_output=True, text=True)


@pytest.fixture(scope="session")
def paper_line(gis_bin, tmp_path_factory):
    """host/scenarios/paper.ini simulated once with seed 5: the directory of gis sim's
    files (stream.csv, truth.csv, ...), shared by the smoothers' tests."""
    d = tmp_path_factory.mktemp("paper_seed5")
    r = run_gis(gis_bin, "sim", os.path.join(ROOT, "host", "scenarios", "paper.ini"), "-o", str(d),
                "--seed", "5")
    assert r.returncode == 0, r.stderr
    return d


@pytest.fixture(scope="session")
def short_flight(tmp_path_factory):
    """A 300 s paper-like flight at 10 Hz with noise."""
    d = tmp_path_factory.mktemp("short")
    fl = flight.Flight(duration=300.0)
    flight.write(fl, str(d))
    return d
