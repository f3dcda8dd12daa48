"""(Experiment record, 2026-12-24; rows in body-2026-12-24.json.)  One benchmarks.convergence task:
body-tasks-2026-12-24.py TAG KIND JSONKW, with SWEEPMPS_BENCH_NUMERICS / SWEEPMPS_BENCH_DT_PER_SPACING as --set and
--dt-per-spacing set them; prints one JSON row."""
import sys, json, os, math
import numpy as np
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3]))   # the repository root
from benchmarks import convergence as c
tag, kind, kw = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
if "tank" in kw:
    kw["tank"] = c.CYL if kw["tank"] == "cyl" else c.BOX
r = getattr(c, kind)(**kw)
if kind == "rest_long":
    ps = r["rms_speed_over_sqrt_gh_per_second"]; r["rest_5_10"] = float(np.sqrt(np.mean(np.square(ps[5:]))))
r.update({"tag": tag, "numerics": json.loads(os.environ.get(c.SET_ENV, "{}")), "dt_per_spacing": os.environ.get(c.DT_ENV)})
print(json.dumps(r, default=float), flush=True)
