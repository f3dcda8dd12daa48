"""(Experiment record, 2026-12-24, eighth session.)  The free decay of the 3D reference tank (horizontal cylinder,
D = 0.47 m, L = 0.94 m, half full; the surface tilted 0.05 rad about the tank's axis, released at rest; dt = 0.1 l0,
the defaults otherwise) against linear theory: f1 and zeta from a damped-sine fit of the liquid's centre of mass
(y), as benchmarks.convergence.decay does in 2D, and the centre of mass's peak-to-peak over each linear period.
Theory: f1 = 1.1973 Hz (the transverse modes of the section are exact 3D modes), zeta from the laminar boundary
layers on the wetted wall and the two end caps (analysis.linear.boundary_layer_damping, end_walls=True).
usage (repository root): python decay-3d-2026-12-24.py BACKEND OUT.json L0[,L0...] [SEED[,SEED...]] [T_END] [NUMERICS_JSON]
(NUMERICS_JSON, added in the ninth session: numerics fields over the defaults, e.g. '{"divergence_positions": "current"}')"""
import json, os, sys, time
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np
from scipy.optimize import curve_fit

from analysis.linear import boundary_layer_damping, natural_frequencies
from solver import Simulation, config_from_dict, make_backend, run

backend, out = sys.argv[1], sys.argv[2]
spacings = [float(x) for x in sys.argv[3].split(",")]
seeds = [int(x) for x in sys.argv[4].split(",")] if len(sys.argv) > 4 else [12345]
t_end = float(sys.argv[5]) if len(sys.argv) > 5 else 8.0
numerics_extra = json.loads(sys.argv[6]) if len(sys.argv) > 6 else {}
TANK = {"shape": "horizontal_cylinder", "diameter": 0.47, "length": float(os.environ.get("TANK_LENGTH", 0.94)), "fill": 0.5}
TILT = float(os.environ.get("TILT", 0.05))   # (twelfth session) the starting tilt [rad]
# (ninth session) TANK_LENGTH [m]: a shorter tank, to tell the end caps' share of f1's error (default the reference 0.94 m)
if "F1_LINEAR" in os.environ:     # (ninth session) the theory's values from a machine with scikit-fem, for one without
    f_lin, zeta_bl = float(os.environ["F1_LINEAR"]), float(os.environ["ZETA_BOUNDARY_LAYERS"])
else:
    f_lin = float(natural_frequencies({"tank": TANK}, 1, antisymmetric_only=True)[0])
    zeta_bl = float(boundary_layer_damping({"tank": TANK}, 1.0e-6, end_walls=True)[0])
rows = []
for l0 in spacings:
    for seed in seeds:
        cfg = config_from_dict({"tank": TANK, "excitation": {"amplitude": 0.0, "initial_tilt": TILT},
                                "numerics": {"dimension": 3, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed, **numerics_extra},
                                "output": {"interval": 0.005}})
        sim = Simulation(cfg, make_backend(backend))
        com, com_z = [], []
        z0 = float(sim.backend.to_host(sim.pos[:sim.nf, 2].mean()))
        t0 = time.perf_counter()
        # (thirteenth session) the centroid's height as well: a liquid the PPE compresses sinks
        run(sim, on_sample=lambda s, series: (com.append(float(s.backend.to_host(s.pos[:s.nf, 1].mean()))),
                                              com_z.append(float(s.backend.to_host(s.pos[:s.nf, 2].mean())))))
        wall = time.perf_counter() - t0
        y = np.array(com)
        t = (np.arange(len(y)) + 1) * cfg.output.interval

        def damped(t, amp, zeta, f, ph, off):
            return amp * np.exp(-zeta * 2 * np.pi * f * t) * np.cos(2 * np.pi * f * t + ph) + off
        p, _ = curve_fit(damped, t, y, p0=[np.ptp(y) / 2, 0.02, f_lin, 0.0, 0.0], maxfev=20000)
        period = 1 / f_lin
        pp = [float(np.ptp(y[(t >= n * period) & (t < (n + 1) * period)])) for n in range(int(t_end / period))]
        row = dict(spacing=l0, seed=seed, tilt=TILT, backend=backend, numerics=numerics_extra, tank_length=TANK["length"], n_fluid=sim.nf, steps=sim.steps, wall_s=wall,
                   ms_per_step=1e3 * wall / max(sim.steps, 1), f1_hz=float(p[2]), f1_linear_hz=f_lin,
                   f1_error=float(p[2]) / f_lin - 1, damping_ratio=float(p[1]), boundary_layer_damping_ratio=zeta_bl,
                   peak_to_peak_mm=[1e3 * v for v in pp],
                   centroid_height_change_mm=1e3 * (float(np.mean(com_z[-int(1 / f_lin / cfg.output.interval):])) - z0))
        rows.append(row)
        print("l0 %g seed %d: %d fluid, f1 %.4f Hz (%+.2f %%), zeta %.2f %% (boundary layers %.3f %%), %.1f ms a step; p-p [mm] %s"
              % (l0, seed, sim.nf, p[2], 100 * row["f1_error"], 100 * p[1], 100 * zeta_bl, row["ms_per_step"],
                 " ".join("%.2f" % v for v in row["peak_to_peak_mm"])), flush=True)
        json.dump({"benchmark": "decay-3d", "rows": rows}, open(out, "w"), indent=1)
