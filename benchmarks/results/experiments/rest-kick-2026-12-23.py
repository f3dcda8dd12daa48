"""Where the mode-1 ringing of the cylinder at rest (near-surface filter, this step's n*) starts: SEED T0 T1.
Every 5 ms: centroid y, lateral wall force, momentum-balance force; at T0..T1 every 0.05 s the 10 fastest
fluid particles' positions and speeds, and the count of particles flagged near-surface."""
import sys, json, os, math, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
seed, t0, t1 = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
os.environ["SWEEPMPS_BENCH_NUMERICS"] = json.dumps({"seed": seed, "velocity_filter": 0.05, "velocity_filter_scope": "near_surface"})
from benchmarks import convergence as c
cfg = c._cfg(c.CYL, {"spacing": 0.01, "dt": 5e-4, "t_end": t1}, {}, False)
yc, fast, k = [], [], [0]


def sample(sim):
    k[0] += 1
    x, v = np.asarray(sim.pos[:sim.nf]), np.asarray(sim.vel[:sim.nf])
    yc.append(float(x[:, 0].mean()))
    if sim.t >= t0 and k[0] % 10 == 0:
        sp = np.sqrt((v * v).sum(1)); idx = np.argsort(sp)[-10:]
        fast.append({"t": round(sim.t, 3), "pos": x[idx].round(4).tolist(), "speed": sp[idx].round(4).tolist(),
                     "rms": float(np.sqrt(np.mean(sp ** 2)))})


sim, a, wall, err = c._run(cfg, sample)
print(json.dumps({"seed": seed, "time": a["time"].tolist(), "yc": yc, "fy": a["force"][:, 1].tolist(),
                  "fy_mom": a["force_momentum"][:, 1].tolist(), "fast": fast, "z_fill": sim.scene.z_fill}))
