"""The fault campaign (gistools faults) on a short line: each fault gets the verdict the
row policy gives it (ridden through with every row and a finite estimate, or the file
refused naming the cause), within its recovery time and peak error (faults.EXPECT)."""
import copy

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


def test_the_checker_catches_a_wrong_verdict_a_slow_recovery_and_a_large_peak():
    """The checker itself, on rows made by hand: each expectation can fail."""
    ride = {"fault": "GNSS outage 10 s", "exit": 0, "rows_in": 100, "rows_out": 100, "nonfinite": 0,
            "recover_s": 0.0, "peak_mgal": 6.0, "peak_no_fault": 6.0, "stderr": ""}
    refuse = {"fault": "time going back", "exit": 1, "rows_in": 100, "rows_out": 0,
              "output_left": False, "stderr": "gis run: x:3:1: column 't': t is not strictly increasing"}
    assert faults.check([ride, refuse]) == []
    cases = [(ride, {"exit": 1, "stderr": "refused"}, "must be ridden through"),
             (ride, {"recover_s": 31.0}, "back within 2 sigma"),
             (ride, {"recover_s": float("inf")}, "back within 2 sigma"),
             (ride, {"peak_mgal": 9.4}, "peak error"),
             (ride, {"rows_out": 99}, "rows written"),
             (refuse, {"exit": 0}, "row policy refuses"),
             (refuse, {"stderr": "other"}, "naming the cause"),
             (refuse, {"output_left": True}, "output was left")]
    for base, change, words in cases:
        row = copy.deepcopy(base)
        row.update(change)
        bad = faults.check([row])
        assert len(bad) == 1 and words in bad[0], (change, bad)
