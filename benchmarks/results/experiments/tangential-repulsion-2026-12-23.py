"""The gradient's repulsion made tangential near the free surface (an experiment): in the rows with
n* < f_vector_density_limit n_ref, the repulsion's part eps (P_i - P^_i) C_i <grad 1>_i, taken as
G(eps) - G(0), loses its component along the surface normal F/|F| (the one shifting and the surface value use).
usage: tanrep.py VARIANT CASE [ARGS]; VARIANT def | tan; CASE rest3d SPACING | yaw SPACING | forced SEED |
rest2d cyl|box | decay SEED.  Prints one JSON row."""
import sys, json, math, os, tempfile, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
variant, case = sys.argv[1], sys.argv[2]
arg = sys.argv[3] if len(sys.argv) > 3 else None
from solver import Simulation, make_backend, run
from solver.config import config_from_dict
G = 9.81
stats = {"near": [], "normal_share": []}


def patch(sim):
    be = sim.backend
    orig = be.pressure_gradient
    lim = sim.cfg.numerics.f_vector_density_limit

    def pg(nb, pc, pdc, model, eps):
        g, ws = orig(nb, pc, pdc, model, eps)
        if variant != "tan" or eps == 0:
            return g, ws
        g0, _ = orig(nb, pc, pdc, model, 0.0)
        rep = g - g0
        nstar = be.number_density(nb)[:sim.nf]
        near = nstar < lim * sim.n_reference_fluid
        f = be.shifting_vectors(nb)[1]
        nrm = f / np.maximum(np.sqrt((f * f).sum(1)), 1e-300)[:, None]
        rn = (rep * nrm).sum(1)
        rep_t = rep - rn[:, None] * nrm
        if len(stats["near"]) < 100000 and sim.steps % 50 == 0:
            stats["near"].append(float(near.mean()))
            stats["normal_share"].append(float(np.sum(rn[near] ** 2) / max(np.sum((rep[near] ** 2)), 1e-300)))
        return np.where(near[:, None], g0 + rep_t, g), ws
    be.pressure_gradient = pg


def make(table):
    sim = Simulation(config_from_dict(table), make_backend("numpy", quiet=True))
    patch(sim)
    return sim


row = {"variant": variant, "case": case, "arg": arg}
t0 = __import__("time").perf_counter()
if case == "rest3d":
    sp = float(arg)
    box = {"shape": "box", "length": 0.2, "width": 0.2, "height": 0.2, "fill": 0.5}
    sim = make({"tank": box, "excitation": {"amplitude": 0.0}, "numerics": {"dimension": 3, "spacing": sp, "dt": 0.05 * sp, "t_end": 1.0},
                "output": {"interval": 0.005}})
    a = run(sim).arrays()
    depth = sim.scene.fill_depth
    row["centroid_error"] = (float(np.asarray(sim.pos)[:, -1].mean()) - (sim.scene.z_fill - depth)) / (depth / 2) - 1
    row["wall_force_error"] = float(-a["force"][a["time"] > 0.5, 2].mean() / (1000.0 * G * sim.scene.liquid_volume()) - 1)
elif case == "yaw":
    sp = float(arg)
    w, t_end, r1, h0, aa = 5.0, 3.0, 0.08, 0.1, 0.1
    f = os.path.join(tempfile.mkdtemp(), "yaw.csv")
    with open(f, "w") as fh:
        for t in np.arange(0, t_end + 0.5, 0.05):
            fh.write(f"{round(t, 3)},0,0,0,0,0,{w * t}\n")
    sim = make({"tank": {"shape": "box", "length": 2 * aa, "width": 2 * aa, "height": 0.2, "fill": 0.5},
                "excitation": {"motion": "file", "motion_file": f},
                "numerics": {"dimension": 3, "spacing": sp, "dt": 0.05 * sp, "t_end": t_end},
                "output": {"interval": 0.01, "probes": [[0.0, 0.0, 0.0], [0.0, r1, 0.0], [r1, 0.0, 0.0]]}})
    s = run(sim).arrays()
    p = s["probe_pressure"][s["time"] > 1.0].mean(axis=0)
    rise = 1000.0 * w * w * r1 * r1 / 2
    z_c = h0 - w * w * (2 * aa * aa / 3) / (2 * G)
    probe_z = sim.particles.positions[np.asarray(sim.probe_index)[0]][:, -1].mean()
    row.update(level_error=float(p[0] / (1000.0 * G * (z_c - probe_z)) - 1), rise_y=float((p[1] - p[0]) / rise - 1), rise_x=float((p[2] - p[0]) / rise - 1))
else:
    os.environ["SWEEPMPS_BENCH_NUMERICS"] = json.dumps({"seed": int(arg)} if case in ("forced", "decay") else {})
    from benchmarks import convergence as c
    import solver
    real = solver.Simulation

    class Patched(real):
        def __init__(self, *a_, **k_):
            super().__init__(*a_, **k_)
            patch(self)
    solver.Simulation = Patched
    if case == "forced":
        r = c.forced_reference(0.01, int(arg), False, 10.0)
        row.update({k: r[k] for k in ("peak_force_n", "noise_rms_n", "error")})
    elif case == "rest2d":
        r = c.rest_long(c.CYL if arg == "cyl" else c.BOX, False)
        ps = r["rms_speed_over_sqrt_gh_per_second"]
        row.update(rest_5_10=float(np.sqrt(np.mean(np.square(ps[5:])))), per_second=ps, error=r["error"])
    elif case == "decay":
        r = c.decay(0.01, int(arg), 0.5, False, 8.0, dt=5e-4)
        row.update(f1_error=r["f1_error"], damping_ratio=r["damping_ratio"], error=r["error"])
    solver.Simulation = real
row["wall_s"] = __import__("time").perf_counter() - t0
row["near_share_mean"] = float(np.mean(stats["near"])) if stats["near"] else None
row["repulsion_normal_share_near"] = float(np.mean(stats["normal_share"])) if stats["normal_share"] else None
print(json.dumps(row, default=float))
