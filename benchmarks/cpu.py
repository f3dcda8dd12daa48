"""Time per step of the reference cases on the NumPy backend, with a per-phase breakdown.

Runs the 2D reference tank (half-full cylinder, l0 = 0.01, sway at 1.2 Hz) to
t = 2 s (the sloshing state) and times several windows of steps there: the
table gives the median and the best window (the machine's noise, other
processes included, only ever adds time).  Each model runs at its own step
(the current defaults at theirs, dt = 0.1 l0 = 1e-3 s; the old models at the
paper's 5e-4 s, with the walls at rest and a fixed step, as they ran), so
the rows give the cost per step and per simulated second.  The 3D reference
case is timed for a few steps from rest.  Each backend operator is wrapped
with a wall-clock timer (about 1 us per call, ten calls a step), which gives
the phases; "step rest" is what simulation.py does between them.  With ``--models both|all`` the
models' windows take turns (one window of each, then the next), and each row gives its ratio to the
defaults' adjacent window: the machine's slow spells then fall on every model alike.

Writes benchmarks/results/cpu.json (``--models wendland``: cpu-wendland.json).  Run:
``OMP_NUM_THREADS=1 python -m benchmarks.cpu [--no-3d] [--steps N] [--windows K] [--models ...]``
(single-threaded BLAS is what CI has).
"""

from __future__ import annotations

import argparse
import json
import platform
import socket
import statistics
import time
from pathlib import Path

from solver import Simulation, config_from_dict, make_backend, run

ROOT = Path(__file__).resolve().parent.parent

PHASES = {"neighbours": ("neighbour_list", "pairs"), "density_surface": ("number_density", "f_vector_norm", "fluid_wall_contact",
                                                                     "wendland_density"),
          "ppe_assembly": ("divergence", "laplacian_second_moment", "ppe_matrix"), "cg": ("pcg",),
          "gradient_viscosity_collisions": ("pressure_gradient", "viscous_acceleration", "collision")}


def _time_backend(backend) -> dict:
    """Wrap the backend's operators with timers; returns the dict of accumulated seconds per method."""
    spent = {}
    for names in PHASES.values():
        for name in names:
            f = getattr(backend, name)
            spent[name] = 0.0

            def timed(*a, _f=f, _name=name, **kw):
                t0 = time.perf_counter()
                out = _f(*a, **kw)
                spent[_name] += time.perf_counter() - t0
                return out

            setattr(backend, name, timed)
    return spent


# --models both / all: other models, for the cost of the current defaults on one machine: (numerics, output)
# overrides; a model without "dt" runs at the defaults' step
MODELS = {
    "new": ({}, {}),
    # the current defaults with eq. 5's lattice coefficient in every fluid row (the default until 2026-12-21)
    "lattice": ({"laplacian_normalisation": "lattice"}, {}),
    # the current defaults without the surface blend (the default until 2026-12-21, fifth session)
    "no_blend": ({"surface_blend": 0.0}, {}),
    # the density term read from a Wendland sum (an option since 2026-12-25, sixteenth session)
    "wendland": ({"density_term_estimate": "wendland"}, {}),
    # the defaults before the accuracy work, as they ran: the paper's step, fixed, the walls at rest in eq. 7
    "old": ({"gradient_model": "min_pressure", "shifting": "none", "surface_pressure": "zero",
             "surface_blend": 0.0, "laplacian_normalisation": "lattice", "wall_layout": "lattice",
             "wall_rows": "plain", "density_relaxation_time": 0.0, "divergence_wall_velocity": "rest",
             "divergence_positions": "predicted", "dt": 5e-4, "adaptive_dt": False}, {"wall_force": "pair_reaction"}),
}


class Timed:
    """One model's case advanced to its sloshing state, its backend's operators wrapped with timers; each
    :meth:`window` times ``steps`` steps from where the last one stopped."""

    def __init__(self, dim: int, warm_s: float, models: str = "new"):
        numerics, output = MODELS[models]
        cfg = config_from_dict({"excitation": {"amplitude": 0.015, "frequency": 1.2},
                                "numerics": {"dimension": dim, "spacing": 0.01, "t_end": 100.0,
                                             "settle_time": 0.0 if dim == 3 else 0.1, **numerics},
                                "output": dict(output)})
        self.dim, self.models = dim, models
        t0 = time.perf_counter()
        self.backend = make_backend("numpy")
        self.sim = Simulation(cfg, self.backend)
        self.setup = time.perf_counter() - t0
        if warm_s > 0:
            run(self.sim, t_end=warm_s)
        self.t_start = self.sim.t
        self.spent = _time_backend(self.backend)
        self.per_window, self.per_window_dt, self.iters, self.phase_windows = [], [], [], []

    def window(self, steps: int) -> float:
        for k in self.spent:
            self.spent[k] = 0.0
        t0, sim_t0 = time.perf_counter(), self.sim.t
        for _ in range(steps):
            self.iters.append(self.sim.step()["cg_iterations"])
        ms = 1e3 * (time.perf_counter() - t0) / steps
        self.per_window.append(ms)
        self.per_window_dt.append((self.sim.t - sim_t0) / steps)   # the mean step taken (adaptive: at most dt)
        ph = {name: 1e3 * sum(self.spent[m] for m in methods) / steps for name, methods in PHASES.items()}
        ph["step_rest"] = ms - sum(ph.values())
        self.phase_windows.append(ph)
        return ms

    def row(self, steps: int) -> dict:
        sim, pw = self.sim, self.per_window
        best = min(range(len(pw)), key=lambda k: pw[k])
        return {"case": f"{self.dim}D horizontal cylinder, f = 1.2 Hz", "dimension": self.dim, "spacing": 0.01,
                "n_fluid": sim.nf, "n_particles": sim.nf + sim.nw + sim.nd, "setup_s": self.setup,
                "from_t": self.t_start, "steps_per_window": steps, "windows": len(pw),
                "ms_per_step_windows": pw, "ms_per_step_median": statistics.median(pw),
                "ms_per_step_best": pw[best], "dt_s": statistics.fmean(self.per_window_dt),
                "wall_s_per_simulated_s_median": statistics.median(a * 1e-3 / b for a, b in zip(pw, self.per_window_dt)),
                "cg_iterations": sum(self.iters) / len(self.iters),
                "neighbour_rebuilds": self.backend.n_builds, "phase_ms_best_window": self.phase_windows[best]}


