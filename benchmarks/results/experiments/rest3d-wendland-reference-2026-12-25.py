"""(Experiment record, 2026-12-25, seventeenth session.)  Where the 3D wall force's +0.35 % at rest with
density_term_estimate = 'wendland' comes from: the box of rest3d-density-term-estimate-2026-12-25.py (0.2 m x 0.2 m,
0.1 m deep, l0 = 0.0125, dt = 1.25e-3 s, NumPy, at rest for T_END s) with the Wendland reference rho_W,ref set to the
lattice's sum times FACTOR instead of the relaxed arrangement's (FACTOR 1.00347, operators.relaxed_wendland_ratio):
the centroid's error at 1 / 1.5 / 2 s and the vertical wall force's over 0.5 s to the end.
usage (repository root): python rest3d-wendland-reference-2026-12-25.py OUT.json SEED T_END FACTOR"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402
from solver.operators import wendland_lattice_sum  # noqa: E402

out, seed, t_end, factor = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
Simulation._wendland_reference = lambda self: wendland_lattice_sum(self.cfg.numerics.re_density_term, self.dim) * factor
cfg = config_from_dict({"tank": {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5},
                        "excitation": {"amplitude": 0.0},
                        "numerics": {"dimension": 3, "spacing": 0.0125, "dt": 1.25e-3, "t_end": t_end, "seed": seed,
                                     "density_term_estimate": "wendland"}})
sim = Simulation(cfg, make_backend("numpy", quiet=True))
depth = sim.scene.fill_depth
bottom = sim.scene.z_fill - depth
marks, centroid = [1.0, 1.5, 2.0], {}


def sample(s, _series):
    for m in marks:
        if m not in centroid and s.t >= m - 1e-9:
            centroid[m] = float(np.asarray(s.pos)[:, -1].mean() - bottom) / (depth / 2) - 1


a = run(sim, on_sample=sample).arrays()
weight = 1000.0 * 9.81 * sim.scene.liquid_volume()
row = {"seed": seed, "factor": factor, "t_end": t_end, "centroid_error": {f"{k:g}": v for k, v in centroid.items()},
       "wall_force_error": float(-a["force"][a["time"] > 0.5, 2].mean() / weight - 1)}
print(json.dumps(row))
json.dump(row, open(out, "w"), indent=1)
