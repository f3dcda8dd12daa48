"""A rolling box against linear theory (2D, NumPy backend): the lateral force in both frames.

A 2D box 0.4 m long and 0.3 m high, half full (0.15 m deep, f1 = 1.270 Hz), rolled theta_0 = 0.02 rad
about a centre of rotation, ramped over 3 periods, for 8 s.  The sine and cosine components of the
lateral force at the forcing frequency are fitted from t = 3/f + 1 s, with a free oscillation near f1
beside them, and the sine component is compared with
:func:`analysis.linear.roll_force_amplitude`: inertial frame (``force_inertial``) and tank frame
(``force``).

* ``bottom``: the middle of the bottom (0, 0) at 0.8, 1.0 and 1.6 Hz, l0 = 0.01 and 0.0125
  (tests/test_motion.py runs the 0.8 Hz, l0 = 0.01 row);
* ``surface``: the middle of the free surface (0, 0.15) at 0.7, 0.9, 1.6 and 2.0 Hz, l0 = 0.01,
  where the rigid and the sloshing parts of the inertial force nearly cancel.

  python -m benchmarks.roll [--jobs 2]        # about 4 min on 2 cores

Writes benchmarks/results/roll.json and prints a markdown table (docs/validation.md).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BOX = {"shape": "box", "length": 0.4, "height": 0.3, "fill": 0.5}
THETA = 0.02
CENTRES = {"bottom": (0.0, 0.0), "surface": (0.0, 0.15)}


def one(task):
    from analysis.linear import natural_frequencies, roll_force_amplitude
    from analysis.peaks import harmonic_components
    from solver import Simulation, config_from_dict, make_backend, run

    centre_name, f, spacing = task
    centre = list(CENTRES[centre_name])
    cfg = config_from_dict({"tank": BOX,
                            "excitation": {"amplitude": 0.0, "frequency": f, "roll_amplitude": THETA,
                                           "ramp_periods": 3.0, "rotation_centre": centre},
                            "numerics": {"dimension": 2, "spacing": spacing, "dt": 0.05 * spacing, "t_end": 8.0},
                            "output": {"interval": 0.005}})
    t0 = time.perf_counter()
    a = run(Simulation(cfg, make_backend("numpy", quiet=True))).arrays()
    f1 = float(natural_frequencies({"tank": BOX}, 1, antisymmetric_only=True)[0])
    row = {"centre": centre_name, "rotation_centre": centre, "frequency": f, "spacing": spacing, "theta": THETA,
           "wall_s": time.perf_counter() - t0}
    for key, frame in (("force_inertial", "inertial"), ("force", "tank")):
        s, c = harmonic_components(a["time"], a[key][:, 1], f, f1, t_start=3 / f + 1)
        theory = roll_force_amplitude({"tank": BOX}, f, THETA, centre=centre, frame=frame, signed=True)
        row[frame] = {"sin_n": s, "cos_n": c, "theory_n": theory, "error": s / theory - 1}
    return row


def table(rows) -> str:
    out = ["| centre | f [Hz] | l0 [m] | inertial F_y: solver / theory [N] | error | tank F_y: solver / theory [N] | error |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        i, k = r["inertial"], r["tank"]
        out.append(f"| {r['centre']} | {r['frequency']:g} | {r['spacing']:g} | {i['sin_n']:+.3f} / {i['theory_n']:+.3f} | "
                   f"{100 * i['error']:+.1f} % | {k['sin_n']:+.3f} / {k['theory_n']:+.3f} | {100 * k['error']:+.1f} % |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    tasks = [("bottom", f, s) for s in (0.01, 0.0125) for f in (0.8, 1.0, 1.6)]
    tasks += [("surface", f, 0.01) for f in (0.7, 0.9, 1.6, 2.0)]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(one, tasks))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    text = table(rows)
    path = ROOT / "benchmarks" / "results" / "roll.json"
    path.write_text(json.dumps({"benchmark": "roll", "commit": commit, "date": time.strftime("%Y-%m-%d"),
                                "rows": rows, "table": text}, indent=1))
    print(text + f"\n\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
