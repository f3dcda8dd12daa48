#!/usr/bin/env bash
# (Experiment record, 2026-12-24, fourth session.)  The 2D reference case (half-full cylinder, A = 15 mm, 1.2 Hz)
# at l0 = 0.0025 with the two changes of the defaults of 2026-12-24 crossed: the defaults' noise there (dt = 0.1 l0,
# moving walls) was about twice that of the defaults before (dt = 0.05 l0, walls at rest).  Four runs, one process
# each on the one GPU, to T_END s, force every 1 ms, resumable (checkpoints every 0.5 s in runs/k2d-x-*; a second
# call on the still-warm machine goes on where the first stopped):
#   step   dt = 1.25e-4 s (0.05 l0), walls moving with the body force (the default), seeds SEEDS
#   rest   dt = 2.5e-4 s (0.1 l0, the default), walls at rest in the divergence, seeds SEEDS
#   courant  (TAGS=courant, a later call) dt = 2.5e-4 s, the defaults, but the adaptive step's Courant limit 0.25
#          instead of 0.5: the step is min(2.5e-4 s, 0.25 l0 / u_max), below 2.5e-4 s only where a particle is
#          faster than 2.5 m/s (the step 1.25e-4 s keeps a 5-m/s splash at that Courant number)
# Run from the repository root with .whl carried:  CAP=560 bash benchmarks/results/experiments/gpu-fine2d-crossed-2026-12-24.sh
# Brings back OUT/env.log, OUT/crossed.log, OUT/crossed.tgz (the finished runs' force series, no checkpoints)
# and OUT/crossed-ckpt.tgz (the unfinished runs' checkpoints).
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%F)" | tee -a "$OUT/env.log"
T=$SECONDS
for tag in ${TAGS:-step rest}; do
  case $tag in
    step) sets=(--set numerics.dt=1.25e-4) ;;
    rest) sets=(--set numerics.dt=2.5e-4 --set numerics.divergence_wall_velocity=rest) ;;
    courant) sets=(--set numerics.dt=2.5e-4 --set numerics.courant_max=0.25) ;;
  esac
  for s in ${SEEDS:-12345 2}; do
    timeout "${CAP:-560}" python -m sweepmps.cli run jobs/kobayashi_2d.toml --backend cupy \
        --set "excitation.frequency=[1.2]" --set numerics.spacing=0.0025 "${sets[@]}" \
        --set "numerics.t_end=${T_END:-5.0}" --set numerics.seed=$s --set output.interval=0.001 \
        --set output.checkpoint_interval=0.5 --out "runs/k2d-x-$tag-seed$s" > "$OUT/x-$tag-$s.log" 2>&1 &
  done
done
wait
echo "crossed wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
tail -n 4 "$OUT"/x-*.log > "$OUT/crossed.log"; rm -f "$OUT"/x-*.log
ls runs/k2d-x-*/cases/*.nc 2>/dev/null | tee -a "$OUT/env.log"
ls -d runs/k2d-x-*/checkpoints/* 2>/dev/null | tee -a "$OUT/env.log"
tar czf "$OUT/crossed.tgz" --exclude=checkpoints runs/k2d-x-* 2>/dev/null
# the unfinished runs' checkpoints, should the machine not stay warm for the next call (carry runs/ back then)
ls runs/k2d-x-*/checkpoints/*.h5 >/dev/null 2>&1 && tar czf "$OUT/crossed-ckpt.tgz" runs/k2d-x-*/checkpoints
ls -la "$OUT"
