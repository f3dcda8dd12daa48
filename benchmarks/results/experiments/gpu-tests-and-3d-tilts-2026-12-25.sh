#!/usr/bin/env bash
# (Experiment record, 2026-12-25, twelfth session.)  The GPU tests (scripts/gpu_check.sh, no benchmark: the
# eleventh session's operator_positions = "midpoint" whole case has not run on a GPU, and the wall_repulsion check
# moved into solver.gradients since the last GPU run), and beside them on the one card the 3D reference tank's free
# decay at l0 = 0.01 from 0.025 and 0.1 rad (the defaults; 0.05 rad read +1.21-1.24 %): is the 3D section's f1
# excess over 2D amplitude-dependent?  And operator_positions = "midpoint" in 3D at 0.05 rad.
# decay-3d-2026-12-24.py, seed 12345, 8 s, each capped at CAP s.  Brings back env.log, tests.log, decays.tgz.
set -u
source scripts/gpu_env.sh
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
T=$SECONDS
for tilt in 0.025 0.1; do
  TILT=$tilt timeout "${CAP:-560}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-tilt-$tilt-0.01.json" 0.01 12345 8 > "$OUT/d3-tilt-$tilt-0.01.log" 2>&1 &
done
timeout "${CAP:-560}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-midpoint-0.01.json" 0.01 12345 8 '{"operator_positions": "midpoint"}' > "$OUT/d3-midpoint-0.01.log" 2>&1 &
SKIP_BENCH=1 TEST_CAP=${TEST_CAP:-540} bash scripts/gpu_check.sh > "$OUT/check.out" 2>&1
wait
echo "commit $SWEEPMPS_COMMIT, call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
tail -n 25 "$OUT/tests.log"
(cd "$OUT" && tar czf decays.tgz d3-* 2>/dev/null && rm -f d3-* check.out)
ls -la "$OUT"
