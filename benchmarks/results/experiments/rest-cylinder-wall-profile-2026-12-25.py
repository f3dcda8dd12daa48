"""(Experiment record, 2026-12-25, twelfth session.)  The liquid beside the cylinder's curved wall at rest, 2D
against 3D: why f1 of the 3D cylinder's section hardly converges (+1.15 -> +1.07 % at l0 = 0.01 -> 0.0075) while
the 2D section's and the 3D box's do.  The half-full cylinder D = 0.47 m (3D: L = TANK_LENGTH m, default 0.1, the
slab |x| < L/2 - 4 l0 only, away from the caps), settled for T_END s from the lattice (NumPy, dt = 0.1 l0).  At the
end: the fluid's number per radial bin of 0.25 l0 from the wall (R - r), below z_fill - 3 l0, over the number
the bin's area (2D) or volume (3D) holds at 1 / l0^D; the displacement thickness (the missing liquid over 0-k l0
from the wall, in l0: +delta moves the wall in by delta, and f1 up by about delta / 2R by linear theory); n*/n_ref
in 1-l0 bands; the mean R - r of the outer layer.
usage (repository root): python rest-cylinder-wall-profile-2026-12-25.py OUT.json DIM L0 [SEED] [T_END] [NUMERICS_JSON]"""
import json
import math
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402

out, dim, l0 = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
seed = int(sys.argv[4]) if len(sys.argv) > 4 else 12345
t_end = float(sys.argv[5]) if len(sys.argv) > 5 else 1.5
extra = json.loads(sys.argv[6]) if len(sys.argv) > 6 else {}
L = float(os.environ.get("TANK_LENGTH", 0.1))
R = 0.235
cfg = config_from_dict({"tank": {"shape": "horizontal_cylinder", "diameter": 2 * R, "length": L if dim == 3 else 0.94, "fill": 0.5},
                        "excitation": {"amplitude": 0.0},
                        "numerics": {"dimension": dim, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed, **extra}})


def profile(pos, n_ratio=None):
    yz = pos[:, -2:]
    r = np.hypot(yz[:, 0], yz[:, 1])
    keep = yz[:, 1] < -3 * l0                          # below z_fill - 3 l0 (z_fill = 0 at half fill)
    if dim == 3:
        keep &= np.abs(pos[:, 0]) < 0.5 * L - 4 * l0
        slab = L - 8 * l0
    depth = (R - r[keep]) / l0
    edges = np.arange(0, 4.01, 0.25)
    counts, _ = np.histogram(depth, edges)
    expect = []
    for a, b in zip(edges[:-1], edges[1:]):
        r1, r0 = R - a * l0, R - b * l0
        # area of the annulus r0 < r < r1 below z = -3 l0: integrate the circle's segment below a chord
        seg = lambda rr: rr * rr * math.acos(min(3 * l0 / rr, 1.0)) - 3 * l0 * math.sqrt(max(rr * rr - 9 * l0 * l0, 0.0))
        area = seg(r1) - seg(r0)
        expect.append(area * (slab if dim == 3 else 1.0) / l0 ** dim)
    per_l0 = np.array(expect) * 4                      # the number one l0 of depth holds (about)
    missing = np.cumsum(np.array(expect) - counts)
    res = {"fill_by_quarter_l0": [round(float(c / e), 4) for c, e in zip(counts, expect)],
           "displacement_thickness_l0": {f"0-{k} l0": float(missing[4 * k - 1] / per_l0[4 * k - 1]) for k in (1, 2, 3, 4)},
           "outer_layer_depth_l0": float(depth[depth < 1.0].mean())}
    if n_ratio is not None:
        nr = n_ratio[keep]
        res["n_over_nref_by_depth"] = {f"{k}-{k + 1} l0": float(nr[(depth >= k) & (depth < k + 1)].mean()) for k in range(4)}
    return res


sim = Simulation(cfg, make_backend("numpy", quiet=True))
start = profile(np.asarray(sim.pos[:sim.nf]))
run(sim)
be = sim.backend
nb = be.pairs(sim.nbrs.update(sim.pos), sim.pos)
n_ratio = np.asarray(be.number_density(nb))[:sim.nf] / sim.n_reference_fluid
row = dict(dimension=dim, spacing=l0, tank_length=L if dim == 3 else None, seed=seed, t_end=t_end, numerics=extra,
           n_fluid=sim.nf, start=start, end=profile(np.asarray(sim.pos[:sim.nf]), n_ratio))
rows = json.load(open(out))["rows"] if os.path.exists(out) else []
rows.append(row)
print(json.dumps(row), flush=True)
json.dump({"experiment": "rest-cylinder-wall-profile", "rows": rows}, open(out, "w"), indent=1)
