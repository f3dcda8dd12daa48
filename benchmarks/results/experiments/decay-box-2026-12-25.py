"""(Experiment record, 2026-12-25, tenth session.)  Where the 3D free decay's f1 offset comes from: the 3D reference
tank's section reads +0.97 % at l0 = 0.01 against the 2D section's +0.30-0.66 % (ninth session, the shortened
tank).  A box has flat walls on the lattice and an exact transverse mode, f1 = sqrt(g k tanh(k h)) / (2 pi),
k = pi / L, the same in 2D and 3D; decays of a 3D box at several widths W (along x) against the 2D box separate
the end walls (a term in 1/W) from the 3D discretisation of the section (the term that stays as W grows).

Box: L = 0.47 m along y, height 0.47 m, half full (depth 0.235 m, the reference cylinder's), the surface tilted
0.05 rad about x, released at rest; dt = 0.1 l0, the defaults otherwise; f1 and zeta from a damped-sine fit of the
liquid's centre of mass (y), as decay-3d-2026-12-24.py.  zeta's theory: the laminar boundary layers
(analysis.linear.boundary_layer_damping, end_walls in 3D), given in ZETA_BL as JSON {"W": zeta} where scikit-fem is
missing (the device).
usage (repository root): python decay-box-2026-12-25.py BACKEND OUT.json DIM L0 W[,W...] SEED[,SEED...] T_END [NUMERICS_JSON]"""
import json
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from benchmarks.convergence import fit_damped_sine  # noqa: E402
from solver import Simulation, config_from_dict, make_backend, run  # noqa: E402

if os.environ.get("PATCHES"):      # prototypes from this folder (e.g. reference-split-2026-12-25.py)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from reference_case import load_patches
    load_patches(os.environ["PATCHES"])

backend, out, dim, l0 = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
widths = [float(x) for x in sys.argv[5].split(",")]
seeds = [int(x) for x in sys.argv[6].split(",")]
t_end = float(sys.argv[7])
numerics_extra = json.loads(sys.argv[8]) if len(sys.argv) > 8 else {}
# NUMERICS_JSON may also name tables: {"fluid": {"viscosity": 0.0}, "numerics": {...}}
tables_extra = {k: numerics_extra.pop(k) for k in ("fluid",) if k in numerics_extra}
numerics_extra = numerics_extra.pop("numerics", numerics_extra)
G, LENGTH, HEIGHT = 9.81, 0.47, float(os.environ.get("BOX_HEIGHT", 0.47))   # (thirteenth session) BOX_HEIGHT [m], half full
k = math.pi / LENGTH
f_lin = math.sqrt(G * k * math.tanh(k * 0.5 * HEIGHT)) / (2 * math.pi)
zeta_given = json.loads(os.environ.get("ZETA_BL", "{}"))
rows = json.load(open(out))["rows"] if os.path.exists(out) and os.environ.get("APPEND") == "1" else []
for width in widths:
    tank = {"shape": "box", "length": LENGTH, "height": HEIGHT, "width": width, "fill": 0.5}
    if str(width) in zeta_given:
        zeta_bl = float(zeta_given[str(width)])
    else:
        from analysis.linear import boundary_layer_damping
        zeta_bl = float(boundary_layer_damping({"tank": tank}, 1.0e-6, end_walls=dim == 3)[0])
    for seed in seeds:
        cfg = config_from_dict({"tank": tank, "fluid": {"gravity": G, **tables_extra.get("fluid", {})},
                                "excitation": {"amplitude": 0.0, "initial_tilt": 0.05},
                                "numerics": {"dimension": dim, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end,
                                             "seed": seed, **numerics_extra},
                                "output": {"interval": 0.005}})
        sim = Simulation(cfg, make_backend(backend))
        com = []
        t0 = time.perf_counter()
        run(sim, on_sample=lambda s, series: com.append(float(s.backend.to_host(s.pos[:s.nf, dim - 2].mean()))))
        wall = time.perf_counter() - t0
        y = np.array(com)
        t = (np.arange(len(y)) + 1) * cfg.output.interval

        f_fit, zeta_fit = fit_damped_sine(t, y, f_lin)
        row = dict(dimension=dim, spacing=l0, width=width, height=HEIGHT, seed=seed, backend=backend, numerics=numerics_extra,
                   tables=tables_extra, patches=os.environ.get("PATCHES", ""),
                   reference_split=os.environ.get("REFERENCE_SPLIT", ""),
                   wall_repulsion=os.environ.get("WALL_REPULSION", ""),
                   n_fluid=sim.nf, steps=sim.steps, wall_s=wall, ms_per_step=1e3 * wall / max(sim.steps, 1),
                   f1_hz=f_fit, f1_linear_hz=f_lin, f1_error=f_fit / f_lin - 1,
                   damping_ratio=zeta_fit, boundary_layer_damping_ratio=zeta_bl)
        rows.append(row)
        print("%dD box W %g l0 %g seed %d %s%s: %d fluid, f1 %.4f Hz (%+.2f %%), zeta %.2f %% (boundary layers %.3f %%), "
              "%.1f ms a step" % (dim, width, l0, seed, numerics_extra, tables_extra or "", sim.nf, f_fit, 100 * row["f1_error"],
                                  100 * zeta_fit, 100 * zeta_bl, row["ms_per_step"]), flush=True)
        json.dump({"experiment": "decay-box", "rows": rows}, open(out, "w"), indent=1)
