"""(Experiment record, 2026-12-24, fifth session.)  Is the density term's rate what makes the step's noise at l0 = 0.0025?

At l0 = 0.0025 (2D reference case, 1.2 Hz, A = 15 mm) halving the step from 2.5e-4 to 1.25e-4 s cut the force
noise from 16.7 / 22.0 % to 10.4 / 14.2 % of the peak (seeds 12345 / 2).  With the density term's weight fixed
per step (gamma = 0.01), halving the step doubles its rate gamma / dt.  These runs keep dt = 2.5e-4 s and set
numerics.density_relaxation_time = 0.0125 s, i.e. gamma = dt / tau = 0.02 a step: the rate of the halved step.
If the noise falls as with the halved step, the density term's rate makes it; if not, something else per step.
Three more runs take out two other per-step terms at dt = 2.5e-4 s: the surface blend (numerics.surface_blend
= 0, the sharp switch, no one-step lag) (seed 12345) and the collision model's reach (numerics.collision_distance = 0.4 l0; seeds 12345 / 2).
For every run: the 5-ms means of the wall-pressure F_y less their 4 f low-pass over 2 s ... T (each series cut at
T first, so every run has the same window and its own low-pass), its rms (noise), the peak, the rms by tenth
of the period, and the peaks and noise of the wall pressures and of the momentum balance.
Run from the repository root:  python benchmarks/results/experiments/noise-tau-2026-12-24.py [T]
(T = 5 s unless given; an unfinished run's sweep.nc from `sweepmps gather` holds its checkpoint's series).
Writes benchmarks/results/experiments/noise-tau-2026-12-24-t<T>.json.
"""
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))   # the repository root, for benchmarks.noise
from benchmarks.noise import sweep_row  # noqa: E402
from sweepmps.dataset import open_netcdf

F, T_FROM = 1.2, 2.0
R = "results/kobayashi-2d-l0.0025-f1.2-"
RUNS = {
    "defaults (dt 2.5e-4 s, gamma 0.01), seed 12345": R + "defaults-2026-12-24-seed12345-5s",
    "defaults (dt 2.5e-4 s, gamma 0.01), seed 2": R + "defaults-2026-12-24-seed2-5s",
    "dt 1.25e-4 s (gamma 0.01), seed 12345": R + "dt1.25e-4-2026-12-24-seed12345-5s",
    "dt 1.25e-4 s (gamma 0.01), seed 2": R + "dt1.25e-4-2026-12-24-seed2-5s",
    "dt 2.5e-4 s, tau 0.0125 s (gamma 0.02), seed 12345": R + "tau0.0125-2026-12-24-seed12345",
    "dt 2.5e-4 s, tau 0.0125 s (gamma 0.02), seed 2": R + "tau0.0125-2026-12-24-seed2",
    "dt 2.5e-4 s, courant_max 0.25, seed 12345": R + "courant-0.25-2026-12-24-seed12345-5s",
    "dt 2.5e-4 s, surface_blend 0, seed 12345": R + "no-blend-2026-12-24-seed12345",
    "dt 2.5e-4 s, collision_distance 0.4 l0, seed 12345": R + "collision-0.4-2026-12-24-seed12345",
    "dt 2.5e-4 s, collision_distance 0.4 l0, seed 2": R + "collision-0.4-2026-12-24-seed2",
}


def row(label, folder, t_to):
    """benchmarks.noise's sweep row of the run over 2 s ... t_to (its window's own low-pass), the fields named here."""
    r = sweep_row(folder, frequency=F, t_from=T_FROM, t_to=t_to)
    ds = open_netcdf(Path(folder) / "sweep.nc").sel(frequency=F, method="nearest")
    ok = np.isfinite(ds.force.isel(component=1).values)
    out = {"run": label, "folder": folder, "status": str(ds.status.values),
           "t_end_s": float(min(ds.time.values[ok][-1], t_to)), "wall_peak_n": r["peak_wall_to_n"],
           "momentum_peak_n": r["peak_momentum_to_n"], "noise_n": r["noise_wall_to_n"],
           "momentum_noise_n": r["noise_momentum_to_n"], "rms_by_tenth_n": r["rms_by_tenth_to_n"]}
    out["noise_over_peak"] = out["noise_n"] / out["wall_peak_n"]
    return out


if __name__ == "__main__":
    t_to = float(sys.argv[1]) if len(sys.argv) > 1 else 5.0
    rows = [row(k, v, t_to) for k, v in RUNS.items() if (Path(v) / "sweep.nc").is_file()]
    short = [r["run"] for r in rows if r["t_end_s"] < t_to - 0.01]
    if short:
        sys.exit(f"runs shorter than T = {t_to:g} s: {short}")
    for r in rows:
        print(f"{r['run'][:52]:52s}", " ".join(f"{x:5.1f}" for x in r["rms_by_tenth_n"]),
              f"| {r['noise_n']:5.1f} N ({100 * r['noise_over_peak']:.1f} %), peak {r['wall_peak_n']:.1f} / "
              f"{r['momentum_peak_n']:.1f} N, momentum noise {r['momentum_noise_n']:.1f} N")
    out = Path(__file__).with_name(f"noise-tau-2026-12-24-t{t_to:g}.json")
    out.write_text(json.dumps({"what": __doc__.split("\n\n")[1].replace("\n", " "), "window_s": [T_FROM, t_to],
                               "frequency_hz": F, "rows": rows}, indent=1))
    print("wrote", out)
