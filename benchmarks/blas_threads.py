"""Time per step of the NumPy backend with OpenBLAS' threads against one thread, alone and beside other runs.

The NumPy backend's PPE solve (conjugate gradients, solver/operators.py) takes four dot products of
the system's length per iteration, hundreds of iterations a step.  OpenBLAS splits a dot product over
its threads above about 10,000 entries (2D from l0 = 0.0025, 3D at every reference spacing); each split
costs a wake-up of the other threads, and where another process holds the core a thread waits for,
the dot product waits a scheduler slice.  The case: the 2D reference tank (half-full cylinder, sway at
1.2 Hz) at l0 = 0.0025 (14,478 PPE rows), no settling, ``--steps`` steps from rest after
``--warm`` steps; each configuration runs ``--procs`` copies of the case at once (``--procs 1``: alone;
the machine's core count: one run per core, as MPI ranks or ``nohup`` runs share a node) in separate
processes, with OPENBLAS_NUM_THREADS / OMP_NUM_THREADS / MKL_NUM_THREADS unset (OpenBLAS' default:
one thread per core) or set to 1.

Writes benchmarks/results/blas-threads.json.  Run on an otherwise idle machine:
``python -m benchmarks.blas_threads [--spacing 0.0025] [--steps 100] [--warm 20]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

from sweepmps.cli import BLAS_THREAD_VARIABLES as THREAD_VARS

ROOT = Path(__file__).resolve().parent.parent


def child(spacing: float, steps: int, warm: int) -> None:
    """One timed case: prints a JSON line with ms per step, CG iterations and the PPE's size."""
    from solver import Simulation, config_from_dict, make_backend

    cfg = config_from_dict({"excitation": {"amplitude": 0.015, "frequency": 1.2},
                            "numerics": {"dimension": 2, "spacing": spacing, "dt": 0.1 * spacing, "t_end": 100.0,
                                         "settle_time": 0.0}})
    sim = Simulation(cfg, make_backend("numpy"))
    for _ in range(warm):
        sim.step()
    iters, t0 = [], time.perf_counter()
    for _ in range(steps):
        iters.append(sim.step()["cg_iterations"])
    ms = 1e3 * (time.perf_counter() - t0) / steps
    print(json.dumps({"ms_per_step": ms, "cg_iterations": statistics.fmean(iters),
                      "ppe_rows": int(sim.nf + sim.nw)}), flush=True)


def configuration(threads: str | None, procs: int, spacing: float, steps: int, warm: int) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARS}
    if threads is not None:
        env.update({k: threads for k in THREAD_VARS})
    cmd = [sys.executable, "-m", "benchmarks.blas_threads", "--child", "--spacing", str(spacing),
           "--steps", str(steps), "--warm", str(warm)]
    ps = [subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, text=True) for _ in range(procs)]
    outs = [json.loads(p.communicate()[0].strip().splitlines()[-1]) for p in ps]
    if any(p.returncode for p in ps):
        sys.exit("a timed case failed")
    ms = [o["ms_per_step"] for o in outs]
    return {"blas_threads": threads or "default", "processes": procs, "ms_per_step_each": ms,
            "ms_per_step_mean": statistics.fmean(ms), "cg_iterations": outs[0]["cg_iterations"],
            "ppe_rows": outs[0]["ppe_rows"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spacing", type=float, default=0.0025)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--warm", type=int, default=20)
    ap.add_argument("--procs", type=int, default=os.cpu_count() or 2, help="copies at once in the shared rows")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        return child(a.spacing, a.steps, a.warm)
    rows = []
    for procs in (1, a.procs):
        for threads in (None, "1"):
            r = configuration(threads, procs, a.spacing, a.steps, a.warm)
            print(f"{r['processes']} process(es), BLAS threads {r['blas_threads']:>7s}: "
                  f"{r['ms_per_step_mean']:8.1f} ms per step ({r['ppe_rows']} PPE rows, "
                  f"{r['cg_iterations']:.0f} CG iterations)", flush=True)
            rows.append(r)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()
    out = ROOT / "benchmarks" / "results" / "blas-threads.json"
    out.write_text(json.dumps({"what": __doc__.split("\n\n")[0], "host": socket.gethostname(),
                               "cpu_count": os.cpu_count(), "python": platform.python_version(),
                               "commit": commit, "date": time.strftime("%Y-%m-%d"), "spacing": a.spacing,
                               "steps": a.steps, "warm_steps": a.warm, "rows": rows}, indent=1))
    print("wrote", out)


if __name__ == "__main__":
    main()
