"""Where the pressure gradient's repulsion carries the liquid's weight at rest (NumPy backend).

At rest the gradient balances the body force, <grad P>_i = rho b.  The default model
(``corrected_min_pressure``, solver.gradients) is the corrected difference part plus the repulsion
eps (P_i - P^_i) C_i <grad 1>_i, eps = ``numerics.gradient_repulsion``.  Whatever share of rho g the
repulsion supplies, the wall pressures do not: the vertical force read from them falls short of the
weight by that share (docs/accuracy.md, "The 3D liquid's volume at rest").

For each case the liquid is left at rest for ``t_end`` (default 1 s; 0 evaluates the initial state with
the exact hydrostatic field on the initial jittered lattice).  The operator is then evaluated on the
particles' own pressures (clamped as the step clamps them) twice, with the configured eps and with 0.
Their difference is the repulsion's part, given as its share of the vertical rho g:
- by row from the free surface (row k: the initial lattice's k-th row below the still surface, by height);
- below row 4 ("interior");
- over the whole liquid, which is the share of the weight it carries (equal particle masses).
Beside it: the vertical force from the wall pressures against rho g V, and the centroid against half the
depth (the liquid's volume).

  python -m benchmarks.repulsion_share            # 2D box l0 = 0.01, 3D box l0 = 0.02 / 0.0125; ~2 min
  python -m benchmarks.repulsion_share --t-end 0  # the initial lattice with the exact hydrostatic field

Writes benchmarks/results/repulsion-share[-t0].json and prints a markdown table (docs/accuracy.md).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from benchmarks.convergence import source_commit

ROOT = Path(__file__).resolve().parent.parent
RHO, G = 1000.0, 9.81
BOX_2D = {"shape": "box", "length": 0.4, "height": 0.3, "fill": 0.5}
BOX_3D = {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5}
CASES = [("box 2D", BOX_2D, 2, 0.01), ("box 3D", BOX_3D, 3, 0.02), ("box 3D", BOX_3D, 3, 0.0125)]
ROWS = 5


def share_by_row(sim, t_end: float) -> dict:
    """The repulsion's share of the vertical rho g at each fluid particle of ``sim`` now, by row and overall."""
    be, n, nf, nw = sim.backend, sim.cfg.numerics, sim.nf, sim.nw
    pos = np.asarray(be.to_host(sim.pos))
    nb = be.pairs(be.neighbour_list(sim.pos), sim.pos)
    if t_end > 0:
        p_fw, p_dummy = np.asarray(be.to_host(sim.pressure)), np.asarray(be.to_host(sim.pressure_dummy))
        if n.clamp_negative_pressure:
            p_fw, p_dummy = np.maximum(p_fw, 0.0), np.maximum(p_dummy, 0.0)
    else:   # the exact hydrostatic field (its constant drops out of every term)
        boundary = sim.particles.positions[nf:]
        p_fw = -RHO * G * np.concatenate([pos[:, -1], boundary[:nw, -1]])
        p_dummy = -RHO * G * boundary[nw:, -1]
    with_eps, _ = be.pressure_gradient(nb, p_fw, p_dummy, n.gradient_model, n.gradient_repulsion)
    without, _ = be.pressure_gradient(nb, p_fw, p_dummy, n.gradient_model, 0.0)
    share = (np.asarray(with_eps)[:, -1] - np.asarray(without)[:, -1]) / (-RHO * G)
    # rows of the initial lattice: the top one sits l0/2 below the still surface z_fill
    row = np.rint((sim.scene.z_fill - pos[:, -1]) / sim.l0 - 0.5).astype(int)
    mean = lambda m: float(share[m].mean()) if m.any() else None   # noqa: E731 -- None: no particle there
    out = {f"row_{k}": mean(row == k) for k in range(ROWS)}
    out.update({f"row_{k}_count": int((row == k).sum()) for k in range(ROWS)})
    out["interior"] = mean(row >= ROWS)
    out["all"] = float(share.mean())
    return out


def one(name, tank, dim, spacing, t_end) -> dict:
    from solver import Simulation, config_from_dict, make_backend, run

    cfg = config_from_dict({"tank": tank, "excitation": {"amplitude": 0.0},
                            "numerics": {"dimension": dim, "spacing": spacing, "dt": 0.05 * spacing,
                                         "t_end": max(t_end, 0.05 * spacing)},
                            "output": {"interval": 0.005}})
    sim = Simulation(cfg, make_backend("numpy", quiet=True))
    t0 = time.perf_counter()
    row = {"case": name, "dimension": dim, "spacing": spacing, "t_end": t_end, "n_fluid": sim.nf,
           "gradient_repulsion": cfg.numerics.gradient_repulsion}
    if t_end > 0:
        a = run(sim).arrays()
        late = a["time"] > 0.5 * t_end
        weight = RHO * G * sim.scene.liquid_volume()
        depth = sim.scene.fill_depth
        centroid = float(np.asarray(sim.backend.to_host(sim.pos))[:, -1].mean()) - (sim.scene.z_fill - depth)
        row.update({"wall_force_error": float(-a["force"][late, -1].mean() / weight - 1),
                    "momentum_force_error": float(-a["force_momentum"][late, -1].mean() / weight - 1),
                    "centroid_error": centroid / (0.5 * depth) - 1})
    row.update(share_by_row(sim, t_end))
    row["wall_s"] = time.perf_counter() - t0
    return row


def table(rows) -> str:
    pct = lambda v: "-" if v is None else f"{100 * v:+.2f} %"   # noqa: E731
    lines = ["| case | l0 [m] | state | " + " | ".join(f"row {k}" for k in range(ROWS))
             + " | interior | whole liquid | wall force | centroid |",
             "| --- | --- | --- | " + " | ".join("---" for _ in range(ROWS)) + " | --- | --- | --- | --- |"]
    for r in rows:
        state = f"after {r['t_end']:g} s at rest" if r["t_end"] > 0 else "initial lattice, exact hydrostatic P"
        lines.append(f"| {r['case']} | {r['spacing']:g} | {state} | "
                     + " | ".join(pct(r[f"row_{k}"]) for k in range(ROWS))
                     + f" | {pct(r['interior'])} | {pct(r['all'])} | {pct(r.get('wall_force_error'))} | "
                     f"{pct(r.get('centroid_error'))} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=1.0, help="seconds at rest before the evaluation (0: the initial "
                    "lattice with the exact hydrostatic field)")
    args = ap.parse_args(argv)
    if args.t_end < 0:
        ap.error("--t-end must be >= 0")
    commit = source_commit()
    rows = []
    for case in CASES:
        rows.append(one(*case, args.t_end))
        print(json.dumps(rows[-1]), flush=True)
    text = table(rows)
    path = ROOT / "benchmarks" / "results" / ("repulsion-share.json" if args.t_end > 0 else "repulsion-share-t0.json")
    path.write_text(json.dumps({"benchmark": "repulsion_share", "commit": commit, "date": time.strftime("%Y-%m-%d"),
                                "t_end": args.t_end, "rows": rows, "table": text}, indent=1))
    print("\n" + text + f"\n\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
