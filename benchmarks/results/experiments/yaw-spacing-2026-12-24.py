"""(Experiment record, 2026-12-24, second session.)  The yawing box of tests/test_motion.py at a spacing, a step
per spacing K, a seed and numerics.divergence_wall_velocity: the centre level and the rise to r = 0.08 m over 1-3,
1-5 and 3-5 s.  usage: yaw-spacing-2026-12-24.py L0 K SEED body|rest [T_END]; appends a row to
/tmp/exp/yaw-results.jsonl (the rows: yaw-spacing-2026-12-24.json)."""
import sys, json, os, tempfile, time, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
from solver import Simulation, make_backend, run
from solver.config import config_from_dict
sp, k, seed, walls = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
t_end = float(sys.argv[5]) if len(sys.argv) > 5 else 5.0
G = 9.81; w, r1, h0, a = 5.0, 0.08, 0.1, 0.1
f = os.path.join(tempfile.mkdtemp(), "yaw.csv")
with open(f, "w") as fh:
    for t in np.arange(0, t_end + 0.5, 0.05):
        fh.write(f"{round(t, 3)},0,0,0,0,0,{w * t}\n")
cfg = config_from_dict({"tank": {"shape": "box", "length": 2 * a, "width": 2 * a, "height": 0.2, "fill": 0.5},
                        "excitation": {"motion": "file", "motion_file": f},
                        "numerics": {"dimension": 3, "spacing": sp, "dt": k * sp, "t_end": t_end, "seed": seed,
                                     "divergence_wall_velocity": walls},
                        "output": {"interval": 0.01, "probes": [[0.0, 0.0, 0.0], [0.0, r1, 0.0], [r1, 0.0, 0.0]]}})
sim = Simulation(cfg, make_backend("numpy", quiet=True))
t0 = time.time()
s = run(sim).arrays()
rise = 1000.0 * w * w * r1 * r1 / 2
z_c = h0 - w * w * (2 * a * a / 3) / (2 * G)
probe_z = sim.particles.positions[np.asarray(sim.probe_index)[0]][:, -1].mean()
out = {"spacing": sp, "dt": k * sp, "seed": seed, "walls": walls, "nf": int(sim.nf), "wall_s": time.time() - t0}
for lo, hi in ((1, 3), (1, 5), (3, 5)):
    m = (s["time"] > lo) & (s["time"] <= hi)
    p = s["probe_pressure"][m].mean(axis=0)
    out[f"{lo}-{hi}"] = {"level": float(p[0] / (1000.0 * G * (z_c - probe_z)) - 1),
                         "rise_y": float((p[1] - p[0]) / rise - 1), "rise_x": float((p[2] - p[0]) / rise - 1)}
print(json.dumps(out))
with open("/tmp/exp/yaw-results.jsonl", "a") as fh:
    fh.write(json.dumps(out) + "\n")
