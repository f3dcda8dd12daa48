#!/usr/bin/env bash
# (Experiment record, 2026-12-24, sixth session.)  The 2D reference case (half-full cylinder, A = 15 mm, 1.2 Hz)
# at l0 = 0.0025 (dt = 2.5e-4 s, the defaults' 0.1 l0, adaptive) for several option sets at once, one process each
# on the one GPU, to T_END s, force every 1 ms, resumable (checkpoints every 0.5 s in runs/k2d-v-TAG-seedS).
#   VARIANTS="defaults: surface:numerics.collision_scope=surface" SEEDS="12345 2" CAP=560 \
#     bash benchmarks/results/experiments/gpu-fine2d-variants-2026-12-24.sh
# SPACING and DT (default 0.0025 m and 2.5e-4 s) set l0 and the step (seventh session: l0 = 0.00125).  A run whose
# folder is already there (carried back in) resumes from its checkpoints.
# Each variant is TAG[@SEED]:KEY=VALUE[,KEY=VALUE...] (nothing after the colon: the defaults; @SEED: that seed
# only, instead of SEEDS).  Brings back OUT/env.log,
# OUT/variants.log, OUT/variants.tgz (finished runs' force series, no checkpoints), OUT/variants-ckpt.tgz.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%F)" | tee -a "$OUT/env.log"
T=$SECONDS
for v in ${VARIANTS:-defaults:}; do
  tag=${v%%:*}; rest=${v#*:}
  seeds=${SEEDS:-12345}
  case $tag in *@*) seeds=${tag#*@}; tag=${tag%@*} ;; esac
  sets=()
  IFS=, read -ra kv <<< "$rest"
  for x in "${kv[@]}"; do [ -n "$x" ] && sets+=(--set "numerics.$x"); done
  for s in $seeds; do
    timeout "${CAP:-560}" python -m sweepmps.cli run jobs/kobayashi_2d.toml --backend cupy \
        --set "excitation.frequency=[1.2]" --set numerics.spacing=${SPACING:-0.0025} --set numerics.dt=${DT:-2.5e-4} "${sets[@]}" \
        --set "numerics.t_end=${T_END:-5.0}" --set numerics.seed=$s --set output.interval=0.001 \
        --set output.checkpoint_interval=0.5 --out "runs/k2d-v-$tag-seed$s" > "$OUT/v-$tag-$s.log" 2>&1 &
  done
done
wait
echo "variants wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 4 "$OUT"/v-*.log > "$OUT/variants.log"; rm -f "$OUT"/v-*.log
ls runs/k2d-v-*/cases/*.nc 2>/dev/null | tee -a "$OUT/env.log"
ls -d runs/k2d-v-*/checkpoints/* 2>/dev/null | tee -a "$OUT/env.log"
tar czf "$OUT/variants.tgz" --exclude=checkpoints runs/k2d-v-* 2>/dev/null
ls runs/k2d-v-*/checkpoints/*.h5 >/dev/null 2>&1 && tar czf "$OUT/variants-ckpt.tgz" runs/k2d-v-*/checkpoints
ls -la "$OUT"
