#!/usr/bin/env bash
# (Experiment record, 2026-12-25, thirteenth session; for the next session's device calls.)  The 3D reference tank's
# free decay at l0 = 0.005 (seed 12345, 8 s, 16,000 steps, about 1,350 s of stepping on an H100 at 84.4 ms a step)
# over three or four calls, with decay-3d-resumable-2026-12-25.py and SLIM_STATE=1 (about 38 MB of state).
# Each call: put the previous call's part-* files (from the reply's files_at) into .whl/d3state/ (none on the first
# call), and call with carry [".whl"] (the working tree plus the state stays under 64 MiB).  The new state comes
# back split into 15-MiB parts ($OUT/part-NN, at most 16 MiB a file); the row (d3-0.005.json) when t_end is reached.
# NUMERICS: numerics fields over the defaults (JSON, default none); CHUNK: seconds of stepping (default 480);
# BACKEND / L0 / T_END (defaults cupy / 0.005 / 8) for a dry run on a CPU.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
T=$SECONDS
S=/tmp/d3-0.005.json
if ls .whl/d3state/part-* >/dev/null 2>&1; then
  cat .whl/d3state/part-* > "$S.resume.pkl"
  ls -la "$S.resume.pkl" | tee -a "$OUT/env.log"
fi
export F1_LINEAR=1.1973113948314467 ZETA_BOUNDARY_LAYERS=0.0008748472402784765 SLIM_STATE=1
timeout "${CAP:-560}" python benchmarks/results/experiments/decay-3d-resumable-2026-12-25.py "${BACKEND:-cupy}" "$S" "${L0:-0.005}" 12345 "${T_END:-8}" \
  "${CHUNK:-480}" "${NUMERICS:-{\}}" 2>&1 | tee -a "$OUT/env.log"
if [ -f "$S.resume.pkl" ]; then split -b 15M -d "$S.resume.pkl" "$OUT/part-"; fi
[ -f "$S" ] && cp "$S" "$OUT/"
ls -la "$OUT" | tee -a "$OUT/env.log"
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
