#!/usr/bin/env bash
# (Experiment record, 2026-12-24, fourth session.)  One device call, run from the repository root with .whl carried,
# three parts side by side on the one GPU:
# 1. the CuPy backend's tests at this commit (scripts/gpu_check.sh, SKIP_BENCH=1): the first GPU test run since the
#    adaptive step became the default;
# 2. the 3D reference case at 1.2 Hz (jobs/kobayashi.toml, 12 s, dt = 1e-3 s) with the walls at rest in the
#    divergence (numerics.divergence_wall_velocity = "rest"): is the 3D wall pressures' mean vertical load of +1.35 %
#    (moving walls, 1e-3 s) the step's or the walls'?  runs/k3d-rest, resumable;
# 3. the crossed l0 = 0.0025 runs of gpu-fine2d-crossed-2026-12-24.sh, resumed where the call before left them
#    (CROSSED=0 skips it).
#   CAP=540 bash benchmarks/results/experiments/gpu-tests-and-3d-rest-2026-12-24.sh
# Brings back env.log, tests.log, k3d-rest.log, k3d-rest.tgz, crossed.log, crossed.tgz, crossed-ckpt.tgz.
set -u
source scripts/gpu_env.sh
T=$SECONDS
if [ "${CROSSED:-1}" = 1 ]; then
  CAP=$(( ${CAP:-540} - 20 )) bash benchmarks/results/experiments/gpu-fine2d-crossed-2026-12-24.sh > "$OUT/crossed-driver.log" 2>&1 &
fi
timeout "${CAP3D:-${CAP:-540}}" python -m sweepmps.cli run jobs/kobayashi.toml --backend cupy --only excitation.frequency=1.2 \
    --set numerics.divergence_wall_velocity=rest --set output.checkpoint_interval=0.5 --out runs/k3d-rest \
    > "$OUT/k3d-rest.log" 2>&1 &
OUT=$OUT/check SKIP_BENCH=1 TEST_CAP=${TEST_CAP:-400} bash scripts/gpu_check.sh > "$OUT/check-driver.log" 2>&1
wait
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
cat "$OUT/check/env.log" "$OUT/crossed-driver.log" "$OUT/check-driver.log" >> "$OUT/env.log" 2>/dev/null
mv "$OUT/check/tests.log" "$OUT/tests.log"; rm -rf "$OUT/check" "$OUT/crossed-driver.log" "$OUT/check-driver.log"
tar czf "$OUT/k3d-rest.tgz" --exclude=checkpoints runs/k3d-rest
ls -la "$OUT"
