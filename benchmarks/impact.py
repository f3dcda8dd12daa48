"""A water column driven into a wall: the impulse the wall takes, against pressure-impulse theory.

Why: the force noise of the forced reference case is made at its impacts (docs/accuracy.md), so this checks the
method where the noise is made, against an exact answer.  A rectangular column (width L = a, height H = 2a,
a = 0.05715 m: the ``dam_break`` scene's) moving at U into a vertical wall is stopped there in an instant; in an
incompressible liquid the wall then takes the pressure impulse of Cooker & Peregrine (1995),

    I = sum_n 2 rho U tanh(k_n L) / (H k_n^3),  k_n = (2n - 1) pi / (2 H)   [N s per metre of width]

(P = 0 on the top and the back face, no flow through the bottom, the wall's normal velocity U removed), whatever
the resolution.  The column lives under a gravity of 1e-3 m/s^2, so that it keeps its shape and the impact is the
only load.  After the settling (numerics.settle_time) every fluid particle is given u = -U along y, and either

* ``flat``: the column's face stands against the wall, as settled: the impulse comes in the first step;
* ``arrival``: the column is first moved 2 l0 away, so that its face is a free surface (Dirichlet rows) until it
  reaches the wall, as a wave's front does in the forced case.

The impulse is read from the wall force (numerics' ``output.wall_force``) and from the liquid's momentum, over
the impact: from t = 0 to 2.5 ms after the face's nominal arrival (gap / U), short against the column's own time
sqrt(a / g) but long against the steps the impact takes.  NumPy backend.

  python -m benchmarks.impact            # l0 = 0.005, 0.0025 and 0.00125, seven model sets: ~12 min on 2 cores
  python -m benchmarks.impact --quick    # l0 = 0.005 and 0.0025 only: ~1 min

Writes benchmarks/results/impact.json (or impact-quick.json) and prints the markdown table of docs/accuracy.md.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from sweepmps.cli import one_blas_thread

os.environ.update(one_blas_thread(os.environ))   # before NumPy loads: the pool's runs share the cores
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
COLUMN = 0.05715            # a [m]: the column is a wide and 2a high
GRAVITY = 1.0e-3            # [m/s^2]: low enough that the column keeps its shape over the impact
SPEED = 1.0                 # U [m/s]
DENSITY = 1000.0
GAPS = {"flat": 0.0, "arrival": 2.0}      # the face's distance from the wall at t = 0 [l0]
WINDOW = 2.5e-3             # [s] after the nominal arrival
SPACINGS = (0.005, 0.0025, 0.00125)
# (numerics overrides, dt / l0 [s/m])
MODELS = {"defaults": ({}, 0.1),
          "halved step": ({}, 0.05),
          "no surface blend": ({"surface_blend": 0.0}, 0.1),
          "blend towards P_s": ({"surface_blend_target": "surface"}, 0.1),
          "repulsion eps = 0.2": ({"gradient_repulsion": 0.2}, 0.1),
          "divergence at r^n": ({"divergence_positions": "current"}, 0.1),
          "divergence at r^n, no blend": ({"divergence_positions": "current", "surface_blend": 0.0}, 0.1)}


def pressure_impulse(speed: float, height: float, length: float, density: float = DENSITY, terms: int = 4000) -> float:
    """Cooker & Peregrine's impulse on the wall of a rectangle length x height stopped at speed [N s per m of width]."""
    n = np.arange(1, terms + 1)
    k = (2 * n - 1) * np.pi / (2 * height)
    return float(np.sum(2 * density * speed * np.tanh(k * length) / (height * k ** 3)))


def impact(model: str, gap: str, spacing: float) -> dict:
    """One run: the wall's and the momentum's impulse over the impact, and the force of every step."""
    from solver import Simulation, config_from_dict, make_backend
    overrides, step = MODELS[model]
    cfg = config_from_dict({
        "tank": {"shape": "dam_break", "length": 0.4, "height": 0.2, "column_width": COLUMN,
                 "column_height": 2 * COLUMN},
        "fluid": {"gravity": GRAVITY},
        "excitation": {"amplitude": 0.0},
        "numerics": {"dimension": 2, "spacing": spacing, "dt": step * spacing, "t_end": 1.0, **overrides}})
    t0 = time.perf_counter()
    sim = Simulation(cfg, make_backend("numpy"))
    sim.settle()
    y = sim.dim - 2
    sim.pos[:, y] += GAPS[gap] * spacing
    sim.vel[:, y] = -SPEED
    momentum0 = sim.mass * float(sim.vel[:, y].sum())
    arrival = GAPS[gap] * spacing / SPEED
    t, force = [], []
    while sim.t < arrival + WINDOW - 1e-12:
        r = sim.step()
        t.append(sim.t)
        force.append(float(r["force"][y]))
    dt = np.diff(np.r_[0.0, t])
    width = sim.scene.force_scale            # 2D: forces are per this width [m]
    theory = pressure_impulse(SPEED, 2 * COLUMN, COLUMN) * width
    wall = -float(np.sum(np.array(force) * dt))            # on the wall, along the motion (-y)
    momentum = sim.mass * float(sim.vel[:, y].sum()) - momentum0
    return {"model": model, "numerics": overrides, "gap": gap, "gap_l0": GAPS[gap], "spacing": spacing,
            "dt": cfg.numerics.dt, "fluid_particles": int(sim.nf), "width_m": width, "theory_n_s": theory,
            "wall_impulse_n_s": wall, "momentum_impulse_n_s": momentum,
            "wall_error": wall / theory - 1.0, "momentum_error": momentum / theory - 1.0,
            "steps": len(t), "series_t": t, "series_force_n": force, "wall_s": time.perf_counter() - t0}


def _one(task):
    return impact(*task)


def table(rows) -> str:
    spacings = sorted({r["spacing"] for r in rows}, reverse=True)
    head = " | ".join(f"l0 = {s:g}" for s in spacings)
    lines = [f"| model | impact | {head} |", "| --- | --- | " + " | ".join("---" for _ in spacings) + " |"]
    for model in MODELS:
        for gap in GAPS:
            cells = []
            for s in spacings:
                r = next((r for r in rows if r["model"] == model and r["gap"] == gap and r["spacing"] == s), None)
                cells.append("-" if r is None else
                             f"{100 * r['wall_error']:+.1f} / {100 * r['momentum_error']:+.1f} %")
            if any(c != "-" for c in cells):
                lines.append(f"| {model} | {gap} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    from benchmarks.convergence import run_tasks, spacing_ladder_args
    args, spacings, commit = spacing_ladder_args(__doc__.splitlines()[0], SPACINGS, argv)
    tasks = sorted(((m, g, s) for m in MODELS for g in GAPS for s in spacings), key=lambda t: t[2])  # finest first
    rows = run_tasks(tasks, args.jobs, _one)     # each row printed as it comes
    rows.sort(key=lambda r: (list(MODELS).index(r["model"]), list(GAPS).index(r["gap"]), -r["spacing"]))
    text = ("Error of the impulse on the wall against pressure-impulse theory "
            f"({rows[0]['theory_n_s']:.4f} N s on the {rows[0]['width_m']:g} m width), wall force / momentum:\n\n"
            + table(rows))
    out = ROOT / "benchmarks" / "results" / ("impact-quick.json" if args.quick else "impact.json")
    out.write_text(json.dumps({"benchmark": "impact", "commit": commit, "date": time.strftime("%Y-%m-%d"),
                               "speed_m_s": SPEED, "gravity_m_s2": GRAVITY, "window_s": WINDOW,
                               "rows": rows, "table": text}, indent=1))
    print(text + f"\n\nwrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
