#!/usr/bin/env bash
# One device call of a job on the GPU machine: RANKS MPI ranks of `sweepmps run JOB --backend cupy` (ranks share
# the visible GPUs, node-local rank % GPUs) for at most RUN_CAP seconds, then everything needed to go on packed
# into $OUT, so that the next call can resume where this one stopped.
#   RANKS=3 RUN_CAP=520 bash scripts/gpu_sweep.sh
#   bash scripts/gpu_sweep.sh unpack FILES_AT .whl/resume          # here: the last call's files, ready to carry
#   RESUME=.whl/resume/runs/gpu-sweep RANKS=2 RUN_CAP=520 bash scripts/gpu_sweep.sh   # there, carry [".whl"]
# Environment: JOB (default jobs/kobayashi.toml), SETS (extra --set arguments, e.g.
# "--set output.checkpoint_interval=0.5"), RUN_DIR (default runs/gpu-sweep), RESUME (a folder carried in that
# holds an earlier call's job.json, cases/ and checkpoints/), LAUNCH=mpi|procs (procs: one serial process per
# frequency of FREQS, each in its own folder RUN_DIR-f<frequency>, for a machine whose MPI does not start).
# Comes back in $OUT (at most 8 files): env.log, sweep.log (every rank's lines and a checkpoint monitor),
# results.tgz (RUN_DIR*: job.json, case files, sweep.nc, analysis; no checkpoints) and up to 5 checkpoints ckpt-<case_id>.h5.
# Wheels missing on the device (h5netcdf) travel in .whl/ (see scripts/gpu_run.sh).
set -u
cd "$(dirname "$0")/.."
if [ "${1:-}" = unpack ]; then   # here, after a call: bash scripts/gpu_sweep.sh unpack FILES_AT DEST (e.g. .whl/resume)
  src=${2:?files_at of the call}; dest=${3:?destination folder}
  mkdir -p "$dest" && tar xzf "$src/results.tgz" -C "$dest" || exit 1
  for f in "$src"/ckpt-*.h5; do
    [ -f "$f" ] || continue
    name=$(basename "$f"); name=${name#ckpt-}; name=${name//-eq-/=}
    d="$dest/${RUN_DIR:-runs/gpu-sweep}"   # the MPI launch's one folder (RUN_DIR as in the call)
    mkdir -p "$d/checkpoints" && cp "$f" "$d/checkpoints/$name"
  done
  find "$dest" -type f | sort; exit 0
fi
OUT=${OUT:-/tmp/sweepmps-gpu}
mkdir -p "$OUT"
T0=$SECONDS
JOB=${JOB:-jobs/kobayashi.toml}
RUN_DIR=${RUN_DIR:-runs/gpu-sweep}
RUN_CAP=${RUN_CAP:-500}
SETS=${SETS:---set output.checkpoint_interval=0.5}
BACKEND=${BACKEND:-cupy}
source scripts/gpu_env.sh
export PYTHONDONTWRITEBYTECODE=1
NGPU=$(nvidia-smi -L 2>/dev/null | wc -l)
RANKS=${RANKS:-$NGPU}
{
  date -u; echo "commit $SWEEPMPS_COMMIT ranks $RANKS gpus $NGPU job $JOB sets $SETS"
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv
  python -c "import sys, cupy, numpy; print(sys.version.split()[0], 'cupy', cupy.__version__, 'numpy', numpy.__version__, 'cuda runtime', cupy.cuda.runtime.runtimeGetVersion())"
  mpirun --version 2>&1 | head -1
} 2>&1 | tee "$OUT/env.log"
if [ -n "${RESUME:-}" ] && [ -d "$RESUME" ]; then
  mkdir -p "$RUN_DIR" && cp -r "$RESUME"/. "$RUN_DIR"/
  echo "resumed from $RESUME: $(ls "$RUN_DIR"/cases 2>/dev/null | wc -l) case files, $(ls "$RUN_DIR"/checkpoints 2>/dev/null | wc -l) checkpoints" | tee -a "$OUT/env.log"
fi
# compile the kernels once before the ranks start (they would otherwise all compile at once)
[ "$BACKEND" != cupy ] || python -c "from solver.cuda.backend_cupy import get_module; get_module(3, 1, 'double', 'double')" 2>&1 | tail -3 | tee -a "$OUT/env.log"
monitor() {   # every 60 s: simulated time of each checkpoint, GPU utilisation
  while sleep 60; do
    python - "$RUN_DIR" <<'PY'
import glob, sys, time
import h5py
rows = []
for f in sorted(glob.glob(sys.argv[1] + "*/checkpoints/*.h5")):
    try:
        with h5py.File(f, "r") as h:
            rows.append(f"{f.rsplit('/', 1)[-1][:-3]} t={float(h['state'].attrs['t']):.2f}s wall={float(h.attrs['wall_time']):.0f}s")
    except Exception:
        pass
print(time.strftime("%H:%M:%S"), "monitor:", "; ".join(rows) or "no checkpoint yet", flush=True)
PY
    nvidia-smi --query-gpu=utilization.gpu,memory.used --format=csv,noheader | sed 's/^/monitor: gpu /'
  done
}
monitor >> "$OUT/sweep.log" 2>&1 &
MON=$!
left=$(( RUN_CAP - SECONDS + T0 ))
if [ "${LAUNCH:-mpi}" = mpi ]; then
  timeout "$left" ${MPIRUN:-mpirun --allow-run-as-root --oversubscribe} -np "$RANKS" \
      python -m sweepmps.cli run "$JOB" --backend "$BACKEND" $SETS --out "$RUN_DIR" >> "$OUT/sweep.log" 2>&1
  echo "mpirun rc=$? after $((SECONDS - T0)) s" | tee -a "$OUT/sweep.log"
else
  for f in ${FREQS:?LAUNCH=procs needs FREQS, one frequency per process}; do
    timeout "$left" env SWEEPMPS_MPI=0 python -m sweepmps.cli run "$JOB" --backend "$BACKEND" $SETS \
        --set "excitation.frequency=[$f]" --out "$RUN_DIR-f$f" >> "$OUT/sweep.log" 2>&1 &
  done
  wait
  echo "procs done after $((SECONDS - T0)) s" | tee -a "$OUT/sweep.log"
fi
kill $MON 2>/dev/null
ls -la "$RUN_DIR"* "$RUN_DIR"*/cases "$RUN_DIR"*/checkpoints 2>&1 | tee -a "$OUT/sweep.log"
tar czf "$OUT/results.tgz" --exclude=checkpoints --exclude=snapshots "$RUN_DIR"*
n=0
for f in "$RUN_DIR"*/checkpoints/*.h5; do   # '=' of the case id is not allowed in $OUT: written as '-eq-'
  [ -f "$f" ] || continue
  [ "$n" -lt 5 ] || break
  name=$(basename "$f"); cp "$f" "$OUT/ckpt-${name//=/-eq-}" && n=$((n + 1))
done
ls -la "$OUT"
