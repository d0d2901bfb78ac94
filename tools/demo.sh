#!/usr/bin/env bash
# make demo: the paper's experiment end to end. Simulates the flight (truth integrated
# with CVODE, the paper's sensor errors), replays it through the flight library with both schemes,
# and prints the causal accuracy beside the oracle Wiener bound.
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
echo "figures and report: $OUT/fig1.png $OUT/fig2.png $OUT/fig3.png $OUT/fig4.png $OUT/report.md"

echo
echo "== realistic GNSS: build/gis sim host/scenarios/real_gap.ini (an IMU log and an RTKLIB solution"
echo "   with a 90 s gap and a float interval), then build/gis run imu.csv --gnss gnss.pos --smooth"
"$PY" - "$BUILD" <<'PYEOF'
import os, sys
from gistools import realistic
build = sys.argv[1]
work = os.path.join(build, "demo", "realistic")
r = realistic.evaluate(os.path.join(build, "gis"), "host/scenarios/real_gap.ini", work)
b = r["bound"]
print(f"  default a posteriori path (g3_rts):   {r['rts']:.2f} mGal ({r['rts'] / b:.2f}x the bound)")
print(f"  classic chain at its best cut-off:     {r['classic']:.2f} mGal ({r['classic'] / b:.2f}x; "
      f"cut-off {r['classic_cutoff_s']} s chosen with the truth)")
print(f"  causal (g3):                           {r['causal']:.2f} mGal")
print(f"  oracle bound (same line, no gap/float): {b:.2f} mGal")
print(f"  sigma against the error (NEES, 1 = honest): g3 {r['nees_g3']:.2f}, g3_rts {r['nees_rts']:.2f}, "
      f"dg_rts {r['nees_dg']:.2f} (one noise realisation)")
print(f"  estimate with dg, dg_rts (mGal, gravity disturbance): {work}/line/est.csv")
realistic.figures(work, "docs")
print("  figures of the README: docs/demo_g3.png docs/demo_errors.png")
PYEOF
