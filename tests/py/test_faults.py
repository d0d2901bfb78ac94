"""The fault campaign (gistools faults) on a short line: no fault may crash gis run, lose
or duplicate an output row, or produce a non-finite estimate; each is handled the way the
row policy says (refused epochs, a restart, a refused file)."""
from gistools import faults


def test_no_fault_crashes_loses_rows_or_gives_non_finite_output(gis_bin, tmp_path):
    rows = faults.run(gis_bin, str(tmp_path), duration=1200.0)
    assert faults.check(rows) == []
    by = {r["fault"]: r for r in rows}
    assert by["IMU NaN burst 2 s"]["skipped"] == 20
    assert by["time jump +30 s (> dt_max)"]["restarts"] == 1
    assert by["GNSS outage 60 s"]["no_gnss"] == 600
    for name in ("time going back", "duplicated epoch"):
        assert by[name]["exit"] == 1 and "not strictly increasing" in by[name]["stderr"]
        assert not by[name]["output_left"]
    # a sensor frozen for 30 s is noticed: its balance fails the innovation gate
    assert by["IMU frozen 30 s"]["gated"] > 0
