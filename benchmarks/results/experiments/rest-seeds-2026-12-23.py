"""The liquid at rest for 10 s (benchmarks.convergence.rest_long, l0 = 0.01) with another seed: TANK (cyl|box) SEED
(opt|def): the near-surface filter or the defaults.  Prints one JSON row."""
import sys, json, os, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
tank, seed, opt = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "opt"
os.environ["SWEEPMPS_BENCH_NUMERICS"] = json.dumps({"seed": seed, **({"velocity_filter": 0.05, "velocity_filter_scope": "near_surface"} if opt else {})})
from benchmarks import convergence as c
r = c.rest_long(c.CYL if tank == "cyl" else c.BOX, False)
ps = r["rms_speed_over_sqrt_gh_per_second"]
r.update({"seed": seed, "option": "near_surface_filter_0.05" if opt else "defaults", "rest_5_10": float(np.sqrt(np.mean(np.square(ps[5:]))))})
print(json.dumps(r, default=float))
