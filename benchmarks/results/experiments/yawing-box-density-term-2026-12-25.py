"""(Experiment record, 2026-12-25, sixteenth session.)  tests/test_motion.py's yawing box (0.2 m x 0.2 m, 0.1 m deep,
3D, l0 = 0.01, omega = 5 rad/s about the vertical axis from rest, dt = 1e-3 s, 5 s, NumPy) with other numerics:
the bottom pressure's rise from the centre to r = 0.08 m (two directions) against rho omega^2 r^2 / 2, and the
centre's pressure against the paraboloid's level (the liquid's volume kept), as the test measures them over 1-5 s.
The defaults read the rise +1.0 to +3.1 % and the level -0.55 to -0.61 % (seeds 12345 / 1 / 2; the test's docstring).
usage (repository root): python yawing-box-density-term-2026-12-25.py OUT.json SEED [NUMERICS_JSON]"""
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402

G = 9.81
out, seed = sys.argv[1], int(sys.argv[2])
extra = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {}
w, t_end, r1, h0, a = 5.0, 5.0, 0.08, 0.1, 0.1
f = Path(tempfile.mkdtemp()) / "yaw.csv"
f.write_text("\n".join(",".join(str(v) for v in [round(t, 3), 0, 0, 0, 0, 0, w * t])
                       for t in np.arange(0, t_end + 0.5, 0.05)) + "\n")
cfg = config_from_dict({"tank": {"shape": "box", "length": 2 * a, "width": 2 * a, "height": 0.2, "fill": 0.5},
                        "excitation": {"motion": "file", "motion_file": str(f)},
                        "numerics": {"dimension": 3, "spacing": 0.01, "dt": 1e-3, "t_end": t_end, "seed": seed, **extra},
                        "output": {"interval": 0.01, "probes": [[0.0, 0.0, 0.0], [0.0, r1, 0.0], [r1, 0.0, 0.0]]}})
sim = Simulation(cfg, make_backend("numpy", quiet=True))
s = run(sim).arrays()
p = s["probe_pressure"][s["time"] > 1.0].mean(axis=0)
rise = 1000.0 * w * w * r1 * r1 / 2
z_c = h0 - w * w * (2 * a * a / 3) / (2 * G)
probe_z = sim.particles.positions[np.asarray(sim.probe_index)[0]][:, -1].mean()
row = {"seed": seed, "numerics": extra, "rise_error_y": float((p[1] - p[0]) / rise - 1),
       "rise_error_x": float((p[2] - p[0]) / rise - 1), "level_error": float(p[0] / (1000.0 * G * (z_c - probe_z)) - 1)}
print(json.dumps(row))
json.dump(row, open(out, "w"), indent=1)
