"""(Experiment record, 2026-12-24, eighth session.)  The yawing box of
tests/test_motion.py::test_steady_rotation_about_a_vertical_axis_gives_the_paraboloid (3D, l0 = 0.02, dt = 2e-3 s,
omega = 5 rad/s, 5 s, the mean over 1-5 s) for seeds and numerics overrides, with the test's three probes and
five more: the rise at r1 = 0.08 m along +x, -x, +y, -y and at r = 0.04 m along +y, to see how much of the test's
error is the probes' particle-scale scatter.  usage (from the repository root):
  python yaw-box-options-2026-12-24.py OUT.json SEED[,SEED...] '[{numerics overrides}, ...]' [L0[,L0...]]
(L0: the spacings, default 0.02; dt = 0.1 l0 at each, as the test's 2e-3 s at 0.02)"""
import json, os, sys
from pathlib import Path
from concurrent.futures import ProcessPoolExecutor
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from sweepmps.cli import one_blas_thread
os.environ.update(one_blas_thread(os.environ))
import numpy as np

G, W, T_END, R1, H0, A = 9.81, 5.0, 5.0, 0.08, 0.1, 0.1
PROBES = [[0.0, 0.0, 0.0], [0.0, R1, 0.0], [R1, 0.0, 0.0], [-R1, 0.0, 0.0], [0.0, -R1, 0.0], [0.0, 0.04, 0.0]]
RADII = [0.0, R1, R1, R1, R1, 0.04]


def one(task):
    seed, opt, l0 = task
    from reference_case import yawing_box_config
    from solver import Simulation, make_backend, run
    cfg = yawing_box_config(l0, seed, PROBES, T_END, W, A, opt)
    sim = Simulation(cfg, make_backend("numpy"))
    s = run(sim).arrays()
    p = s["probe_pressure"][s["time"] > 1.0].mean(axis=0)
    rise = [1000.0 * W * W * r * r / 2 for r in RADII]
    z_c = H0 - W * W * (2 * A * A / 3) / (2 * G)
    probe_z = sim.particles.positions[np.asarray(sim.probe_index)[0]][:, -1].mean()
    errs = [(p[k] - p[0]) / rise[k] - 1 for k in range(1, len(PROBES))]
    return dict(spacing=l0, seed=seed, option=opt, n_fluid=sim.nf, centre_error=p[0] / (1000.0 * G * (z_c - probe_z)) - 1,
                rise_errors=dict(zip(["+y", "+x", "-x", "-y", "+y r=0.04"], errs)),
                rise_error_mean_r1=float(np.mean(errs[:4])))


if __name__ == "__main__":
    seeds = [int(s) for s in sys.argv[2].split(",")]
    options = json.loads(sys.argv[3])
    spacings = [float(x) for x in sys.argv[4].split(",")] if len(sys.argv) > 4 else [0.02]
    rows = list(ProcessPoolExecutor(2).map(one, [(s, o, l0) for l0 in spacings for o in options for s in seeds]))
    json.dump(rows, open(sys.argv[1], "w"), indent=1, default=float)
    for r in rows:
        print(r["spacing"], r["n_fluid"], r["seed"], r["option"], "centre %+.2f %%" % (100 * r["centre_error"]),
              " ".join("%s %+.1f %%" % (k, 100 * v) for k, v in r["rise_errors"].items()),
              "mean r1 %+.1f %%" % (100 * r["rise_error_mean_r1"]))
