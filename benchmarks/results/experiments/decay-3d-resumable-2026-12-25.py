"""(Experiment record, 2026-12-25, thirteenth session.)  The 3D reference tank's free decay as decay-3d-2026-12-24.py
(seed, 0.05 rad or TILT, dt = 0.1 l0, the centroid's y and height every 5 ms, the same damped-sine fit), in chunks
of wall-clock time, so that a run longer than one device call (l0 = 0.005: about 650 k fluid particles, 16,000 steps)
goes on from where the last call stopped.  After each chunk the simulation's state, its series and the centroid
samples go to OUT.resume.pkl; the row goes to OUT (JSON) when t_end is reached.  Run it again with the same arguments
to continue.  SLIM_STATE=1 leaves the neighbour list's reference out of the state (a third smaller); SAVE_CENTROID=1
(fourteenth session) puts the centroid's y samples into the row; TANK_LENGTH [m] (default 0.94) the tank's length.
usage (repository root): python decay-3d-resumable-2026-12-25.py BACKEND OUT.json L0 SEED T_END CHUNK_S [NUMERICS_JSON]"""
import json
import os
import pickle
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from benchmarks.convergence import fit_damped_sine  # noqa: E402
from solver import Simulation, config_from_dict, make_backend  # noqa: E402
from solver.driver import EverySample, Run  # noqa: E402

backend, out, l0, seed, t_end, chunk = (sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]),
                                        float(sys.argv[5]), float(sys.argv[6]))
numerics_extra = json.loads(sys.argv[7]) if len(sys.argv) > 7 else {}
TANK = {"shape": "horizontal_cylinder", "diameter": 0.47, "length": float(os.environ.get("TANK_LENGTH", 0.94)), "fill": 0.5}
TILT = float(os.environ.get("TILT", 0.05))
f_lin = float(os.environ.get("F1_LINEAR", 1.1973113948314467))
zeta_bl = float(os.environ.get("ZETA_BOUNDARY_LAYERS", 0.0008748472402784765))
cfg = config_from_dict({"tank": TANK, "excitation": {"amplitude": 0.0, "initial_tilt": TILT},
                        "numerics": {"dimension": 3, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed,
                                     **numerics_extra},
                        "output": {"interval": 0.005}})
t0 = time.perf_counter()
sim = Simulation(cfg, make_backend(backend))
resume = out + ".resume.pkl"
if os.path.exists(resume):
    with open(resume, "rb") as fh:
        saved = pickle.load(fh)
    sim.load_state(saved["state"])
    series, com, com_z, z0, wall_before = saved["series"], saved["com"], saved["com_z"], saved["z0"], saved["wall_s"]
    print(f"resumed at t = {sim.t:.3f} s, step {sim.steps}", flush=True)
else:
    series, com, com_z, wall_before = None, [], [], 0.0
    z0 = float(sim.backend.to_host(sim.pos[:sim.nf, 2].mean()))
setup_s = time.perf_counter() - t0
deadline = time.perf_counter() + chunk


def sample(s, _series):
    com.append(float(s.backend.to_host(s.pos[:s.nf, 1].mean())))
    com_z.append(float(s.backend.to_host(s.pos[:s.nf, 2].mean())))


r = Run(sim, series).add(sample, EverySample()).stop_when(lambda _s: time.perf_counter() > deadline)
t_run = time.perf_counter()
steps_before = sim.steps
series = r.advance(t_end)
wall = wall_before + time.perf_counter() - t_run
print(f"t = {sim.t:.3f} s, {sim.steps - steps_before} steps in {time.perf_counter() - t_run:.1f} s "
      f"({1e3 * (time.perf_counter() - t_run) / max(sim.steps - steps_before, 1):.1f} ms a step; setup {setup_s:.1f} s)",
      flush=True)
if sim.t < t_end - 1e-9:
    tmp = resume + ".tmp"
    state = sim.state()
    if os.environ.get("SLIM_STATE") == "1":
        # the neighbour list's reference taken as the positions themselves (pickled once): a fresh list on resume,
        # the same pairs within r_max, a third less to carry (the sums' order may change: rounding, not bit for bit)
        state["neighbour_reference"] = state["positions"]
    with open(tmp, "wb") as fh:
        pickle.dump({"state": state, "series": series, "com": com, "com_z": com_z, "z0": z0, "wall_s": wall}, fh)
    os.replace(tmp, resume)
    print(f"saved {resume}; run again to continue", flush=True)
    sys.exit(0)
y = np.array(com)
t = (np.arange(len(y)) + 1) * cfg.output.interval
f_fit, zeta_fit = fit_damped_sine(t, y, f_lin)     # decay-3d-2026-12-24.py's fit, the same p0
period = 1 / f_lin
pp = [float(np.ptp(y[(t >= n * period) & (t < (n + 1) * period)])) for n in range(int(t_end / period))]
row = dict(spacing=l0, seed=seed, tilt=TILT, backend=backend, numerics=numerics_extra, tank_length=TANK["length"],
           n_fluid=sim.nf, steps=sim.steps, wall_s=wall, ms_per_step=1e3 * wall / max(sim.steps, 1),
           f1_hz=f_fit, f1_linear_hz=f_lin, f1_error=f_fit / f_lin - 1, damping_ratio=zeta_fit,
           boundary_layer_damping_ratio=zeta_bl, peak_to_peak_mm=[1e3 * v for v in pp],
           centroid_height_change_mm=1e3 * (float(np.mean(com_z[-int(period / cfg.output.interval):])) - z0))
if os.environ.get("SAVE_CENTROID") == "1":    # (fourteenth session) the centroid's y every 5 ms, for refits
    row["centroid_y_m"] = [float(v) for v in y]
json.dump({"benchmark": "decay-3d", "rows": [row]}, open(out, "w"), indent=1)
if os.path.exists(resume):
    os.remove(resume)
print("l0 %g seed %d: %d fluid, f1 %.4f Hz (%+.2f %%), zeta %.2f %%" % (l0, seed, sim.nf, f_fit, 100 * row["f1_error"],
                                                                        100 * zeta_fit), flush=True)
