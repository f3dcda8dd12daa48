# (Experiment record, 2026-12-24, sixth session: python collision-stats-summary-2026-12-24.py /tmp/exp/cs-0.01.json
#  /tmp/exp/cs-0.005.json /tmp/exp/cs-0.0025.json  writes collision-stats-2026-12-24.json beside this file.)
"""What the collision model does in the reference case (2D, 1.2 Hz, A = 15 mm, the defaults) at three spacings: per
step, the approaching pairs inside its reach, fluid-fluid (and how many have a free-surface end, last step's flag)
and fluid-wall; by tenth of the period over t >= 2 s, the rms of the 5-ms means' residual above the 4 f low-pass and
the collisions per 5 ms."""
import json, subprocess, sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
from analysis.peaks import lowpass
rows = []
for f in sys.argv[1:]:
    d = json.load(open(f)); R = d["rows"]
    t = np.array([r["t"] for r in R]); fy = np.array([r["fy"] for r in R])
    col = {k: np.array([r[k] for r in R], float) for k in ("n_ff", "n_ff_surf", "n_fb", "vn_ff", "r_ff")}
    w = 0.005; m = t >= 2.0
    # 5-ms means by sample time (the step is adaptive: group the steps by the 5-ms window they end in)
    win = np.floor(t[m] / w).astype(int); u, inv = np.unique(win, return_inverse=True)
    cnt = np.bincount(inv)
    tt = (u + 0.5) * w; ff = np.bincount(inv, fy[m]) / cnt; cc = np.bincount(inv, col["n_ff"][m]); cb = np.bincount(inv, col["n_fb"][m])
    res = ff - lowpass(tt, ff, 4.0 * 1.2)
    tenth = ((tt * 1.2) % 1.0 * 10).astype(int)
    hit = col["n_ff"][m] > 0
    steps_per_s = m.sum() / (t[m][-1] - t[m][0])
    rows.append(dict(spacing_m=d["l0"], seed=d["seed"], n_fluid=d["nf"], t_from=2.0, t_to=float(t[-1]), steps=int(m.sum()),
                     noise_n=float(res.std()), ff_pairs_per_step=float(col["n_ff"][m].mean()),
                     ff_pairs_with_surface_end_per_step=float(col["n_ff_surf"][m].mean()),
                     fb_pairs_per_step=float(col["n_fb"][m].mean()),
                     ff_pairs_per_fluid_particle_per_s=float(col["n_ff"][m].mean() * steps_per_s / d["nf"]),
                     mean_approach_per_step_l0=float((col["vn_ff"][m][hit]).mean()) if hit.any() else None,
                     mean_pair_distance_l0=float((col["r_ff"][m][hit]).mean()) if hit.any() else None,
                     by_tenth=[dict(tenth=k, residual_rms_n=float(res[tenth == k].std()),
                                    ff_collisions_per_5ms=float(cc[tenth == k].mean()),
                                    fb_collisions_per_5ms=float(cb[tenth == k].mean())) for k in range(10)]))
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
out = Path(__file__).with_name("collision-stats-2026-12-24.json")
json.dump(dict(experiment="collision-stats-2026-12-24", commit=commit, date="2026-12-24", machine="2-core vm, NumPy", rows=rows),
          open(out, "w"), indent=1)
for r in rows:
    print(r["spacing_m"], round(r["noise_n"], 1), round(r["ff_pairs_per_step"], 2), round(r["ff_pairs_with_surface_end_per_step"], 2),
          r["fb_pairs_per_step"], round(r["ff_pairs_per_fluid_particle_per_s"], 3), round(r["mean_approach_per_step_l0"], 3),
          " ".join(f"{b['residual_rms_n']:.0f}/{b['ff_collisions_per_5ms']:.1f}" for b in r["by_tenth"]))
