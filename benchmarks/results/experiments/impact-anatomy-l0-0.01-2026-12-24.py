# (Experiment record, 2026-12-24, seventh session: run as  python impact-anatomy-l0-0.01-2026-12-24.py 0.01 12345 6 OUT "{}" 200
# from the repository root.)  The reference case per step (NumPy); whenever the wall force departs by more than THRESH N
# from its mean over the 50 ms before, the last 12 steps' fluid states are kept (OUT.npy); OUT.json holds the per-step force.
# The particle histories of docs/accuracy.md, "Wall impacts against pressure-impulse theory", read the dumps at
# t = 5.239 and 5.703 s.
import json, sys, time, collections
from reference_case import reference_simulation   # the case and its command line (this folder; before NumPy)
import numpy as np
sim, l0, seed, t_end, out, extra, _ = reference_simulation()
nf = sim.nf
buf = collections.deque(maxlen=12)
rows, dumps = [], []
# running 4f low-pass proxy: centred moving mean over 0.1 s is not causal; keep all per-step forces and a ring of states,
# dump the states whenever the step's force departs from the mean of the last 50 ms by > thresh
thresh = float(sys.argv[6]) if len(sys.argv) > 6 else 250.0
hist = collections.deque(maxlen=int(0.05 / (0.1 * l0)))
t0 = time.time()
while sim.t < t_end - 1e-9:
    r = sim.step()
    fy = float(r["force"][0])
    st = dict(t=sim.t, pos=sim.pos.copy(), vel=sim.vel.copy(), p=sim.pressure.copy(), surf=sim.last["surface_fluid"].copy(),
              n=sim.last["n_star"].copy(), keep=sim.last["keep"].copy(), fy=fy)
    buf.append(st)
    rows.append(dict(t=sim.t, fy=fy, fmy=float(r["force_momentum"][0]), cg=int(r["cg_iterations"])))
    if sim.t > 2 and len(hist) == hist.maxlen and abs(fy - np.mean(hist)) > thresh and (not dumps or sim.t - dumps[-1][-1]["t"] > 0.05):
        dumps.append(list(buf))
        print(f"dump at t={sim.t:.4f} fy={fy:.0f} mean={np.mean(hist):.0f}", flush=True)
    hist.append(fy)
np.save(out + ".npy", np.array([[{k: v for k, v in s.items()} for s in d] for d in dumps], dtype=object), allow_pickle=True)
json.dump(dict(rows=rows, nf=nf, wall_pos=None), open(out + ".json", "w"))
print("done", time.time() - t0, len(dumps), flush=True)
