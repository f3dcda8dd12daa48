"""(Experiment record, 2026-12-24, second session; rest3d-2026-12-23.py with the step per spacing K.)
The 3D box at rest (0.2 x 0.2 m, half of 0.2 m deep, 1 s): wall force and centroid, the defaults (MODE def) against
the near-surface filter (MODE opt).  usage: rest3d-spacing-2026-12-24.py MODE SEED SPACING K; writes /tmp/exp/rest3d-*.json
(the rows: rest3d-spacing-2026-12-24.json)."""
import sys, json, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
from solver import Simulation, make_backend, run
from solver.config import config_from_dict
G = 9.81
mode, seed, spacing, K = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
OPT = {"velocity_filter": 0.05, "velocity_filter_scope": "near_surface"} if mode == "opt" else {}
box = {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5}
cfg = config_from_dict({"tank": box, "excitation": {"amplitude": 0.0},
                        "numerics": {"dimension": 3, "spacing": spacing, "dt": K * spacing, "t_end": 1.0, "seed": seed, **OPT},
                        "output": {"interval": 0.005}})
sim = Simulation(cfg, make_backend("numpy")); a = run(sim).arrays()
depth = sim.scene.fill_depth
centroid = float(np.asarray(sim.pos)[:, -1].mean()) - (sim.scene.z_fill - depth)
weight = 1000.0 * G * sim.scene.liquid_volume()
fz = a["force"][a["time"] > 0.5, 2].mean()
row = {"mode": mode, "seed": seed, "spacing": spacing, "dt": K * spacing, "centroid_error": centroid / (depth / 2) - 1, "wall_force_error": -fz / weight - 1}
print(json.dumps(row)); json.dump(row, open(f"/tmp/exp/rest3d-{mode}-{seed}-{spacing}-{K}.json", "w"))
