"""The 2D liquid at rest for T s (l0 = 0.01) with the near-surface velocity filter, and which n* makes its mask:
TANK (cyl|box) SEED MASK (this|prev|none: the defaults) [T].  Every 0.1 s: the rms speed over sqrt(g h); the
share of the kinetic energy in the top 1.5 l0 below the still level; the kinetic energy of the velocity averaged
over square cells of 4 l0 (the large-scale part) over the whole; the centroid.  Prints one JSON row."""
import sys, json, os, math, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
tank, seed, mask = sys.argv[1], int(sys.argv[2]), sys.argv[3]
t_end = float(sys.argv[4]) if len(sys.argv) > 4 else 10.0
opt = {"velocity_filter": 0.05, "velocity_filter_scope": "near_surface"} if mask != "none" else {}
os.environ["SWEEPMPS_BENCH_NUMERICS"] = json.dumps({"seed": seed, **opt})
from benchmarks import convergence as c
G = 9.81
cfg = c._cfg(c.CYL if tank == "cyl" else c.BOX, {"spacing": 0.01, "dt": 5e-4, "t_end": t_end}, {}, False)
rows, k = [], [0]
state = {}


def patch(sim):
    be = sim.backend
    orig = be.viscous_acceleration

    def visc(nb, vel, nu, nu_f, near=None):
        if mask == "prev" and near is not None and sim.last.get("n_star") is not None:
            near = sim.last["n_star"][:sim.nf] < cfg.numerics.velocity_filter_density_limit * sim.n_reference_fluid
        if near is not None:
            state["flagged"] = float(np.mean(near))
        return orig(nb, vel, nu, nu_f, near)
    be.viscous_acceleration = visc


def sample(sim):
    if not state.get("patched"):
        patch(sim)
        state["patched"] = True
    k[0] += 1
    if k[0] % 20:
        return
    nf = sim.nf
    x, v = np.asarray(sim.pos[:nf]), np.asarray(sim.vel[:nf])
    h = sim.scene.fill_depth
    ke = 0.5 * (v * v).sum(axis=1)
    top = x[:, -1] > sim.scene.z_fill - 1.5 * 0.01
    cell = np.floor(x / 0.04).astype(int)
    key = cell[:, 0] * 100000 + cell[:, 1]
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    vm = np.stack([np.bincount(inv, v[:, d]) / cnt for d in range(2)], axis=1)
    ke_large = 0.5 * (vm[inv] ** 2).sum(axis=1).sum()
    rows.append({"t": round(sim.t, 4), "rms": math.sqrt(2 * ke.mean() / (G * h)),
                 "top_share": float(ke[top].sum() / max(ke.sum(), 1e-300)),
                 "large_share": float(ke_large / max(ke.sum(), 1e-300)),
                 "xc": float(x[:, 0].mean()), "zc": float(x[:, 1].mean()), "flagged": state.get("flagged")})


sim, a, wall, err = c._run(cfg, sample)
r = np.array([q["rms"] for q in rows]); t = np.array([q["t"] for q in rows])
late = t > 5.0
out = {"tank": tank, "seed": seed, "mask": mask, "t_end": t_end, "wall_s": wall, "error": err,
       "rest_5_10": float(np.sqrt(np.mean(r[late] ** 2))) if late.any() else None, "series": rows}
print(json.dumps(out, default=float))
