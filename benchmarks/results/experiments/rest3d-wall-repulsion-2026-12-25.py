"""(Experiment record, 2026-12-25, tenth session.)  The 3D box at rest of tests/test_physics.py::
test_3d_liquid_at_rest_keeps_its_volume (0.2 m x 0.2 m, 0.1 m deep, l0 = 0.0125, dt = 0.1 l0) for T_END s, with
numerics.wall_repulsion 'full' (the default) or 'normal': the centroid's height over half the depth, the
vertical wall force against the weight (after 0.5 s) and the rms speed over sqrt(g h) in the last second.
usage (repository root): python rest3d-wall-repulsion-2026-12-25.py OUT.json WALL_REPULSION SEED[,SEED...] [T_END]"""
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402

out, mode = sys.argv[1], sys.argv[2]
seeds = [int(s) for s in sys.argv[3].split(",")]
t_end = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
rows = []
for seed in seeds:
    cfg = config_from_dict({"tank": {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5},
                            "excitation": {"amplitude": 0.0},
                            "numerics": {"dimension": 3, "spacing": 0.0125, "dt": 1.25e-3, "t_end": t_end, "seed": seed,
                                         "wall_repulsion": mode}})
    sim = Simulation(cfg, make_backend("numpy"))
    t0 = time.perf_counter()
    a = run(sim).arrays()
    depth = sim.scene.fill_depth
    centroid = float(np.asarray(sim.pos)[:, -1].mean()) - (sim.scene.z_fill - depth)
    weight = 1000.0 * sim.g * sim.scene.liquid_volume()
    fz = float(a["force"][a["time"] > 0.5, 2].mean())
    last = a["time"] > t_end - 1.0
    rms = math.sqrt(2 * a["kinetic_energy"][last].mean() / sim.liquid_mass) / math.sqrt(sim.g * depth)
    rows.append(dict(wall_repulsion=mode, seed=seed, t_end=t_end, centroid_error=centroid / (depth / 2) - 1,
                     wall_force_error=-fz / weight - 1, rms_speed_last_second=rms, wall_s=time.perf_counter() - t0))
    print(rows[-1], flush=True)
    json.dump({"experiment": "rest3d-wall-repulsion", "date": time.strftime("%Y-%m-%d"), "rows": rows}, open(out, "w"), indent=1)
