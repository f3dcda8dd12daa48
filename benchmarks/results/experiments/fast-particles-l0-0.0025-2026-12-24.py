# (Experiment record, 2026-12-24, third session: run as  python fast-particles-l0-0.0025-2026-12-24.py 12345 1.80 1.90  from the repository root; writes /tmp/fast/fast-SEED.json.)
"""Where the defaults' fixed step stops at l0 = 0.0025 (2D reference, 1.2 Hz): the fastest particle step by step."""
import json, sys, time
import numpy as np
from solver import Simulation, config_from_dict, make_backend, run
seed = int(sys.argv[1]); t_watch = float(sys.argv[2]); t_stop = float(sys.argv[3])
cfg = config_from_dict({"excitation": {"amplitude": 0.015, "frequency": 1.2},
                        "numerics": {"dimension": 2, "spacing": 0.0025, "dt": 2.5e-4, "t_end": 10.0, "seed": seed},
                        "output": {"interval": 0.005}})
sim = Simulation(cfg, make_backend("numpy"))
t0 = time.time()
try:
    run(sim, t_end=t_watch)
except Exception as exc:
    print("stopped before the watch:", exc); 
print(f"reached t = {sim.t:.4f} in {time.time() - t0:.0f} s", flush=True)
rows = []
nf, l0 = sim.nf, sim.l0
while sim.t < t_stop:
    r = sim.step()
    v = sim.vel[:nf]; sp = np.sqrt((v * v).sum(1)); i = int(sp.argmax())
    p = sim.pos[:nf]
    d = np.sqrt(((p - p[i]) ** 2).sum(1)); near = int(((d < 2.1 * l0) & (d > 0)).sum())
    # distance of the fastest to the nearest other fluid particle, and to the tank's wall
    dmin = float(np.sort(d)[1])
    sd = float(sim.scene.signed_distance(p[i:i+1], np).max())
    rows.append(dict(t=sim.t, umax=float(sp[i]), i=i, pos=p[i].tolist(), vel=v[i].tolist(), P=float(sim.pressure[i]),
                     nbrs=near, dmin=dmin / l0, wall_dist=sd / l0, courant=float(sp[i]) * 2.5e-4 / l0,
                     cg=float(r["cg_iterations"])))
    if len(rows) % 20 == 0:
        print(json.dumps({k: (round(x, 4) if isinstance(x, float) else x) for k, x in rows[-1].items() if k not in ("pos", "vel")}), flush=True)
    if rows[-1]["courant"] > 0.5:
        break
json.dump(rows, open(f"/tmp/fast/fast-{seed}.json", "w"))
print("done", rows[-1])
