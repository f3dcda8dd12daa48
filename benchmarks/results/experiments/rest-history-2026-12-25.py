"""(Experiment record, 2026-12-25, fourteenth session.)  How the liquid at rest settles, sample by sample: the box of
test_3d_liquid_at_rest_keeps_its_volume (0.2 m x 0.2 m, 0.1 m deep, half full; in 2D its 0.2 m x 0.1 m section),
dt = 0.1 l0, NumPy, the defaults or NUMERICS; the centroid's height error (relative to depth / 2) and the vertical
wall force's error (relative to rho g V) every output sample (5 ms), to tell a settling from a drift, and both at
several spacings.  The 3D box at rest reads -0.15 % at l0 = 0.0125 and -0.33 % at 0.00625 after 1.5 s
(rest3d-fluid-reference-2026-12-25.py).
BOX_HEIGHT [m] (default 0.2): the box's height, half full.
usage (repository root): [BOX_HEIGHT=...] python rest-history-2026-12-25.py OUT.json DIM L0 SEED T_END [NUMERICS_JSON]"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from solver import Simulation, config_from_dict, make_backend  # noqa: E402
from solver.driver import EverySample, Run  # noqa: E402

out, dim, l0, seed, t_end = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
extra = json.loads(sys.argv[6]) if len(sys.argv) > 6 else {}
tank = {"shape": "box", "length": 0.2, "width": 0.2, "height": float(os.environ.get("BOX_HEIGHT", 0.2)), "fill": 0.5}
cfg = config_from_dict({"tank": tank, "excitation": {"amplitude": 0.0},
                        "numerics": {"dimension": dim, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed,
                                     **extra},
                        "output": {"interval": 0.005}})
sim = Simulation(cfg, make_backend("numpy", quiet=True))
depth = sim.scene.fill_depth
z_bottom = sim.scene.z_fill - depth
times, centroid = [], []


def sample(s, _series):
    times.append(float(s.t))
    centroid.append(float(np.asarray(s.pos[:s.nf, dim - 1]).mean() - z_bottom) / (depth / 2) - 1)


series = Run(sim).add(sample, EverySample()).advance(t_end)
a = series.arrays()
weight = 1000.0 * sim.g * sim.scene.liquid_volume()
fz_err = (-a["force"][:, 2] / weight - 1).tolist()    # (fx, fy, fz) in 2D too
force_times = a["time"].tolist()
row = dict(dimension=dim, spacing=l0, box_height=tank["height"], seed=seed, t_end=t_end, numerics=extra, n_fluid=sim.nf, steps=sim.steps,
           time_s=times, centroid_error=centroid, force_time_s=force_times, wall_force_error=fz_err)
json.dump({"experiment": "rest-history", "rows": [row]}, open(out, "w"))
for t in (0.5, 1.0, 1.5, 3.0, 5.0, 8.0):
    if t <= t_end + 1e-9:
        i = int(np.argmin(np.abs(np.array(times) - t)))
        late = (np.array(force_times) > t - 0.1) & (np.array(force_times) <= t + 1e-9)
        print(f"dim {dim} l0 {l0} t {t:.1f} s: centroid {100 * centroid[i]:+.3f} %, "
              f"wall force (0.1-s mean) {100 * np.mean(np.array(fz_err)[late]):+.3f} %", flush=True)
