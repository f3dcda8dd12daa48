"""The event that starts the cylinder's ringing at rest (near-surface filter, this step's n*, seed 12345 at
about 5.1 s): every 5 steps over T0..T1, the near-surface particles' positions, speeds, n*/n_ref, surface flags,
pressures; numpy archive."""
import sys, json, os, numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root
seed, t0, t1 = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
os.environ["SWEEPMPS_BENCH_NUMERICS"] = json.dumps({"seed": seed, "velocity_filter": 0.05, "velocity_filter_scope": "near_surface"})
from benchmarks import convergence as c
from solver import Simulation, make_backend
cfg = c._cfg(c.CYL, {"spacing": 0.01, "dt": 5e-4, "t_end": t1}, {}, False)
sim = Simulation(cfg, make_backend("numpy", quiet=True))
rec = {k: [] for k in ("t", "pos", "vel", "n", "surf", "p", "shift")}
k = 0
nf = sim.nf
sim.settle()
while sim.t < t1 - 1e-9:
    before = np.array(sim.pos[:nf])
    sim.step()
    k += 1
    if sim.t >= t0 and k % 5 == 0:
        rec["t"].append(sim.t); rec["pos"].append(np.array(sim.pos[:nf])); rec["vel"].append(np.array(sim.vel[:nf]))
        rec["n"].append(np.array(sim.last["n_star"][:nf]) / float(sim.n_reference_fluid))
        rec["surf"].append(np.array(sim.last["surface_fluid"])); rec["p"].append(np.array(sim.pressure[:nf]) if hasattr(sim, "pressure") else np.zeros(nf))
np.savez_compressed(f"event-{seed}.npz", **{k_: np.array(v) for k_, v in rec.items() if v})
print("done", sim.t, sim.steps)
