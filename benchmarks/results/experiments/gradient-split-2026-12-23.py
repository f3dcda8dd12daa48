"""Where the 3D liquid's weight is carried by the default gradient (corrected_min_pressure, eps = 0.5): the
liquid's vertical pressure force  V sum_i <grad P>_i  split into the corrected difference part's fluid-fluid
pairs, its fluid-boundary pairs (wall and dummy neighbours) and the repulsion part, G(eps) - G(0), beside the
wall-pressure force (surface integral) and the weight.  usage: gradsplit.py MODE CASE SPACING [SEED];
MODE def | opt (the near-surface filter, K = 0.05); CASE rest3d | yaw.  Prints one JSON row (shares of rho g V)."""
import sys, json, os, tempfile, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
mode, case, sp = sys.argv[1], sys.argv[2], float(sys.argv[3])
seed = int(sys.argv[4]) if len(sys.argv) > 4 else 12345
from solver import Simulation, make_backend, run
from solver.config import config_from_dict
G = 9.81
OPT = {"velocity_filter": 0.05, "velocity_filter_scope": "near_surface"} if mode == "opt" else {}
t_from = 0.5 if case == "rest3d" else 1.0
acc = {"ff": [], "fb": [], "rep": [], "t": []}


def patch(sim):
    be = sim.backend
    orig = be.pressure_gradient

    def pg(nb, pc, pdc, model, eps):
        g, ws = orig(nb, pc, pdc, model, eps)
        if sim.t >= t_from and sim.steps % 20 == 0:
            g0, _ = orig(nb, pc, pdc, model, 0.0)
            nf, d, n0 = be.nf, be.dim, be.s.n0["gradient"]
            eb = be._weighted_directions(nb.fb, "gradient", 2)
            p_b = np.concatenate([pc[nf:], pdc])
            s_b = p_b.take(nb.fb.j) - pc.take(nb.fb.i)
            gb = np.stack([np.bincount(nb.fb.i, s_b * eb[k], minlength=nf) for k in range(d)], axis=1)
            gb = (d / n0) * np.einsum("nkl,nl->nk", be.correction_matrix(nb), gb)
            vol = sim.mass / sim.rho
            wgt = sim.liquid_mass * G
            acc["fb"].append(float(vol * gb[:, -1].sum() / wgt)); acc["ff"].append(float(vol * (g0 - gb)[:, -1].sum() / wgt))
            acc["rep"].append(float(vol * (g - g0)[:, -1].sum() / wgt)); acc["t"].append(sim.t)
        return g, ws
    be.pressure_gradient = pg


if case == "rest3d":
    box = {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5}
    table = {"tank": box, "excitation": {"amplitude": 0.0}, "numerics": {"dimension": 3, "spacing": sp, "dt": 0.05 * sp, "t_end": 1.0, "seed": seed, **OPT},
             "output": {"interval": 0.005}}
else:
    w, t_end, aa = 5.0, 3.0, 0.1
    f = os.path.join(tempfile.mkdtemp(), "yaw.csv")
    with open(f, "w") as fh:
        for t in np.arange(0, t_end + 0.5, 0.05):
            fh.write(f"{round(t, 3)},0,0,0,0,0,{w * t}\n")
    table = {"tank": {"shape": "box", "length": 2 * aa, "width": 2 * aa, "height": 0.2, "fill": 0.5},
             "excitation": {"motion": "file", "motion_file": f},
             "numerics": {"dimension": 3, "spacing": sp, "dt": 0.05 * sp, "t_end": t_end, "seed": seed, **OPT},
             "output": {"interval": 0.01}}
sim = Simulation(config_from_dict(table), make_backend("numpy", quiet=True))
patch(sim)
a = run(sim).arrays()
late = a["time"] > t_from
wgt = sim.liquid_mass * G
row = {"mode": mode, "case": case, "spacing": sp, "seed": seed,
       "wall_force_over_weight": float(-a["force"][late, 2].mean() / wgt), "momentum_force_over_weight": float(-a["force_momentum"][late, 2].mean() / wgt),
       "ff_share": float(np.mean(acc["ff"])), "fb_share": float(np.mean(acc["fb"])), "repulsion_share": float(np.mean(acc["rep"])), "samples": len(acc["t"])}
row["sum_of_parts"] = row["ff_share"] + row["fb_share"] + row["repulsion_share"]
print(json.dumps(row))
