#!/usr/bin/env bash
# The one build-check-benchmark script for the GPU machine: compile, CuPy backend tests, benchmarks/gpu.py.
#   SWEEPMPS_COMMIT=$(git rev-parse HEAD) bash scripts/gpu_check.sh
# Environment: OUT (results folder, default /tmp/sweepmps-gpu), TEST_CAP / BENCH_CAP (seconds per part),
# TESTS (pytest selection, default tests/test_gpu_backend.py), BENCH_ARGS (extra arguments of benchmarks/gpu.py),
# SKIP_TESTS=1 / SKIP_BENCH=1.  Writes OUT/env.log (card, versions, compile), OUT/tests.log, OUT/bench.log and
# OUT/gpu-<card>.json.
set -u
cd "$(dirname "$0")/.."
OUT=${OUT:-/tmp/sweepmps-gpu}
mkdir -p "$OUT"
export PYTHONUNBUFFERED=1 PYTHONDONTWRITEBYTECODE=1
TEST_CAP=${TEST_CAP:-200}
BENCH_CAP=${BENCH_CAP:-240}
PY=${PYTHON:-python}
{
  date -u
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm,clocks.max.sm,temperature.gpu,utilization.gpu --format=csv
  $PY -c "import sys, cupy, numpy, scipy; print(sys.version.split()[0], 'cupy', cupy.__version__, 'numpy', numpy.__version__, 'scipy', scipy.__version__, 'cuda runtime', cupy.cuda.runtime.runtimeGetVersion())"
  grep -m1 "model name" /proc/cpuinfo; nproc
} 2>&1 | tee "$OUT/env.log"
rc=0
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  # first: compile every configuration once (fails fast with the NVRTC log)
  timeout 180 $PY - <<'PY' 2>&1 | tee -a "$OUT/env.log"
import time, traceback
from solver.cuda.backend_cupy import get_module
for cfg in [(3, 1, "double", "double"), (2, 1, "double", "double"), (2, 0, "double", "double"),
            (3, 0, "double", "double"), (3, 1, "float", "double"), (3, 1, "float", "float"),
            (2, 1, "float", "double"), (2, 1, "float", "float")]:
    t = time.perf_counter()
    try:
        get_module(*cfg)
        print("compiled", cfg, f"{time.perf_counter() - t:.2f} s")
    except Exception:
        print("COMPILE FAILED", cfg)
        traceback.print_exc()
PY
  set -o pipefail
  timeout "$TEST_CAP" $PY -m pytest -q -m gpu -p no:cacheprovider -rfEs --tb=short --durations=15 -o timeout=0 \
      ${TESTS:-tests/test_gpu_backend.py} 2>&1 | tee "$OUT/tests.log"
  rc=$?
  set +o pipefail
  echo "tests rc=$rc"
fi
if [ "${SKIP_BENCH:-0}" != 1 ]; then
  timeout "$BENCH_CAP" $PY -m benchmarks.gpu --out "$OUT" ${BENCH_ARGS:-} 2>&1 | tee "$OUT/bench.log"
  echo "bench rc=${PIPESTATUS[0]}"
fi
exit $rc
