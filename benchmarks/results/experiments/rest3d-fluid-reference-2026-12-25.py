"""(Experiment record, 2026-12-25, eleventh session.)  The 3D box at rest of test_3d_liquid_at_rest_keeps_its_volume
(0.2 m x 0.2 m, 0.1 m deep, l0 = 0.0125, dt = 0.1 l0, NumPy) with or without the prototype
fluid-reference-boundary-2026-12-25.py (PATCHES): the centroid, the vertical wall force (after 0.5 s), the mean
height of the bottom row above the bottom and the mean distance of the side rows from the side walls, in l0 (0.5 on
the lattice), and n*/n_ref of the fluid rows by distance from the nearest wall, at the end.
usage (repository root): [PATCHES=...] [L0=...] python rest3d-fluid-reference-2026-12-25.py OUT.json SEED[,SEED...] [T_END] [NUMERICS_JSON]"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402

from reference_case import load_patches  # noqa: E402

load_patches(os.environ.get("PATCHES", ""))
from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402

out = sys.argv[1]
seeds = [int(s) for s in sys.argv[2].split(",")]
t_end = float(sys.argv[3]) if len(sys.argv) > 3 else 1.5
extra = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
rows = json.load(open(out))["rows"] if os.path.exists(out) else []
L, W = 0.2, 0.2
l0 = float(os.environ.get("L0", 0.0125))           # (fourteenth session) L0 [m], default 0.0125
for seed in seeds:
    cfg = config_from_dict({"tank": {"shape": "box", "length": L, "width": W, "height": 0.2, "fill": 0.5},
                            "excitation": {"amplitude": 0.0},
                            "numerics": {"dimension": 3, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed, **extra}})
    sim = Simulation(cfg, make_backend("numpy", quiet=True))
    a = run(sim).arrays()
    depth = sim.scene.fill_depth
    pos = np.asarray(sim.pos[:sim.nf])
    z0 = sim.scene.z_fill - depth                     # the bottom
    centroid = float(pos[:, -1].mean() - z0) / (depth / 2) - 1
    weight = 1000.0 * sim.g * sim.scene.liquid_volume()
    fz = float(a["force"][a["time"] > 0.5, 2].mean())
    dz = pos[:, -1] - z0
    bottom_row = float(dz[dz < l0].mean() / l0)
    half = np.array([W / 2, L / 2])
    side = half - np.abs(pos[:, :2])                  # distance from the x and y side walls
    dside = side.min(axis=1)
    side_rows = float(dside[(dside < l0) & (dz > 2 * l0) & (dz < depth - 2 * l0)].mean() / l0)
    be = sim.backend
    nb = be.pairs(sim.nbrs.update(sim.pos), sim.pos)
    n_star = np.asarray(be.number_density(nb))[:sim.nf] / sim.n_reference_fluid
    dwall = np.minimum(dz, dside)
    inner = dz < depth - 3 * l0                       # away from the free surface
    bands = {f"{k}-{k + 1} l0": float(n_star[inner & (dwall >= k * l0) & (dwall < (k + 1) * l0)].mean()) for k in range(4)}
    bands["interior"] = float(n_star[inner & (dwall >= 4 * l0)].mean())
    rows.append(dict(patches=os.environ.get("PATCHES", ""), numerics=extra, seed=seed, t_end=t_end, spacing=l0,
                     centroid_error=centroid, wall_force_error=-fz / weight - 1, bottom_row_l0=bottom_row,
                     side_rows_l0=side_rows, n_over_nref_by_wall_distance=bands))
    print(json.dumps(rows[-1]), flush=True)
    json.dump({"experiment": "rest3d-fluid-reference", "rows": rows}, open(out, "w"), indent=1)
