"""(Experiment record, 2026-12-24, fourth session.)  Where in the period the 2D reference case's force noise lies.

For each finished run (1.2 Hz, A = 15 mm; and every frequency of the 2D and 3D reference sweeps): the 5-ms means of the wall-pressure force F_y less their 4 f low-pass
(the noise's definition, benchmarks/noise.py), over 2-5 s (each run's series cut at 5 s first, so that every
run has the same window and its own low-pass), binned by the tank's phase f t mod 1 in tenths; the rms in each
tenth, the total, and the share of the residual's power in its largest 5 % of samples.
Run from the repository root:  python benchmarks/results/experiments/noise-by-phase-2026-12-24.py
Writes benchmarks/results/experiments/noise-by-phase-2026-12-24.json.
"""
import json
from pathlib import Path

import numpy as np

from analysis.peaks import coarser_means, lowpass, peak_force, phase_rms
from sweepmps.dataset import open_netcdf

F, BINS, T_FROM, T_TO = 1.2, 10, 2.0, 5.0
RUNS = {
    "l0 = 0.01, defaults of 2026-12-24 (dt 1e-3 s), seed 12345": "results/kobayashi-2d-l0.01",
    "l0 = 0.01, defaults of 2026-12-22 (dt 5e-4 s, walls at rest), seed 1": "results/kobayashi-2d-l0.01-f1.2-seed1",
    "l0 = 0.005, defaults of 2026-12-24 (dt 5e-4 s), seed 12345": "results/kobayashi-2d-l0.005-f1.2",
    "l0 = 0.005, defaults of 2026-12-22 (dt 2.5e-4 s, walls at rest), seed 1": "results/kobayashi-2d-l0.005-f1.2-seed1",
    "l0 = 0.0025, defaults of 2026-12-24 (dt 2.5e-4 s), seed 12345": "results/kobayashi-2d-l0.0025-f1.2-defaults-2026-12-24-seed12345-5s",
    "l0 = 0.0025, defaults of 2026-12-24 (dt 2.5e-4 s), seed 2": "results/kobayashi-2d-l0.0025-f1.2-defaults-2026-12-24-seed2-5s",
    "l0 = 0.0025, dt 1.25e-4 s, moving walls, seed 12345": "results/kobayashi-2d-l0.0025-f1.2-dt1.25e-4-2026-12-24-seed12345-5s",
    "l0 = 0.0025, dt 1.25e-4 s, moving walls, seed 2": "results/kobayashi-2d-l0.0025-f1.2-dt1.25e-4-2026-12-24-seed2-5s",
    "l0 = 0.0025, dt 2.5e-4 s, walls at rest, seed 12345": "results/kobayashi-2d-l0.0025-f1.2-walls-at-rest-2026-12-24-seed12345-5s",
    "l0 = 0.0025, dt 2.5e-4 s, walls at rest, seed 2": "results/kobayashi-2d-l0.0025-f1.2-walls-at-rest-2026-12-24-seed2-5s",
    "l0 = 0.0025, defaults of 2026-12-22 (dt 1.25e-4 s, walls at rest), seed 1": "results/kobayashi-2d-l0.0025-f1.2-seed1-7.5s",
    "l0 = 0.0025, defaults of 2026-12-22 (dt 1.25e-4 s, walls at rest), seed 2": "results/kobayashi-2d-l0.0025-f1.2-seed2-7.5s",
}


# the reference sweeps, every frequency, 2D and 3D (results/kobayashi-2d-l0.01, results/kobayashi-3d-l0.01)
SWEEPS = {"2D, l0 = 0.01, defaults of 2026-12-24": "results/kobayashi-2d-l0.01",
          "3D, l0 = 0.01, defaults of 2026-12-24": "results/kobayashi-3d-l0.01"}
FREQUENCIES = (1.0, 1.1, 1.2, 1.3, 1.4)


def row(label, folder, F=F):
    ds = open_netcdf(Path(folder) / "sweep.nc").sel(frequency=F, method="nearest")
    raw = ds.force.isel(component=1).values
    ok = np.isfinite(raw)
    t, fy = coarser_means(ds.time.values[ok], raw[ok], 0.005)
    keep = t <= T_TO + 1e-9
    t, fy = t[keep], fy[keep]
    r = fy - lowpass(t, fy, 4 * F)
    m = t >= T_FROM
    power = np.sort(r[m] ** 2)[::-1]
    peak = peak_force(t, fy, F)
    return {"run": label, "folder": folder, "frequency_hz": F, "peak_n": peak,
            "noise_n": float(np.sqrt(np.mean(r[m] ** 2))),
            "rms_by_tenth_n": phase_rms(t, r, F, bins=BINS, t_start=T_FROM),
            "top_5_percent_power_share": float(power[: len(power) // 20].sum() / power.sum())}


if __name__ == "__main__":
    rows = [row(k, v) for k, v in RUNS.items()]
    rows += [row(f"{k}, {f:g} Hz", v, f) for k, v in SWEEPS.items() for f in FREQUENCIES]
    for r in rows:
        print(f"{r['run'][:70]:70s}", " ".join(f"{x:5.1f}" for x in r["rms_by_tenth_n"]),
              f"| {r['noise_n']:5.1f} N ({100 * r['noise_n'] / r['peak_n']:.1f} %), top 5 %: {r['top_5_percent_power_share']:.2f}")
    out = Path(__file__).with_suffix(".json")
    out.write_text(json.dumps({"what": __doc__.split("\n\n")[1].replace("\n", " "), "window_s": [T_FROM, T_TO],
                               "frequency_hz": F, "rows": rows}, indent=1))
    print("wrote", out)
