#!/usr/bin/env bash
# (Experiment record, 2026-12-25, twelfth session.)  The 3D reference tank's f1 excess over the 2D section is
# amplitude-dependent (l0 = 0.01: +1.49 / +1.22 / +1.25 % from 0.025 / 0.05 / 0.1 rad, where 2D rises +0.66 ->
# +0.91 % from 0.05 to 0.1 rad), as an elastic stiffness of the particle arrangement would be; and in the 3D box
# the repulsion's weight eps moved f1 by a point (W = 0.1 m: +2.19 % at eps 0.5, +1.17 % at 0.2), in 2D by 0.08.
# So: the reference cylinder's decay with gradient_repulsion = 0.2 at l0 = 0.01 and 0.0075, and 0.35 at 0.01.
# decay-3d-2026-12-24.py, seed 12345, 8 s, 0.05 rad, on the one GPU at once, each capped at CAP s.
# Brings back env.log and decays.tgz.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
T=$SECONDS
run() {  # name l0 eps
  timeout "${CAP:-570}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-$1.json" $2 12345 8 "{\"gradient_repulsion\": $3}" > "$OUT/d3-$1.log" 2>&1 &
}
run eps0.2-0.0075 0.0075 0.2
run eps0.2-0.01 0.01 0.2
run eps0.35-0.01 0.01 0.35
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz d3-* 2>/dev/null && rm -f d3-*)
ls -la "$OUT"
