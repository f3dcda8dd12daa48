#!/usr/bin/env bash
# (Experiment record, 2026-12-25, thirteenth session, second call.)  The first call put the 3D reference tank's f1
# at l0 = 0.01 at +1.44 % with zero_pressure_fill 3 / limit 0.97 and +1.64 % with density_term_limit 0.97, both
# above the defaults' +1.21 % (twelfth session, without the centroid's height).  On the same warm card: the
# defaults again (the baseline, now with the centroid's height); the zero-pressure neighbours at weight 1; and
# weight 3 with the density term out of the near-surface rows as well (2D: +0.95 % at 0.01).
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
T=$SECONDS
L0=${L0:-0.01}
run() { timeout "${CAP:-560}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-$1-$L0.json" $L0 12345 8 "$2" > "$OUT/d3-$1-$L0.log" 2>&1 & }
run defaults '{}'
run zpf1-lim0.97 '{"zero_pressure_fill": 1, "zero_pressure_fill_limit": 0.97}'
run zpf3-lim0.97-dtl0.97 '{"zero_pressure_fill": 3, "zero_pressure_fill_limit": 0.97, "density_term_limit": 0.97}'
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz d3-* 2>/dev/null && rm -f d3-*)
ls -la "$OUT"