def measure(dim: int, warm_s: float, steps: int, windows: int, models: str = "new") -> dict:
    """One model's windows back to back (the 3D row; a 2D model alone)."""
    t = Timed(dim, warm_s, models)
    for _ in range(windows):
        t.window(steps)
    return t.row(steps)


def measure_interleaved(names, steps: int, windows: int) -> list:
    """The 2D models' windows in turn (window k of every model, then window k + 1), so that the machine's
    slow spells fall on all of them alike; each row also gets its ratio to the defaults' window next to
    it (the median over the windows), per step and per simulated second (the models' steps may differ): on a
    shared machine the paired ratio is steadier than the times."""
    timed = [Timed(2, 2.0, name) for name in names]
    for _ in range(windows):
        for t in timed:
            t.window(steps)
    rows = []
    ref = timed[0].per_window
    for t in timed:
        row = t.row(steps)
        if t.models != "new":
            row["models"] = t.models
        row["ratio_to_defaults_median"] = statistics.median(a / b for a, b in zip(t.per_window, ref))
        row["ratio_per_simulated_s_median"] = statistics.median(
            (a / da) / (b / db) for a, da, b, db in zip(t.per_window, t.per_window_dt, ref, timed[0].per_window_dt))
        rows.append(row)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-3d", action="store_true")
    ap.add_argument("--steps", type=int, default=1000, help="steps per 2D window")
    ap.add_argument("--windows", type=int, default=5, help="2D windows timed")
    ap.add_argument("--models", choices=("new", "both", "all", "wendland"), default="new",
                    help="both: also the defaults before the accuracy work; all: and the defaults with eq. 5's "
                    "lattice coefficient (until 2026-12-21) and without the surface blend (until 2026-12-21, fifth "
                    "session); wendland: the defaults and density_term_estimate = 'wendland' (written to cpu-wendland.json); "
                    "in the same process")
    args = ap.parse_args()
    names = {"new": ["new"], "both": ["new", "old"], "all": ["new", "lattice", "no_blend", "old"],
             "wendland": ["new", "wendland"]}[args.models]
    rows = measure_interleaved(names, args.steps, args.windows)
    if not args.no_3d:
        rows.append(measure(3, 0.0, 3, 1))
    from benchmarks.convergence import source_commit
    commit = source_commit()   # "+modified" where the code differs from the commit
    print(f"{'case':36s} {'particles':>9s} {'dt [s]':>8s} {'median':>8s} {'best':>8s} {'ratio':>6s} "
          f"{'s/sim s':>8s} {'ratio':>6s} {'CG it':>6s}  phases of the best window (ms/step)")
    for r in rows:
        ph = " ".join(f"{k}={v:.3f}" for k, v in r["phase_ms_best_window"].items())
        label = r["case"] + (f" ({r['models']} models)" if r.get("models") else "")
        ratio = f"{r['ratio_to_defaults_median']:6.3f}" if "ratio_to_defaults_median" in r else f"{'-':>6s}"
        ratio_s = f"{r['ratio_per_simulated_s_median']:6.3f}" if "ratio_per_simulated_s_median" in r else f"{'-':>6s}"
        print(f"{label:36s} {r['n_particles']:9d} {r['dt_s']:8.2g} {r['ms_per_step_median']:8.2f} "
              f"{r['ms_per_step_best']:8.2f} {ratio} {r['wall_s_per_simulated_s_median']:8.2f} {ratio_s} "
              f"{r['cg_iterations']:6.1f}  {ph}")
    out = {"host": socket.gethostname(), "cpu": platform.processor() or platform.machine(), "commit": commit,
           "date": time.strftime("%Y-%m-%d"), "rows": rows}
    path = Path(__file__).parent / "results" / ("cpu-wendland.json" if args.models == "wendland" else "cpu.json")
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
