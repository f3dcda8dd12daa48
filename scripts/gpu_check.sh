#!/usr/bin/env bash
# The one build-check-benchmark script for the GPU machine: CuPy backend tests, then benchmarks/gpu.py.
#   SWEEPMPS_COMMIT=$(git rev-parse HEAD) bash scripts/gpu_check.sh
# Environment: OUT (results folder, default /tmp/sweepmps-gpu), TEST_CAP / BENCH_CAP (seconds per part),
# BENCH_ARGS (extra arguments of benchmarks/gpu.py), SKIP_TESTS=1 / SKIP_BENCH=1.
set -u
cd "$(dirname "$0")/.."
OUT=${OUT:-/tmp/sweepmps-gpu}
mkdir -p "$OUT"
export PYTHONUNBUFFERED=1 PYTHONDONTWRITEBYTECODE=1
TEST_CAP=${TEST_CAP:-170}
BENCH_CAP=${BENCH_CAP:-200}
PY=${PYTHON:-python}
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv 2>&1 | tee "$OUT/gpu.txt"
$PY -c "import cupy, numpy, scipy; print('cupy', cupy.__version__, 'numpy', numpy.__version__, 'scipy', scipy.__version__)" 2>&1 | tee -a "$OUT/gpu.txt"
rc=0
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  # first: compile every configuration once (fails fast with the NVRTC log)
  timeout 120 $PY - <<'PY' 2>&1 | tee "$OUT/compile.log"
import time, cupy as cp
from solver.cuda.backend_cupy import get_module
for cfg in [(3, 1, "double", "double"), (2, 1, "double", "double"), (2, 0, "double", "double"),
            (3, 0, "double", "double"), (3, 1, "float", "double"), (3, 1, "float", "float")]:
    t = time.perf_counter(); get_module(*cfg); print("compiled", cfg, f"{time.perf_counter() - t:.2f} s")
PY
  set -o pipefail
  timeout "$TEST_CAP" $PY -m pytest -q -m gpu -p no:cacheprovider -rfEs --tb=short -o timeout=0 \
      tests/test_gpu_backend.py 2>&1 | tee "$OUT/tests.log"
  rc=$?
  set +o pipefail
  echo "tests rc=$rc"
fi
if [ "${SKIP_BENCH:-0}" != 1 ]; then
  timeout "$BENCH_CAP" $PY benchmarks/gpu.py --out "$OUT" ${BENCH_ARGS:-} 2>&1 | tee "$OUT/bench.log"
  echo "bench rc=${PIPESTATUS[0]}"
fi
exit $rc
