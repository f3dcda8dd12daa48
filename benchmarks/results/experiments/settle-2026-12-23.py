"""The 2D liquid at rest for 10 s (benchmarks.convergence.rest_long, l0 = 0.01, seed 12345) with a longer
settling phase (numerics.settle_time, velocities zeroed after every step): TANK (cyl|box) SETTLE_S.  One JSON row."""
import sys, json, os, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
tank, settle = sys.argv[1], float(sys.argv[2])
os.environ["SWEEPMPS_BENCH_NUMERICS"] = json.dumps({"settle_time": settle})
from benchmarks import convergence as c
r = c.rest_long(c.CYL if tank == "cyl" else c.BOX, False)
ps = r["rms_speed_over_sqrt_gh_per_second"]
r.update({"settle_time": settle, "rest_5_10": float(np.sqrt(np.mean(np.square(ps[5:]))))})
print(json.dumps(r, default=float))
