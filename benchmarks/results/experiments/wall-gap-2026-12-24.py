"""(Experiment record, 2026-12-24; rows in body-2026-12-24.json, "wall_gap_2d_box".)  The 2D box at rest (l0 = 0.01): the
bottom row's height, the row spacing and the centroid through the 0.1 s settle and 2 s after it.
usage: wall-gap-2026-12-24.py K(dt / l0) TAU [numerics JSON]; DIV_BODY_FREE=1: the divergence of u* - dt g (what
numerics.divergence_wall_velocity = 'body' became).  Measured at 2f79d26, whose default was 'rest': at later commits pass
{"divergence_wall_velocity": "rest"} for those rows."""
import sys, json
import numpy as np
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3]))   # the repository root
from benchmarks import convergence as c
from solver import Simulation, make_backend
k, tau = float(sys.argv[1]), float(sys.argv[2])
extra = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {}
cfg = c._cfg(c.BOX, {"spacing": 0.01, "dt": k * 0.01, "t_end": 1, "seed": 12345, "density_relaxation_time": tau, **extra}, {}, False)
be = make_backend("numpy", quiet=True)
sim = Simulation(cfg, be)
import os
if os.environ.get("DIV_BODY_FREE"):
    cap = {}
    ob = sim._body_fields
    def bf(kin, pos, vel):
        r = ob(kin, pos, vel); cap["body"] = r[0]; return r
    sim._body_fields = bf
    otd = sim.time_step
    def ts():
        cap["dt"] = otd(); return cap["dt"]
    sim.time_step = ts
    odiv = be.divergence
    def div(nb, u, walls="full"):
        return odiv(nb, u - cap["dt"] * cap["body"], walls)
    be.divergence = div
nf, n0 = sim.nf, sim.n_reference_fluid
bottom = sim.scene.z_fill - sim.scene.fill_depth
def prof(tag):
    pos = np.asarray(sim.pos)
    nb = be.pairs(be.neighbour_list(pos), pos)
    e = be.number_density(nb)[:nf] / n0 - 1
    z = (pos[:, -1] - bottom) / 0.01
    x = pos[:, 0]
    bins = np.arange(0, 16, 1.0)
    idx = np.digitize(z, bins)
    out = []
    for b in range(1, len(bins)):
        m = idx == b
        if m.any(): out.append(f"{bins[b-1]:.0f}:{e[m].mean()*100:+.2f}({m.sum()})")
    cen = (pos[:, -1].mean() - bottom) / (sim.scene.fill_depth / 2) - 1
    zs = np.sort(z)
    print(tag, f"centroid {cen*100:+.3f}%  bottom row {zs[:40].mean():.3f} top row {zs[-40:].mean():.3f} rows 1-13 mean spacing {(zs[-80:-40].mean()-zs[40:80].mean())/12:.4f}", flush=True)
prof("start")
n = cfg.numerics
steps = int(round(n.settle_time / n.dt))
sim.settling = True
for s in range(steps):
    sim.step(); sim.vel[...] = 0.0
    if s in (0, 1, 2, 5, 10, 20, 50, 100, steps - 1): prof(f"settle step {s}")
sim.settling = False
sim.t = 0
for t in (0.25, 0.5, 1.0, 2.0):
    while sim.t < t - 1e-9: sim.step()
    prof(f"t={t}")
