# (Experiment record, 2026-12-24, seventh session: run as  python impact-anatomy-2026-12-24.py 0.0025 SEED 2.95 OUT "{}" 2.6
# from the repository root; about 15 min on one core.)  The reference case per step (NumPy) from t = 2.6 s: the largest
# jump of the 5-ms mean wall force over the mean of the 30 ms before it (above 250 N) is kept as 24 steps before and
# 24 after (fluid states: OUT.npy); OUT.json holds every step's force and the wall particles' positions.
import json, time, collections
from reference_case import reference_simulation   # the case and its command line (this folder; before NumPy)
import numpy as np
sim, l0, seed, t_end, out, extra, rest = reference_simulation()
t_watch = float(rest[0]) if rest else 2.6
nf, nw = sim.nf, sim.nw
dt0 = 0.1 * l0
ring = collections.deque(maxlen=int(round(0.006 / dt0)))
rows = []
best = None   # (score, states)
pending = None
t0 = time.time()
def state():
    return dict(t=sim.t, pos=sim.pos.copy(), vel=sim.vel.copy(), p=sim.pressure.copy(), surf=sim.last["surface_fluid"].copy(),
                n=sim.last["n_star"].copy(), keep=sim.last["keep"].copy())
while sim.t < t_end - 1e-9:
    r = sim.step()
    fy = float(r["force"][0]); rows.append((sim.t, fy, float(r["force_momentum"][0]), float(r["dt"])))
    if sim.t < t_watch:
        continue
    s = state(); s["fy"] = fy
    ring.append(s)
    if pending is not None:
        pending[1].append(s)
        if len(pending[1]) >= 2 * ring.maxlen:
            if best is None or pending[0] > best[0]:
                best = pending
                np.save(out + ".npy", np.array(best[1], dtype=object), allow_pickle=True)
                print(f"saved event t={best[1][ring.maxlen]['t']:.4f} score {best[0]:.0f}", flush=True)
            pending = None
        continue
    # score: the 5-ms mean of the force against the mean of the 30 ms before it
    if len(rows) > 200:
        tt = np.array([x[0] for x in rows[-int(0.04 / dt0):]]); ff = np.array([x[1] for x in rows[-int(0.04 / dt0):]])
        recent = ff[tt > sim.t - 0.005].mean(); before = ff[tt <= sim.t - 0.01].mean()
        score = abs(recent - before)
        if score > 250 and (best is None or score > best[0]):
            pending = (score, list(ring))
    if len(rows) % 2000 == 0:
        print(f"t={sim.t:.3f} wall {time.time()-t0:.0f}s", flush=True)
json.dump(dict(rows=rows, nf=nf, nw=nw, walls=sim.particles.positions[nf:nf + nw].tolist()), open(out + ".json", "w"))
print("done", time.time() - t0, flush=True)
