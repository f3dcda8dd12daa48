"""(Experiment record, 2026-12-25, fourteenth session.)  How much the f1 fit of a free decay depends on its window:
the 2D half-full cylinder's decay (benchmarks.convergence's decay, 8 s) fitted over its first T seconds for each T
given, from one run each.  For comparing a 3D run that stops short of 8 s with the 8-s rows.
usage (repository root): python decay-window-2026-12-25.py OUT.json L0 SEED[,SEED...] T[,T...]"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

import benchmarks.convergence as conv  # noqa: E402

out, l0 = sys.argv[1], float(sys.argv[2])
seeds = [int(x) for x in sys.argv[3].split(",")]
windows = [float(x) for x in sys.argv[4].split(",")]
fit = conv.fit_damped_sine
rows = []
for seed in seeds:
    fits = {}

    def fit_windows(t, y, f_guess, zeta_guess=0.02):
        for w in windows:
            keep = t <= w + 1e-9
            fits[w] = fit(t[keep], y[keep], f_guess, zeta_guess)
        return fit(t, y, f_guess, zeta_guess)

    conv.fit_damped_sine = fit_windows
    r = conv.decay(l0, seed, 0.5, False, 8.0)
    r["f1_error_by_window"] = {str(w): f / r["f1_linear_hz"] - 1 for w, (f, _z) in fits.items()}
    r["damping_ratio_by_window"] = {str(w): z for w, (_f, z) in fits.items()}
    rows.append(r)
    print(l0, seed, {w: "%+.3f %%" % (100 * e) for w, e in r["f1_error_by_window"].items()}, flush=True)
json.dump({"experiment": "decay-window", "commit": conv.source_commit(), "rows": rows}, open(out, "w"), indent=1,
          default=float)
