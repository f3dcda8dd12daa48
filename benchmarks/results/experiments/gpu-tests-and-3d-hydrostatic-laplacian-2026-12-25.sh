#!/usr/bin/env bash
# (Experiment record, 2026-12-25, thirteenth session, third call.)  numerics.hydrostatic_laplacian_limit (new) with
# density_term_limit, both 0.97: the near-surface rows exact for the liquid at rest.  On the CPU it keeps the 3D box
# at rest (centroid -0.02 %, wall force +0.08 %; defaults -0.15 / -0.21 %) and the 2D f1 converges (+1.38 / +0.94 /
# +0.28 % at l0 = 0.01 / 0.0075 / 0.005, seed 12345).  Here: the GPU tests (the new first-moment check and two
# whole-case rows), and beside them the 3D reference tank's decay at l0 = 0.01 and 0.0075 with the two options.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
T=$SECONDS
NUM='{"density_term_limit": 0.97, "hydrostatic_laplacian_limit": 0.97}'
for L0 in ${L0S:-0.01 0.0075}; do
  timeout "${CAP:-560}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-dtl-hll-$L0.json" $L0 12345 8 "$NUM" > "$OUT/d3-dtl-hll-$L0.log" 2>&1 &
done
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  OUT=$OUT/gpu SKIP_BENCH=1 TEST_CAP=${TEST_CAP:-540} bash scripts/gpu_check.sh > "$OUT/gpu_check.log" 2>&1
  tail -n 25 "$OUT/gpu/tests.log" 2>/dev/null | tee -a "$OUT/env.log"
fi
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 3 "$OUT"/d3-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz d3-* 2>/dev/null && rm -f d3-*)
ls -la "$OUT"
