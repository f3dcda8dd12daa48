#!/usr/bin/env bash
# (Experiment record, 2026-12-24, eighth session.)  3D free decays of the reference tank on one GPU
# (decay-3d-2026-12-24.py, CuPy), several processes on the card at once: l0 = 0.02 / 0.015 / 0.0125 (seed 12345,
# one after another), 0.01 (seeds 12345 / 1 / 2) and 0.0075 (seed 12345, capped at CAP s).  Brings back
# OUT/env.log, OUT/d3-*.json and OUT/d3-*.log.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%F)" | tee -a "$OUT/env.log"
T=$SECONDS
E=benchmarks/results/experiments/decay-3d-2026-12-24.py
python $E cupy "$OUT/d3-coarse.json" 0.02,0.015,0.0125 12345 > "$OUT/d3-coarse.log" 2>&1 &
for s in 12345 1 2; do python $E cupy "$OUT/d3-0.01-$s.json" 0.01 $s > "$OUT/d3-0.01-$s.log" 2>&1 & done
timeout "${CAP:-470}" python $E cupy "$OUT/d3-0.0075.json" 0.0075 12345 > "$OUT/d3-0.0075.log" 2>&1 &
wait
echo "decays wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
cat "$OUT"/d3-*.log >> "$OUT/env.log"
