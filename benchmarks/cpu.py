"""Time per step of the reference cases on the NumPy backend, with a per-phase breakdown.

Runs the 2D reference tank (half-full cylinder, l0 = 0.01, dt = 5e-4 s,
sway at 1.2 Hz) past its start-up and times a window of steps at the sloshing
state; the 3D reference for a few steps.  Prints a table and writes
benchmarks/results/cpu-<host>.json.  Run: ``python benchmarks/cpu.py [--no-3d]``.
Single-threaded BLAS is what CI has; set OMP_NUM_THREADS=1 to match.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import platform
import pstats
import socket
import subprocess
import time
from pathlib import Path

from solver import Simulation, config_from_dict, make_backend

PHASES = {"neighbours": ("neighbours", "_rebuild"), "density_surface": ("number_density", "f_vector_norm",
                                                                        "fluid_wall_contact"),
          "ppe_assembly": ("divergence", "ppe_matrix"), "cg": ("pcg",),
          "gradient_update": ("pressure_gradient", "_hard_wall", "collision", "viscous_acceleration")}


def measure(dim: int, warm_s: float, steps: int) -> dict:
    cfg = config_from_dict({"excitation": {"amplitude": 0.015, "frequency": 1.2},
                            "numerics": {"dimension": dim, "spacing": 0.01, "dt": 5e-4, "t_end": 100.0,
                                         "settle_time": 0.0 if dim == 3 else 0.1}})
    t0 = time.perf_counter()
    sim = Simulation(cfg, make_backend("numpy"))
    setup = time.perf_counter() - t0
    if warm_s > 0:
        sim.run(t_end=warm_s)
    iters0, t_start = [], sim.t
    t0 = time.perf_counter()
    for _ in range(steps):
        r = sim.step()
        iters0.append(r["cg_iterations"])
    wall = time.perf_counter() - t0
    # the breakdown from a shorter profiled window (the profiler itself slows the step down)
    prof = cProfile.Profile()
    n_prof = max(1, steps // 5)
    prof.enable()
    for _ in range(n_prof):
        sim.step()
    prof.disable()
    st = pstats.Stats(prof)
    total = 1e3 * sum(v[3] for k, v in st.stats.items() if k[2] == "step") / n_prof
    phase = {name: 1e3 * sum(v[3] for k, v in st.stats.items() if k[2] in funcs) / n_prof
             for name, funcs in PHASES.items()}
    phase["profiled_total"] = total
    return {"case": f"{dim}D horizontal cylinder, f = 1.2 Hz", "dimension": dim, "spacing": 0.01,
            "n_fluid": sim.nf, "n_particles": sim.nf + sim.nw + sim.nd, "setup_s": setup,
            "from_t": t_start, "steps": steps, "ms_per_step": 1e3 * wall / steps,
            "cg_iterations": sum(iters0) / len(iters0), "phase_ms_profiled": phase}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-3d", action="store_true")
    ap.add_argument("--steps", type=int, default=1000)
    args = ap.parse_args()
    rows = [measure(2, 2.0, args.steps)]
    if not args.no_3d:
        rows.append(measure(3, 0.0, 5))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"{'case':38s} {'particles':>9s} {'ms/step':>8s} {'CG it':>6s}  phases (ms/step, profiled)")
    for r in rows:
        ph = " ".join(f"{k}={v:.2f}" for k, v in r["phase_ms_profiled"].items())
        print(f"{r['case']:38s} {r['n_particles']:9d} {r['ms_per_step']:8.2f} {r['cg_iterations']:6.1f}  {ph}")
    out = {"host": socket.gethostname(), "cpu": platform.processor() or platform.machine(), "commit": commit,
           "date": time.strftime("%Y-%m-%d"), "rows": rows}
    path = Path(__file__).parent / "results" / "cpu.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
