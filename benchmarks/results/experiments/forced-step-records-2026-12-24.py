# (Experiment record, 2026-12-24, seventh session: run as  [PATCHES=module ...] python forced-step-records-2026-12-24.py L0 SEED
# T_END OUT.json ["{numerics overrides}"] from the repository root, the prototype modules on PYTHONPATH.)  The 2D
# reference case (A = 15 mm, 1.2 Hz, dt = 0.1 l0) on NumPy with the wall force of every step; the noise and peak as
# benchmarks.noise reads them (5-ms means less their 4 f low-pass, t >= 2 s).  BLEND_PATCH=expanding loads
# blend-expanding-2026-12-24.py (as module patch_blend).
import json, os, sys, time
from sweepmps.cli import one_blas_thread
os.environ.update(one_blas_thread(os.environ))
sys.path.insert(0, "/tmp/exp"); sys.path.insert(0, "/work/main")
if os.environ.get("BLEND_PATCH", "none") != "none":
    import patch_blend  # noqa
for name in os.environ.get("PATCHES", "").split():
    __import__(name)
import numpy as np
from solver import Simulation, config_from_dict, make_backend
from analysis.peaks import lowpass, peak_force
l0 = float(sys.argv[1]); seed = int(sys.argv[2]); t_end = float(sys.argv[3]); out = sys.argv[4]
extra = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
cfg = config_from_dict({"excitation": {"amplitude": 0.015, "frequency": 1.2},
                        "numerics": {"dimension": 2, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed, **extra},
                        "output": {"interval": 0.005}})
sim = Simulation(cfg, make_backend("numpy"))
rows = []; t0 = time.time()
sim.settle()
while sim.t < t_end - 1e-9:
    r = sim.step(); rows.append((sim.t, float(r["force"][0]), float(r["force_momentum"][0]), float(r["dt"]), int(r["cg_iterations"])))
R = np.array(rows); t, fy, dt = R[:, 0], R[:, 1], R[:, 3]
nb = int(round(t[-1] / 0.005)); idx = np.minimum((t / 0.005 - 1e-9).astype(int), nb - 1)
mean = np.bincount(idx, fy * dt) / np.bincount(idx, dt); tc = (np.arange(nb) + 0.5) * 0.005
lp = lowpass(tc, mean, 4.8); m = tc >= 2
noise = float(np.sqrt(np.mean((mean - lp)[m] ** 2))); peak = float(peak_force(tc, mean, 1.2))
res = dict(l0=l0, seed=seed, extra=extra, patch=os.environ.get("BLEND_PATCH", "none") + os.environ.get("PATCHES", ""), noise_n=noise, peak_n=peak,
           noise_pct=100 * noise / peak, cg=float(R[:, 4].mean()), wall_s=time.time() - t0, t_end=t_end)
json.dump(dict(res, rows=rows), open(out, "w"))
print(json.dumps(res), flush=True)
