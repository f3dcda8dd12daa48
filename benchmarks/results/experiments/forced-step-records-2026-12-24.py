# (Experiment record, 2026-12-24, seventh session: run as  [PATCHES="FILE ..."] python
# benchmarks/results/experiments/forced-step-records-2026-12-24.py L0 SEED T_END OUT.json ["{numerics overrides}"] from the
# repository root, PATCHES naming prototype files of this folder, e.g. blend-expanding-2026-12-24.py or
# geometry-current-2026-12-24.py.)  The 2D reference case (A = 15 mm, 1.2 Hz, dt = 0.1 l0) on NumPy with the wall force
# of every step; the noise and peak as benchmarks.noise reads them (5-ms means less their 4 f low-pass, t >= 2 s).
import json, os, time
from reference_case import load_patches, reference_simulation   # this folder; before NumPy
load_patches(os.environ.get("PATCHES", ""))
import numpy as np
from analysis.peaks import lowpass, peak_force
sim, l0, seed, t_end, out, extra, _ = reference_simulation()
rows = []; t0 = time.time()
sim.settle()
while sim.t < t_end - 1e-9:
    r = sim.step(); rows.append((sim.t, float(r["force"][0]), float(r["force_momentum"][0]), float(r["dt"]), int(r["cg_iterations"])))
R = np.array(rows); t, fy, dt = R[:, 0], R[:, 1], R[:, 3]
nb = int(round(t[-1] / 0.005)); idx = np.minimum((t / 0.005 - 1e-9).astype(int), nb - 1)
mean = np.bincount(idx, fy * dt) / np.bincount(idx, dt); tc = (np.arange(nb) + 0.5) * 0.005
lp = lowpass(tc, mean, 4.8); m = tc >= 2
noise = float(np.sqrt(np.mean((mean - lp)[m] ** 2))); peak = float(peak_force(tc, mean, 1.2))
res = dict(l0=l0, seed=seed, extra=extra, patch=os.environ.get("PATCHES", ""), noise_n=noise, peak_n=peak,
           noise_pct=100 * noise / peak, cg=float(R[:, 4].mean()), wall_s=time.time() - t0, t_end=t_end)
json.dump(dict(res, rows=rows), open(out, "w"))
print(json.dumps(res), flush=True)
