"""The force noise of the reference forced case under each candidate option, with its cost in f1 (2D, NumPy).

Every lever on the pressure noise measured so far also moves something else (docs/accuracy.md), and one
5-s run of a forced case scatters by about 10 % in its noise and 5 % in its peak from run to run.  So
each option here is run with three seeds of the initial jitter, long enough for the peak to settle:

* forced sway at the reference amplitude, A = 0.015 m, 1.2 Hz, 10 s (l0 = 0.01, dt = 5e-4 s): the peak
  force (analysis.peaks), the raw force noise (rms of the wall force minus its 4 f low-pass, and the
  same of the momentum-balance force), the mean CG iterations per step;
* free decay from a 0.05 rad tilt, 8 s: f1 against linear theory and the damping ratio
  (benchmarks.convergence.decay).

  python -m benchmarks.noise             # ~30 min on 2 cores
  python -m benchmarks.noise --options defaults ecs

Writes benchmarks/results/noise-options.json (each run's row and the table) and prints the table.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time

import numpy as np

from benchmarks.convergence import CYL, ROOT, _cfg, _run, decay, run_tasks

# name -> numerics overrides (sound_speed 65.87 sqrt(g h) is c = 100 m/s in the half-full cylinder)
OPTIONS = {
    "defaults": {},
    "ecs": {"ppe_source": "ecs"},
    "gamma_0.03": {"gamma": 0.03},
    "shifting_0.2": {"shifting_coefficient": 0.2},
    "sound_speed_66": {"sound_speed": 65.87},
    "sound_speed_66_shifting_0.2": {"sound_speed": 65.87, "shifting_coefficient": 0.2},
}
SEEDS = (12345, 1, 2)


def forced(option, seed, t_end=10.0):
    from analysis.peaks import lowpass, peak_force
    cfg = _cfg(CYL, {"spacing": 0.01, "dt": 5e-4, "t_end": t_end, "seed": seed, **OPTIONS[option]},
               {"amplitude": 0.015, "frequency": 1.2}, False)
    sim, a, wall, err = _run(cfg)
    t = a["time"]
    row = {"kind": "forced", "option": option, "seed": seed, "wall_s": wall, "error": err,
           "cg_iterations": float(np.mean(a["cg_iterations"]))}
    for key, name in (("force", "wall"), ("force_momentum", "momentum")):
        fy = a[key][:, 1]
        row[f"peak_{name}_n"] = peak_force(t, fy, 1.2)
        row[f"noise_{name}_n"] = float(np.sqrt(np.mean((fy - lowpass(t, fy, 4 * 1.2)) ** 2)))
    return row


def free_decay(option, seed):
    import benchmarks.convergence as conv
    orig = conv._cfg

    def with_option(tank, numerics, excitation, old, interval=0.005):
        return orig(tank, {**numerics, **OPTIONS[option]}, excitation, old, interval)

    conv._cfg = with_option
    try:
        r = decay(0.01, seed, 0.5, False, 8.0)
    finally:
        conv._cfg = orig
    return {"kind": "decay", "option": option, "seed": seed, "f1_error": r["f1_error"],
            "damping_ratio": r["damping_ratio"], "wall_s": r["wall_s"], "error": r["error"]}


def one(task):
    fn, kwargs = task
    try:
        return {"forced": forced, "decay": free_decay}[fn](**kwargs)
    except Exception as exc:   # noqa: BLE001 -- a failed run is a result too
        return {"kind": fn, **kwargs, "error": f"{type(exc).__name__}: {exc}"}


def summarise(rows, options) -> str:
    def pick(kind, option, key):
        v = [r.get(key) for r in rows if r["kind"] == kind and r["option"] == option]
        return np.array([x if x is not None else np.nan for x in v], float)

    out = ["| option | noise (wall) [N] | noise / peak | peak [N] (seeds) | noise (momentum) [N] | CG iterations | "
           "f1 error (seeds) | damping ratio |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for o in options:
        nw, pk, nm = pick("forced", o, "noise_wall_n"), pick("forced", o, "peak_wall_n"), pick("forced", o, "noise_momentum_n")
        cg, f1, z = pick("forced", o, "cg_iterations"), pick("decay", o, "f1_error"), pick("decay", o, "damping_ratio")
        seeds = " / ".join(f"{x:.1f}" for x in pk)
        f1s = " / ".join(f"{100 * x:+.2f}" for x in f1)
        out.append(f"| {o} | {np.mean(nw):.1f} ({' / '.join(f'{x:.1f}' for x in nw)}) | {100 * np.mean(nw / pk):.1f} % | "
                   f"{np.mean(pk):.1f} ({seeds}) | {np.mean(nm):.1f} | {np.mean(cg):.1f} | {f1s} % | "
                   f"{100 * np.mean(z):.2f} % |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--options", nargs="+", default=list(OPTIONS), choices=list(OPTIONS))
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    tasks = [("forced", {"option": o, "seed": s}) for o in args.options for s in SEEDS]
    tasks += [("decay", {"option": o, "seed": s}) for o in args.options for s in SEEDS]
    rows = run_tasks(tasks, args.jobs, one)
    table = summarise(rows, args.options)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    path = ROOT / "benchmarks" / "results" / "noise-options.json"
    path.write_text(json.dumps({"benchmark": "noise", "commit": commit, "date": time.strftime("%Y-%m-%d"),
                                "options": {o: OPTIONS[o] for o in args.options}, "rows": rows, "table": table},
                               indent=1, default=float))
    print("\n" + table + f"\n\nwrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
