"""(Experiment record, 2026-12-25, sixteenth session.)  Why the 3D wall force at rest reads +0.35 % with the
Wendland density term: the box of test_3d_liquid_at_rest_keeps_its_volume (l0 = 0.0125, 1 s, seed 12345, NumPy),
defaults and density_term_estimate = 'wendland'; at 1 s, over the particles farther than 4 l0 from the side walls,
per layer of l0 from the bottom: n* / n_ref, rho_W / rho_W,ref and the mean pressure.  Prints the table; JSON to
argv[1] if given.  usage (repository root): python rest3d-wendland-layers-2026-12-25.py [OUT.json]"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402
from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402
from solver.operators import relaxed_wendland_ratio, wendland_lattice_sum  # noqa: E402
out = {}
for est in ("number_density", "wendland"):
    cfg = config_from_dict({"tank": {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5},
                            "excitation": {"amplitude": 0.0},
                            "numerics": {"dimension": 3, "spacing": 0.0125, "dt": 1.25e-3, "t_end": 1.0,
                                         "density_term_estimate": est}})
    sim = Simulation(cfg, make_backend("numpy", quiet=True))
    run(sim)
    be = sim.backend
    nb = be.neighbours(sim.pos)
    n = np.asarray(be.number_density(nb))[:sim.nf] / sim.n_reference_fluid
    ref = wendland_lattice_sum(2.1, 3) * relaxed_wendland_ratio("tian_wan", 2.1, 2.1, 3)
    rho = np.asarray(be.wendland_density(nb, 2.1 * sim.l0)) / ref
    z = np.asarray(sim.pos)[:, 2] - (sim.scene.z_fill - sim.scene.fill_depth)
    x, y = np.asarray(sim.pos)[:, 0], np.asarray(sim.pos)[:, 1]
    inner = (np.abs(x) < 0.1 - 4 * 0.0125) & (np.abs(y) < 0.1 - 4 * 0.0125)
    bins = np.arange(0, 0.105, 0.0125)
    k = np.digitize(z, bins) - 1
    rows = []
    for b in range(len(bins) - 1):
        m = inner & (k == b)
        if m.sum():
            rows.append((b, int(m.sum()), float(n[m].mean()), float(rho[m].mean()), float(np.asarray(sim.pressure)[:sim.nf][m].mean())))
    out[est] = rows
    print(est)
    for r in rows:
        print("  layer %d  %4d  n*/n_ref %.4f  rho_W/ref %.4f  P %.1f" % r)
if len(sys.argv) > 1:
    json.dump({"experiment": "rest3d-wendland-layers", "columns": ["layer", "particles", "n_over_n_ref",
               "rho_w_over_ref", "pressure_pa"], "rows": out}, open(sys.argv[1], "w"), indent=1)
