#!/usr/bin/env bash
# (Experiment record, 2026-12-24.)  One device call: the GPU equivalence tests (tests/test_gpu_backend.py, with
# the new numerics.divergence_wall_velocity = 'body' cases), then the 3D reference case (jobs/kobayashi.toml,
# 1.2 Hz, l0 = 0.01, T_END s) twice: the walls moving by the body force in the divergence at dt = 1e-3 s, and
# the walls at rest at the job's 5e-4 s (the defaults of 2f79d26).  The per-case netCDF files and the logs come
# back in $OUT.  Run from the repository root by the device tool, with .whl carried:
#   bash benchmarks/results/experiments/body-3d-2026-12-24.sh
# ONLY_BODY=1 runs the first of the two 3D runs only (a short device budget).
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%F)" | tee -a "$OUT/env.log"
T=$SECONDS
timeout "${TEST_CAP:-200}" python -m pytest -q -x tests/test_gpu_backend.py 2>&1 | tail -n 15 > "$OUT/tests.log"
echo "tests wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
RUNS=("body-dt1e-3:numerics.divergence_wall_velocity=body:numerics.dt=1e-3")
[ "${ONLY_BODY:-0}" = 1 ] || RUNS+=("rest-dt5e-4:numerics.divergence_wall_velocity=rest:numerics.dt=5e-4")
for run in "${RUNS[@]}"; do
  IFS=: read -r label s1 s2 <<< "$run"
  T=$SECONDS
  timeout "${CAP:-200}" python -m sweepmps.cli run jobs/kobayashi.toml --backend cupy --only "excitation.frequency=1.2" \
      --set "$s1" --set "$s2" --set "numerics.t_end=${T_END:-8.0}" --out "runs/k3d-$label" 2>&1 | tail -n 8 \
      | tee "$OUT/run-$label.log"
  echo "$label wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
  for f in runs/k3d-$label/cases/*.nc; do cp "$f" "$OUT/$label-$(basename "$f")"; done
done
ls -la "$OUT"
