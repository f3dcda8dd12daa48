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
# Since the sixth session it hands the runs to gpu-fine2d-variants-2026-12-24.sh (the same runs and settings; the
# folders are now runs/k2d-v-TAG-seedS and the files OUT/variants.log, OUT/variants.tgz, OUT/variants-ckpt.tgz).
set -u
declare -A SETS=([step]="dt=1.25e-4" [rest]="dt=2.5e-4,divergence_wall_velocity=rest" [courant]="dt=2.5e-4,courant_max=0.25")
variants=""
for tag in ${TAGS:-step rest}; do variants="$variants $tag:${SETS[$tag]}"; done
VARIANTS="$variants" SEEDS="${SEEDS:-12345 2}" exec bash "$(dirname "$0")/gpu-fine2d-variants-2026-12-24.sh"
