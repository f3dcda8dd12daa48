#!/usr/bin/env bash
# (Experiment record, 2026-12-25, eleventh session.)  The first GPU call of numerics.wall_repulsion = "normal"
# (built in the tenth session, compiled with NVRTC only), parts side by side on the one GPU:
# 1. the CuPy backend's tests (scripts/gpu_check.sh, SKIP_BENCH=1), with the option's new equivalence tests;
# 2. the 3D reference tank's free decay (decay-3d-2026-12-24.py, 8 s) with the option, l0 = 0.01, seeds 12345 / 1
#    (defaults: +1.21 % / 0.77 % at seed 12345, H100, ninth session);
# 3. the 3D box W = 0.1 m at l0 = 0.01 (decay-box-2026-12-25.py, 6 s) with the option: the NumPy run gave
#    f1 +1.41 %, zeta 2.67 % (tenth session), a whole-run check of the CUDA path;
# 4. the 3D reference case at 1.2 Hz (jobs/kobayashi.toml, 12 s) with the option, resumable in runs/k3d-normal
#    (checkpoints every 0.5 s; carry it to resume in a later call; CAP3D s).
#   CAP=540 bash benchmarks/results/experiments/gpu-wall-repulsion-2026-12-25.sh
# Brings back env.log, tests.log, decays.tgz (d3-*, box-*), k3d-normal.log, k3d-normal.tgz (without checkpoints),
# k3d-ckpt.tgz (checkpoints, to carry on).
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
X=benchmarks/results/experiments
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765
export ZETA_BL='{"0.1": 0.003079446068533768, "0.2": 0.0018098535101532536, "0.4": 0.0011750572309629965}'
N='{"wall_repulsion": "normal"}'
T=$SECONDS
FREQ=${FREQ:-1.2}
if [ "${K3D:-1}" = 1 ]; then
  timeout "${CAP3D:-${CAP:-540}}" python -m sweepmps.cli run jobs/kobayashi.toml --backend cupy --only excitation.frequency=$FREQ \
      --set numerics.wall_repulsion=normal --set output.checkpoint_interval=0.5 --out runs/k3d-normal \
      > "$OUT/k3d-normal.log" 2>&1 &
fi
if [ "${DECAYS:-1}" = 1 ]; then
  for s in ${SEEDS:-12345 1}; do
    timeout "${CAP:-540}" python $X/decay-3d-2026-12-24.py cupy "$OUT/d3-normal-0.01-$s.json" 0.01 $s 8 "$N" > "$OUT/d3-normal-0.01-$s.log" 2>&1 &
  done
  timeout "${CAP:-540}" python $X/decay-box-2026-12-25.py cupy "$OUT/box-normal-0.1.json" 3 0.01 0.1 12345 6 "$N" > "$OUT/box-normal-0.1.log" 2>&1 &
fi
if [ "${TESTS_ON:-1}" = 1 ]; then
  OUT=$OUT/check SKIP_BENCH=1 TEST_CAP=${TEST_CAP:-420} bash scripts/gpu_check.sh > "$OUT/check-driver.log" 2>&1
  mv "$OUT/check/tests.log" "$OUT/tests.log"; cat "$OUT/check/env.log" >> "$OUT/env.log"; rm -rf "$OUT/check"
fi
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
cat "$OUT/check-driver.log" >> "$OUT/env.log" 2>/dev/null; rm -f "$OUT/check-driver.log"
tail -n 3 "$OUT"/d3-*.log "$OUT"/box-*.log >> "$OUT/env.log" 2>/dev/null
(cd "$OUT" && tar czf decays.tgz d3-* box-* 2>/dev/null && rm -f d3-* box-*)
if [ -d runs/k3d-normal ]; then
  tar czf "$OUT/k3d-normal.tgz" --exclude=checkpoints runs/k3d-normal
  tar czf "$OUT/k3d-ckpt.tgz" runs/k3d-normal
fi
ls -la "$OUT"
