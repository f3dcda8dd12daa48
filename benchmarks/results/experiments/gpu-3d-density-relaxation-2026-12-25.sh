#!/usr/bin/env bash
# (Experiment record, 2026-12-25, twelfth session.)  The 3D cylinder's f1 excess over the 2D section grows as l0
# falls (+0.34 / +0.55 / +0.97 points at l0 = 0.0125 / 0.01 / 0.0075), and neither the density reference, the end
# caps nor the repulsion's weight carry it.  With gamma fixed per step and dt = 0.1 l0 the density term's rate
# gamma / dt grows as l0 falls, and that stiffens the liquid (2D at l0 = 0.01: f1 +2.18 % at dt = 2.5e-4 s with
# gamma fixed, +0.58 % with the rate fixed; docs/accuracy.md).  So: the reference cylinder at l0 = 0.0075 with the
# rate of l0 = 0.01 (density_relaxation_time = 0.1 s, gamma = 0.0075 a step) and half of it (0.2 s).
# decay-3d-2026-12-24.py, seed 12345, 8 s, 0.05 rad, both on the one GPU at once, each capped at CAP s.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
T=$SECONDS
for tau in 0.1 0.2; do
  timeout "${CAP:-500}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-tau$tau-0.0075.json" 0.0075 12345 8 "{\"density_relaxation_time\": $tau}" > "$OUT/d3-tau$tau-0.0075.log" 2>&1 &
done
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz d3-* 2>/dev/null && rm -f d3-*)
ls -la "$OUT"
