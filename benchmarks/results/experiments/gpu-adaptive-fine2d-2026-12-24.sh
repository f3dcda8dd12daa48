#!/usr/bin/env bash
# (Experiment record, 2026-12-24, third session.)  One device call, run from the repository root with .whl carried:
#   bash benchmarks/results/experiments/gpu-adaptive-fine2d-2026-12-24.sh
# 1. The cost of numerics.adaptive_dt on the 3D reference case (jobs/kobayashi.toml at 1.2 Hz, dt = 1e-3 s, the
#    sloshing state from t = 0.5 s, 500 steps; python -m benchmarks.gpu), REPEAT times fixed / adaptive in turn.
# 2. The 2D reference case at l0 = 0.0025 with the defaults (dt = 0.1 l0 = 2.5e-4 s, fixed), seeds SEEDS as one
#    process each on the one GPU, T_END s, force recorded every 1 ms; at most CAP2D s.  ADAPTIVE=1 adds
#    numerics.adaptive_dt = true (the step at most 2.5e-4 s; the fixed step stops on the Courant check at t = 1.86 s).
#    REPEAT=0 skips part 1.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%F)" | tee -a "$OUT/env.log"
for i in $(seq "${REPEAT:-2}"); do
  for m in fixed adaptive; do
    if [ $m = fixed ]; then J='{"dt": 0.001}'; else J='{"dt": 0.001, "adaptive_dt": true}'; fi
    timeout 150 python -m benchmarks.gpu --cases 3d --np-steps3d 1 --t3d 0.5 --steps3d 500 --profile-steps 200 \
        --precision-steps 0 --numerics "$J" --out "$OUT/$m-$i" > "$OUT/$m-$i.log" 2>&1
    echo "$m-$i rc=$? $(grep 'CuPy at t' "$OUT/$m-$i.log")" | tee -a "$OUT/env.log"
  done
done
T=$SECONDS
for s in ${SEEDS:-12345 1 2}; do
  timeout "${CAP2D:-380}" python -m sweepmps.cli run jobs/kobayashi_2d.toml --backend cupy \
      --set "excitation.frequency=[1.2]" --set numerics.spacing=0.0025 --set numerics.dt=2.5e-4 \
      --set "numerics.t_end=${T_END:-7.5}" --set numerics.seed=$s --set output.interval=0.001 \
      --set output.checkpoint_interval=0.5 --set "numerics.adaptive_dt=$([ "${ADAPTIVE:-0}" = 1 ] && echo true || echo false)" \
      --out "runs/k2d-0.0025-seed$s" > "$OUT/fine2d-seed$s.log" 2>&1 &
done
wait
echo "fine2d wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tar czf "$OUT/fine2d.tgz" --exclude=checkpoints runs/k2d-0.0025-seed*
ls -la "$OUT"
