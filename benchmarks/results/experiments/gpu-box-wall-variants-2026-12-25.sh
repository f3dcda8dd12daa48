#!/usr/bin/env bash
# (Experiment record, 2026-12-25, eleventh session.)  What carries the 3D end walls' damping that
# wall_repulsion = "normal" leaves: the 3D box (decay-box-2026-12-25.py, 6 s) and the reference cylinder
# (decay-3d-2026-12-24.py, 8 s) with the wall pairs' divergence along the normal (wall_divergence = "normal", the
# sliding liquid's U / l0 source of docs/accuracy.md) alone and with the normal repulsion, the normal repulsion
# without shifting, and the remaining damping against l0 and W; all side by side on the one GPU, each capped at CAP s.
# Brings back env.log and decays.tgz (box-*.json/log, d3-*.json/log).
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
export ZETA_BL='{"0.1": 0.003079446068533768, "0.2": 0.0018098535101532536, "0.4": 0.0011750572309629965}'
RN='"wall_repulsion": "normal"'
DN='"wall_divergence": "normal"'
T=$SECONDS
box() {  # name l0 W numerics-json
  timeout "${CAP:-540}" python $X/decay-box-2026-12-25.py cupy "$OUT/box-$1.json" 3 $2 $3 12345 6 "$4" > "$OUT/box-$1.log" 2>&1 &
}
box divn-0.01-0.1 0.01 0.1 "{$DN}"
box repn-divn-0.01-0.1 0.01 0.1 "{$RN, $DN}"
box repn-noshift-0.01-0.1 0.01 0.1 "{$RN, \"shifting\": \"none\"}"
box repn-divn-0.0075-0.1 0.0075 0.1 "{$RN, $DN}"
box repn-0.0075-0.1 0.0075 0.1 "{$RN}"
box repn-divn-0.01-0.2 0.01 0.2 "{$RN, $DN}"
timeout "${CAP:-540}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-repn-divn-0.01-12345.json" 0.01 12345 8 "{$RN, $DN}" > "$OUT/d3-repn-divn-0.01-12345.log" 2>&1 &
timeout "${CAP:-540}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-divn-0.01-12345.json" 0.01 12345 8 "{$DN}" > "$OUT/d3-divn-0.01-12345.log" 2>&1 &
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/box-*.log "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz box-* d3-* 2>/dev/null && rm -f box-* d3-*)
ls -la "$OUT"
