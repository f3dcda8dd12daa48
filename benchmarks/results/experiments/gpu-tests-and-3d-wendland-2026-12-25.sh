#!/usr/bin/env bash
# (Experiment record, 2026-12-25, sixteenth session.)  The GPU tests (scripts/gpu_check.sh, no benchmark: the new
# Backend.wendland_density kernel and the two whole-case rows with density_term_estimate = "wendland"), and beside
# them on the one card the 3D reference section on a quarter of the length (L = 0.235 m, as the fourteenth
# session's ladder) in free decay: the defaults at l0 = 0.01 (the same-call baseline) and the density term's
# Wendland estimate at 0.01 and 0.0075.  decay-3d-resumable-2026-12-25.py, seed 12345, 8 s, SAVE_CENTROID=1.
# (The whole-case rows include calibrated_number_density, added after the script.)  Brings back env.log, tests.log, d3w.tgz (the decays' JSON and logs).
# NOT RUN: the session had 231 s of device time left, too little to start a machine (the kernel compiles with
# nvcc 2D / 3D, double / float, here); the next session's first device call.  The seventeenth session (2026-12-25)
# called for a machine sixteen times from 14:20 to 16:40 UTC (H200 and H100, this call and a tests-only one; four
# refused without a try); none could be started, and the failed starts used 1516 s of its 1800 s.  Still not run.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
T=$SECONDS
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765 SAVE_CENTROID=1 TANK_LENGTH=0.235
R=benchmarks/results/experiments/decay-3d-resumable-2026-12-25.py
W='{"density_term_estimate": "wendland"}'
( timeout "${CAP:-540}" python $R cupy "$OUT/d3w-defaults-0.01.json" 0.01 12345 8 1000 > "$OUT/d3w-defaults-0.01.log" 2>&1
  timeout "${CAP:-540}" python $R cupy "$OUT/d3w-wendland-0.0075.json" 0.0075 12345 8 1000 "$W" \
    > "$OUT/d3w-wendland-0.0075.log" 2>&1 ) &
timeout "${CAP:-540}" python $R cupy "$OUT/d3w-wendland-0.01.json" 0.01 12345 8 1000 "$W" > "$OUT/d3w-wendland-0.01.log" 2>&1 &
SKIP_BENCH=1 TEST_CAP=${TEST_CAP:-540} bash scripts/gpu_check.sh > "$OUT/check.out" 2>&1
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3w-*.log >> "$OUT/env.log" 2>/dev/null
tail -n 25 "$OUT/tests.log"
(cd "$OUT" && tar czf d3w.tgz d3w-* 2>/dev/null && rm -f d3w-* check.out)
ls -la "$OUT"
