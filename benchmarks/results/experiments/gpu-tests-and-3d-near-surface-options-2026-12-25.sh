#!/usr/bin/env bash
# (Experiment record, 2026-12-25, thirteenth session.)  The twelfth session's two options on the GPU:
# (1) the GPU tests, with their two new whole-case rows (density_term_limit 0.97; zero_pressure_fill 3 with
#     zero_pressure_fill_limit 0.97), not yet run on a GPU;
# (2) beside them, the 3D reference tank's free decay at l0 = 0.01 with each option.  In 2D the options take the
#     first-order half of f1's error away (docs/accuracy.md); does the 3D f1 (+1.21 % at 0.01) fall too?  And does the
#     3D liquid sink (its centroid's height, new in decay-3d-2026-12-24.py), as the 3D box at rest does on the CPU?
# decay-3d-2026-12-24.py, seed 12345, 8 s, 0.05 rad; all three jobs on the one GPU at once.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
T=$SECONDS
L0=${L0:-0.01}
timeout "${CAP:-540}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-zpf3-lim0.97-$L0.json" $L0 12345 8 '{"zero_pressure_fill": 3, "zero_pressure_fill_limit": 0.97}' > "$OUT/d3-zpf3-lim0.97-$L0.log" 2>&1 &
timeout "${CAP:-540}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-dtl0.97-$L0.json" $L0 12345 8 '{"density_term_limit": 0.97}' > "$OUT/d3-dtl0.97-$L0.log" 2>&1 &
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  OUT=$OUT/gpu SKIP_BENCH=1 TEST_CAP=${TEST_CAP:-540} bash scripts/gpu_check.sh > "$OUT/gpu_check.log" 2>&1
  tail -n 25 "$OUT/gpu/tests.log" 2>/dev/null | tee -a "$OUT/env.log"
fi
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz d3-* 2>/dev/null && rm -f d3-*)
ls -la "$OUT"
