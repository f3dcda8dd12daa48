"""(Experiment record, 2026-12-25, sixteenth session.)  The box of tests/test_physics.py's
test_3d_liquid_at_rest_keeps_its_volume (0.2 m x 0.2 m, 0.1 m deep, 3D, l0 = 0.0125, dt = 1.25e-3 s, NumPy) at rest
for T_END s with NUMERICS: the centroid's error (relative to depth / 2) at 1 / 1.5 / 2 s and the vertical wall force's
(relative to rho g V) over 0.5 s to the end; for the bounds of the density term's Wendland estimate's test.
WENDLAND_REFERENCE_FACTOR (seventeenth session): rho_W,ref set to the lattice's Wendland sum times this factor in place
of the relaxed arrangement's (1.00347, operators.relaxed_wendland_ratio); the row then records it as "factor".
usage (repository root): python rest3d-density-term-estimate-2026-12-25.py OUT.json SEED T_END [NUMERICS_JSON]"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402
from solver.operators import wendland_lattice_sum  # noqa: E402

out, seed, t_end = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
extra = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
factor = os.environ.get("WENDLAND_REFERENCE_FACTOR")
if factor is not None:
    Simulation._wendland_reference = lambda self: (wendland_lattice_sum(self.cfg.numerics.re_density_term, self.dim)
                                                   * float(factor))
cfg = config_from_dict({"tank": {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5},
                        "excitation": {"amplitude": 0.0},
                        "numerics": {"dimension": 3, "spacing": 0.0125, "dt": 1.25e-3, "t_end": t_end, "seed": seed,
                                     **extra}})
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
row = {"seed": seed, "numerics": extra, **({"factor": float(factor)} if factor is not None else {}), "t_end": t_end, "centroid_error": {f"{k:g}": v for k, v in centroid.items()},
       "wall_force_error": float(-a["force"][a["time"] > 0.5, 2].mean() / weight - 1)}
print(json.dumps(row))
json.dump(row, open(out, "w"), indent=1)
