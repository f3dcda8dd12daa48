#!/usr/bin/env bash
# (Experiment record, 2026-12-25, thirteenth session, fourth call.)  What a 3D reference-tank decay at l0 = 0.005 costs,
# to plan it over several device calls with decay-3d-resumable-2026-12-25.py: the set-up time, the ms a step after
# CHUNK s of stepping, and the size of the resume file (not brought back).  The defaults, seed 12345.
set -u
source scripts/gpu_env.sh
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | tee -a "$OUT/env.log"
echo "commit $SWEEPMPS_COMMIT $(date -u +%FT%T)" | tee -a "$OUT/env.log"
T=$SECONDS
timeout "${CAP:-240}" python benchmarks/results/experiments/decay-3d-resumable-2026-12-25.py cupy /tmp/d3-0.005.json 0.005 12345 8 "${CHUNK:-120}" 2>&1 | tee -a "$OUT/env.log"
nvidia-smi --query-gpu=memory.used --format=csv,noheader | tee -a "$OUT/env.log"
ls -la /tmp/d3-0.005.json* 2>&1 | tee -a "$OUT/env.log"
echo "call wall $((SECONDS - T)) s" | tee -a "$OUT/env.log"
