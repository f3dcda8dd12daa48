"""Evidence for the solver's model defaults: each model combination against theory.

For every combination of pressure-gradient model and initial lattice disorder
this runs, on the NumPy backend:

* the 2D half-full cylinder and a 2D box at rest for 1 s: vertical wall force
  against the weight, bottom pressure against rho g h, rms speed at the end;
* free decay of both from a tilted surface: the first natural frequency
  (damped-sine fit of the liquid's centre of mass) against linear theory,
  omega1^2 R/g = 1.3557 and omega^2 = g k tanh(k h).

Prints a table and writes benchmarks/results/validation-<host>.json.
Run: ``python -m benchmarks.validation [--spacing 0.01] [--jobs 2]`` (about
5 minutes per combination at l0 = 0.01 on one core).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import socket
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

from solver import run  # noqa: E402  (the driver; the rest is imported in the worker processes)

G = 9.81
CYL = {"shape": "horizontal_cylinder", "diameter": 0.47, "length": 0.94, "fill": 0.5}
BOX = {"shape": "box", "length": 0.4, "height": 0.4, "fill": 0.5}
F_CYL = math.sqrt(1.3557 * G / 0.235) / (2 * math.pi)
F_BOX = math.sqrt(G * math.pi / 0.4 * math.tanh(math.pi / 0.4 * 0.2)) / (2 * math.pi)

# the PPE source's divergence at r* (the default; named where a combination must keep it), and the walls at rest
# in it (every combination before 2026-12-24)
AT_R_STAR = {"divergence_positions": "predicted"}
REST_WALLS = {"divergence_wall_velocity": "rest", **AT_R_STAR}
OLD = {"gradient_model": "min_pressure", "shifting": "none", "surface_pressure": "zero",
       "surface_blend": 0.0, "laplacian_normalisation": "lattice", "wall_layout": "lattice",
       "wall_rows": "plain", "density_relaxation_time": 0.0, **REST_WALLS}
COMBOS = [   # (label, numerics overrides, output overrides, dt / l0 [s/m])
    ("eq. 4 as written", {**OLD, "gradient_model": "symmetric", "initial_jitter": 0.0, "settle_time": 0.0},
     {"wall_force": "pair_reaction"}, 0.05),
    ("old defaults (min_pressure)", OLD, {"wall_force": "pair_reaction"}, 0.05),
    ("new defaults, eps = 0.2 (until 2026-12-18)", {"gradient_repulsion": 0.2, "laplacian_normalisation": "lattice",
                                                   "surface_blend": 0.0, **REST_WALLS}, {}, 0.05),
    ("new defaults, eq. 5's lattice coefficient (until 2026-12-21)", {"laplacian_normalisation": "lattice",
                                                                     "surface_blend": 0.0, **REST_WALLS}, {}, 0.05),
    ("new defaults without the surface blend (until 2026-12-21)", {"surface_blend": 0.0, **REST_WALLS}, {}, 0.05),
    ("the blend towards P^n (2026-12-21 to 2026-12-24)", REST_WALLS, {}, 0.05),
    ("new defaults (walls moving with the body force, dt = 0.1 l0, since 2026-12-24)", {}, {}, 0.1),
    ("the divergence at r^n (an option; the default for part of 2026-12-24's ninth session)",
     {"divergence_positions": "current"}, {}, 0.1),
]


def _sim(tank, numerics, excitation, output=None):
    from solver import Simulation, config_from_dict, make_backend
    cfg = config_from_dict({"tank": tank, "excitation": {"amplitude": 0.0, **excitation},
                            "numerics": {"dimension": 2, **numerics}, "output": {"interval": 0.005, **(output or {})}})
    return Simulation(cfg, make_backend("numpy", quiet=True))


def rest(tank, numerics, output):
    sim = _sim(tank, {**numerics, "t_end": 1.0}, {}, output)
    t0 = time.perf_counter()
    a = run(sim).arrays()
    late = a["time"] > 0.8
    probe = sim.particles.positions[sim.probe_index[0]]
    p_ref = 1000 * G * (sim.scene.z_fill - probe[:, -1].mean())
    return {"fz_error": float(-a["force"][late, 2].mean() / (sim.liquid_mass * G) - 1),
            "mass_error": float(sim.liquid_mass / (1000 * sim.scene.liquid_volume()) - 1),
            "fz_momentum_error": float(-a["force_momentum"][late, 2].mean() / (sim.liquid_mass * G) - 1),
            "bottom_pressure_error": float(a["probe_pressure"][late, 0].mean() / p_ref - 1),
            "rms_speed_end": float(math.sqrt(2 * a["kinetic_energy"][-1] / sim.liquid_mass)),
            "volume_drift": float(a["volume"][-1] / a["volume"][0] - 1),
            "wall_s": time.perf_counter() - t0}


def decay(tank, numerics, output, f_theory, tilt=0.1):
    sim = _sim(tank, {**numerics, "t_end": 2.5}, {"initial_tilt": tilt}, output)
    ycm = []
    run(sim, on_sample=lambda sim_, s: ycm.append(float(sim.pos[:, 0].mean())))
    t = (np.arange(len(ycm)) + 1) * 0.005
    y = np.array(ycm)

    from benchmarks.convergence import fit_damped_sine
    f1, zeta = fit_damped_sine(t, y, f_theory, zeta_guess=0.1)
    return {"f1": f1, "f1_error": f1 / f_theory - 1, "damping_ratio": zeta}


def one(task):
    kind, (label, combo, output, step_per_spacing), spacing = task
    numerics = {"spacing": spacing, "dt": step_per_spacing * spacing, **combo}
    try:
        if kind == "rest_cylinder":
            out = rest(CYL, numerics, output)
        elif kind == "rest_box":
            out = rest({**BOX, "height": 0.3}, numerics, output)
        elif kind == "decay_cylinder":
            out = decay(CYL, numerics, output, F_CYL, tilt=0.15)
        else:
            out = decay(BOX, numerics, output, F_BOX)
    except Exception as exc:  # an unstable combination is a result too
        out = {"error": f"{type(exc).__name__}: {exc}"}
    return kind, label, spacing, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacing", type=float, nargs="+", default=[0.01])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--combos", type=int, nargs="+", help="indices into COMBOS (default: all)")
    args = ap.parse_args()
    bad = [i for i in args.combos or [] if not 0 <= i < len(COMBOS)]
    if bad:
        ap.error(f"--combos: no combination {', '.join(map(str, bad))}; the indices are 0-{len(COMBOS) - 1}: "
                 + "; ".join(f"{k} {c[0]}" for k, c in enumerate(COMBOS)))
    combos = [COMBOS[i] for i in args.combos] if args.combos else COMBOS
    tasks = [(k, c, s) for s in args.spacing for c in combos
             for k in ("decay_cylinder", "decay_box", "rest_cylinder", "rest_box")]
    rows = {}
    with ProcessPoolExecutor(args.jobs) as pool:
        for kind, label, spacing, out in pool.map(one, tasks):
            rows.setdefault((label, spacing), {})[kind] = out
    from benchmarks.convergence import source_commit
    commit = source_commit()   # "+modified" where the code differs from the commit
    hdr = (f"{'models':28s} {'l0':>6s} | {'f1 cyl':>8s} {'f1 box':>8s} | {'Fz cyl':>7s} {'Fz box':>7s} "
           f"{'Pb cyl':>7s} {'Pb box':>7s} {'v_rms cyl':>9s}")
    print(hdr)
    print("-" * len(hdr))
    fmt = lambda d, k: f"{100 * d[k]:+7.1f}%" if k in d else "   fail "  # noqa: E731
    table = []
    for (label, s), r in rows.items():
        dc, db, rc, rb = (r.get(k, {}) for k in ("decay_cylinder", "decay_box", "rest_cylinder", "rest_box"))
        print(f"{label:28s} {s:6.3f} | {fmt(dc, 'f1_error')} {fmt(db, 'f1_error')} | {fmt(rc, 'fz_error')} "
              f"{fmt(rb, 'fz_error')} {fmt(rc, 'bottom_pressure_error')} {fmt(rb, 'bottom_pressure_error')} "
              f"{rc.get('rms_speed_end', float('nan')):9.4f}")
        table.append({"models": label, "spacing": s, **{k: v for k, v in r.items()}})
    out = {"host": socket.gethostname(), "machine": platform.processor() or platform.machine(), "commit": commit,
           "date": time.strftime("%Y-%m-%d"), "f1_theory_cylinder": F_CYL, "f1_theory_box": F_BOX, "rows": table}
    path = Path(__file__).parent / "results" / "validation-cpu.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
