#!/usr/bin/env bash
# make demo: the paper's experiment end to end, then a realistic-GNSS line and a strapdown
# IMU line. Simulates the flight (truth integrated with CVODE, the paper's sensor errors),
# replays it through the flight library with both schemes, and prints the causal accuracy
# beside the oracle Wiener bound; then the a posteriori path on the realistic lines.
set -euo pipefail
BUILD=${BUILD:-build}
PY=${PY:-.venv/bin/python}
OUT=$BUILD/demo
mkdir -p "$OUT"
export PYTHONPATH=tools
echo "== build/gis sim host/scenarios/paper.ini: the paper's flight, truth by CVODE (docs/design.md §5)"
"$BUILD/gis" sim host/scenarios/paper.ini -o "$OUT"
for scheme in dalembert-2d radius-3d; do
    echo "== build/gis run --scheme $scheme"
    "$BUILD/gis" run "$OUT/stream.csv" -o "$OUT/est-$scheme.csv" --scheme "$scheme"
done
"$PY" - "$OUT" <<'PYEOF'
import sys
from gistools import score
out = sys.argv[1]
print()
print(f"causal g3 accuracy over the 5-95 % span of the line ({out}/truth.csv):")
print(f"  {'scheme':<14}{'RMS error':>12}{'filter sigma':>14}{'Wiener bound':>14}{'ratio':>8}")
for scheme in ("dalembert-2d", "radius-3d"):
    s = score.score(f"{out}/est-{scheme}.csv", f"{out}/truth.csv", f"{out}/stream.csv")
    print(f"  {scheme:<14}{s['causal_rms_mgal']:>9.2f} mGal{s['mean_sigma_mgal']:>9.2f} mGal"
          f"{s['wiener_bound_mgal']:>9.2f} mGal{s['ratio']:>8.2f}")
print("  (Wiener bound: best zero-phase linear post-filter of the direct observation, built")
print("   with the truth; a causal filter cannot reach it. 1 mGal = 1e-5 m/s^2.)")
PYEOF
echo
echo "== a posteriori: build/gis run --smooth --config host/configs/postprocess.ini, build/gis post (every method)"
"$PY" -m gistools.report "$OUT" --figures --config host/configs/postprocess.ini
echo "figures and report: $OUT/fig1.png $OUT/fig2.png $OUT/fig3.png $OUT/fig4.png $OUT/fig5.png $OUT/report.md"

echo
echo "== realistic GNSS: build/gis sim host/scenarios/real_gap.ini (a navigation-grade IMU log and an"
echo "   RTKLIB solution with a 90 s gap and a float interval), then build/gis run imu.csv --gnss gnss.pos --smooth"
"$PY" - "$BUILD" <<'PYEOF'
import os, sys
from gistools import realistic
build = sys.argv[1]
work = os.path.join(build, "demo", "realistic")
r = realistic.evaluate(os.path.join(build, "gis"), "host/scenarios/real_gap.ini", work)
b = r["bound"]
print("  RMS about the mean (the mean is the vertical accelerometer's bias, for the survey's ties):")
print(f"  default a posteriori path (g3_rts):   {r['rts']:.2f} mGal ({r['rts'] / b:.2f}x the bound); "
      f"mean {r['mean']:+.1f} mGal")
print(f"  classic chain at its best cut-off:     {r['classic']:.2f} mGal ({r['classic'] / b:.2f}x; "
      f"cut-off {r['classic_cutoff_s']} s chosen with the truth)")
print(f"  causal (g3):                           {r['causal']:.2f} mGal; after the first "
      f"{r['causal_memory_s']:.0f} s {r['causal_steady']:.2f} mGal, "
      f"{r['causal_steady'] / r['bound_causal']:.2f}x the causal bound ({r['bound_causal']:.2f})")
print(f"  causal on board (flight profile):      after the first {r['causal_memory_s']:.0f} s "
      f"{r['causal_flight']:.2f} mGal, {r['causal_flight'] / r['bound_causal']:.2f}x the causal bound")
print(f"  oracle bound (same line, no gap/float, the IMU's noise in it): {b:.2f} mGal")
print(f"  sigma against the error (NEES, 1 = honest): g3 {r['nees_g3']:.2f}, g3_rts {r['nees_rts']:.2f}, "
      f"dg_rts {r['nees_dg']:.2f} (one noise realisation: the whole sigma is the line's offset's,"
      f" one draw of it);")
print(f"  dg_rts about its mean with sigma given f3 (what a survey weighs by) {r['nees_tied']:.2f}")
print(f"  estimate with dg, dg_rts (mGal, gravity disturbance): {work}/line/est.csv")
realistic.figures(work, "docs")
print("  figures of the README: docs/demo_g3.png docs/demo_errors.png")
PYEOF

echo
echo "== strapdown IMU: build/gis sim host/scenarios/strapdown_fresh_north.ini (a navigation-grade"
echo "   body-frame log at 100 Hz in light turbulence, the same GNSS), then build/gis run imu_body.csv"
echo "   --gnss gnss.pos --smooth through the flight library's strapdown front end, beside a physical"
echo "   platform carrying the same sensors' errors (imu_ref.csv, with gnss_imu.pos: the same fixes at"
echo "   the IMU, where gnss.pos is the antenna's, 1.5 m above it)"
SD=$OUT/strapdown
"$BUILD/gis" sim host/scenarios/strapdown_fresh_north.ini -o "$SD"
NAV=host/configs/navigation_100hz.ini
"$BUILD/gis" run "$SD/imu_body.csv" --gnss "$SD/gnss.pos" --smooth --config "$NAV" -o "$SD/est.csv" \
    2> "$SD/run_body.log" &
body=$!
"$BUILD/gis" run "$SD/imu_ref.csv" --gnss "$SD/gnss_imu.pos" --smooth --config "$NAV" -o "$SD/est_ref.csv" \
    2> "$SD/run_ref.log" || { cat "$SD/run_ref.log"; exit 1; }
wait "$body" || { cat "$SD/run_body.log"; exit 1; }
tail -n 1 "$SD/run_body.log"
"$PY" - "$SD" <<'PYEOF'
import sys
import numpy as np
from gisref.csvio import read_csv
sd = sys.argv[1]
tr = read_csv(f"{sd}/truth.csv")
t0 = None
for line in open(f"{sd}/imu_body.csv"):
    if line.startswith("# sim_t0="):
        t0 = float(line.split("=")[1].split()[0])
        break
print(f"  g3 against the truth after the first 120 s (mGal; RMS about the mean, and the mean):")
print(f"  {'path':<34}{'a posteriori':>14}{'causal':>10}{'mean':>8}")
for label, name in (("strapdown (imu_body.csv)", "est.csv"), ("platform (imu_ref.csv)", "est_ref.csv")):
    e = read_csv(f"{sd}/{name}")
    t = e["t"] - t0
    keep = t > 120.0
    g = np.interp(t[keep], tr["t"], tr["g3"])
    rts = (e["g3_rts"][keep] - g) * 1e5
    causal = (e["g3"][keep] - g) * 1e5
    print(f"  {label:<34}{np.std(rts):>11.2f}   {np.std(causal):>7.2f}   {rts.mean():>6.1f}")
print("  (the mean is the vertical accelerometer's bias: a survey's levelling and base tie remove it)")
PYEOF
