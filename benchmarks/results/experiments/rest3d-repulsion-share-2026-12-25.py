"""(Experiment record, 2026-12-25, eleventh session.)  Why the 3D box at rest reads 0.3 points less wall-pressure force
with numerics.wall_repulsion = "normal" (rest3d-wall-repulsion-2026-12-25.json): the share of the liquid's weight
that the boundary pairs' repulsion, eps (P_i - P^_i) e_ib (times the corrective matrix), carries, split by the
boundary particle's normal: the bottom, the side walls (a face's normal, one component above 0.99) and the edges
and corners (the signed distance's gradient there, diagonal), in each mode.  The repulsion a
mode applies is the one that moves the liquid (the first pair of columns in full mode, the second in normal mode);
the other pair is what the same state would feel in the other mode.  Any share of the weight the repulsion carries
is a share the wall pressures do not show.  The box of test_3d_liquid_at_rest_keeps_its_volume (0.2 m x 0.2 m,
0.1 m deep, l0 = 0.0125, dt = 0.1 l0), NumPy; means over the steps after T_FROM s.
usage (repository root): python rest3d-repulsion-share-2026-12-25.py OUT.json SEED[,SEED...] [T_END] [T_FROM]"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402
from solver import operators as ops  # noqa: E402

out = sys.argv[1]
seeds = [int(s) for s in sys.argv[2].split(",")]
t_end = float(sys.argv[3]) if len(sys.argv) > 3 else 2.0
t_from = float(sys.argv[4]) if len(sys.argv) > 4 else 0.5
rows = []
for mode in ("full", "normal"):
    for seed in seeds:
        cfg = config_from_dict({"tank": {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5},
                                "excitation": {"amplitude": 0.0},
                                "numerics": {"dimension": 3, "spacing": 0.0125, "dt": 1.25e-3, "t_end": t_end,
                                             "seed": seed, "wall_repulsion": mode}})
        sim = Simulation(cfg, make_backend("numpy", quiet=True))
        be = sim.backend
        grad_op = be.pressure_gradient
        acc = []

        def gradient(nb, p_fw, p_dummy, model="symmetric", repulsion=1.0, wall_repulsion="full"):
            g, wall = grad_op(nb, p_fw, p_dummy, model, repulsion, wall_repulsion)
            if sim.settled and sim.t >= t_from:
                nf, d, n0 = be.nf, be.dim, be.s.n0["gradient"]
                i, j, bi, bj = nb.ff.i, nb.ff.j, nb.fb.i, nb.fb.j
                w, wb = be._w(nb.ff, "gradient"), be._w(nb.fb, "gradient")
                p_b = np.concatenate([p_fw[nf:], p_dummy])
                p_i, p_j, p_bj = p_fw.take(i), p_fw.take(j), p_b.take(bj)
                p_min = ops.neighbourhood_min(np, p_fw[:nf], i, j, w > 0, p_j, p_i, bi, wb > 0, p_bj)
                s_rep = repulsion * (p_fw[:nf] - p_min).take(bi)          # eps (P_i - P^_i) on each boundary pair
                eb = np.stack(be._weighted_directions(nb.fb, "gradient", 2), axis=1)
                n_b = be.s.boundary_normals.take(bj, axis=0)
                face = np.max(np.abs(n_b), axis=1) > 0.99      # a face's particle; else an edge's or a corner's
                bottom = face & (np.abs(n_b[:, -1]) > 0.99)
                c = be.correction_matrix(nb)
                vol = sim.mass / sim.rho
                weight = sim.mass * sim.g * nf
                shares = {}
                for name, full_dir in (("full", eb), ("normal", np.sum(eb * n_b, axis=1)[:, None] * n_b)):
                    for part, sel in (("bottom", bottom), ("side", face & ~bottom), ("edges", ~face)):
                        v = np.stack([np.bincount(bi, s_rep * full_dir[:, k] * sel, minlength=nf) for k in range(d)], axis=1)
                        gz = (d / n0) * np.einsum("nkl,nl->nk", c, v)[:, -1]
                        shares[f"{name}_{part}"] = float(-vol * gz.sum() / weight)   # upward force / weight
                acc.append(shares)
            return g, wall

        be.pressure_gradient = gradient
        a = run(sim).arrays()
        weight = 1000.0 * sim.g * sim.scene.liquid_volume()
        fz = float(a["force"][a["time"] > t_from, 2].mean())
        mean = {k: float(np.mean([s[k] for s in acc])) for k in acc[0]}
        rows.append(dict(wall_repulsion=mode, seed=seed, t_end=t_end, t_from=t_from, steps_averaged=len(acc),
                         wall_force_error=-fz / weight - 1, repulsion_share_of_weight=mean))
        print(mode, seed, "wall force %+.3f %%" % (100 * rows[-1]["wall_force_error"]),
              " ".join("%s %+.3f %%" % (k, 100 * v) for k, v in mean.items()), flush=True)
        json.dump({"experiment": "rest3d-repulsion-share", "rows": rows}, open(out, "w"), indent=1)
