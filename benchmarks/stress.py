"""Numerical stability of the MPS solver: long runs at resonance and other hard cases (2D cylinder).

Cases (full mode / --quick):

* resonance      : f = 1.2 Hz, A = 0.015 m, >= 100 periods (quick: 8)
* amplitude x2/x3: A = 0.030 / 0.045 m at 1.2 Hz
* fill 0.2 / 0.8 : at each fill's own linear f1 (analysis.linear)
* dt ladder      : dt = 2 and 4 times the base step at 1.2 Hz (up to and past the stability limit)
* coarse / fine  : l0 = 0.03 / 0.0075 m (quick: 0.03 / 0.0125)
* wall_clearance_0: the hard wall at the tank surface (0 l0, the solver's default)

The base step is dt = K l0 at the base spacing (l0 = 0.01, quick: 0.02), K the defaults' own ratio
(numerics.dt / numerics.spacing, 0.1 s/m since 2026-12-24: 1e-3 s, quick 2e-3 s) unless --step-per-spacing gives
another K (0.05 is the reference paper's 5e-4 s at l0 = 0.01, the suite's base step before 2026-12-24, when the
ladder was 1e-3 / 2e-3 / 4e-3 s and the fine case took 2.5e-4 s); the fine case takes K times its own spacing, the
coarse one the base step.
Every case runs at a fixed step first (the Courant check stops a fixed step once u_max dt / l0 > courant_max);
where that stops a case, it runs again adaptive (``numerics.adaptive_dt``: dt is the largest step, cut to the
Courant limit as needed), as <case>_adaptive.

For each: ran to the end?; deepest wall penetration (max over the samples of the
max signed distance phi of the fluid particles, via an on_sample callback on the
Simulation: ``sim.scene.signed_distance(sim.pos)``; negative = all inside; the initial
lattice is reported apart as initial_max_phi_l0; with wall_clearance c the hard wall
should keep it at or below -c l0 after each step); particles
lost (phi > 0 at the last sample); pressure noise (std of the bottom wall probe's
pressure about its moving average over 0.1 of a period, in Pa and relative to rho g
depth); energy drift (mechanical energy KE + rho g sum(z) - E_rest per length, the
mean over the last quarter against the mean over the second quarter of the run,
relative to the latter: a trend indicator for the long runs, meaningless for short
runs that are still growing to resonance); peak force (skipping min(3, periods - 2)
periods); on failure the time and cause of solver.InstabilityError.

  python -m benchmarks.stress --quick     # ~2 min on 2 cores
  python -m benchmarks.stress --cases resonance   # one case (full mode: the 100 periods, ~10-15 min)
  python -m benchmarks.stress             # full: ~2-4 h on 2 cores (100 periods = 83 s simulated
                                                       # per case, 1.5-5 s wall per simulated s)

Writes benchmarks/results/stress-<host>.json and docs/stress-<host>.png (the JSON says which mode); with
--cases, stress-<host>-<mode>-<cases>.json and .png, so a partial run does not replace the whole one.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from analysis.linear import natural_frequencies
from analysis.peaks import peak_force
from benchmarks.accuracy import base_table, host_tag
from benchmarks.convergence import source_commit
from solver import InstabilityError, Simulation, config_from_dict, make_backend, run

ROOT = Path(__file__).resolve().parent.parent


def moving_average(x, n):
    n = max(1, int(n))
    if x.size < n:
        return np.full_like(x, np.nanmean(x))
    k = np.ones(n) / n
    return np.convolve(x, k, mode="same")


def run_stress(name, table, backend_name):
    cfg = config_from_dict(table)
    sim = Simulation(cfg, make_backend(backend_name, quiet=True))
    xp = sim.xp
    track = {"phi_max": [], "energy": []}
    g, m = sim.g, sim.mass
    d = sim.dim

    def on_sample(series):
        phi = sim.scene.signed_distance(sim.pos, xp)
        track["phi_max"].append(float(phi.max()))
        z = sim.pos[:, d - 1]
        track["energy"].append(0.5 * m * float(xp.sum(sim.vel * sim.vel)) + m * g * float(xp.sum(z)))

    phi0 = float(sim.scene.signed_distance(sim.pos, xp).max())   # the initial lattice (not counted)
    t0 = time.perf_counter()
    err = None
    try:
        series = run(sim, on_sample=lambda sim_, s: on_sample(s))
    except InstabilityError as exc:
        series, err = exc.series, exc
    wall = time.perf_counter() - t0
    a = series.arrays() if series is not None else {}
    t = a.get("time", np.zeros(1))
    e = cfg.excitation
    period = 1.0 / e.frequency
    phi = np.asarray(track["phi_max"])
    lost = int((np.asarray(sim.scene.signed_distance(sim.pos, xp)) > 0).sum())
    noise = noise_rel = float("nan")
    if "probe_pressure" in a and len(t) > 10:
        p = a["probe_pressure"][:, 0]
        dt_s = float(np.median(np.diff(t)))
        win = max(3, int(round(0.1 * period / dt_s)))
        resid = (p - moving_average(p, win))[win:-win]
        if resid.size:
            noise = float(np.std(resid))
            noise_rel = noise / (sim.rho * g * sim.scene.fill_depth)
    en = np.asarray(track["energy"])
    en = en - en[0] if en.size else en    # relative to the first sample after t = 0
    drift = float("nan")
    if en.size >= 8:
        q = en.size // 4
        mid, late = en[q:2 * q].mean(), en[-q:].mean()
        ref = max(abs(mid), 1e-12)
        drift = float((late - mid) / ref)
    skip = int(min(3, max(1, cfg.numerics.t_end * e.frequency - 2)))
    pk = peak_force(t, a["force"][:, 1], e.frequency, skip_periods=skip) if "force" in a and len(t) > 4 \
        else float("nan")
    row = {"case": name, "spacing": cfg.numerics.spacing, "dt": cfg.numerics.dt, "fill": cfg.tank.fill,
           "frequency": e.frequency, "amplitude": e.amplitude, "wall_clearance": cfg.numerics.wall_clearance,
           "t_end": cfg.numerics.t_end, "periods": cfg.numerics.t_end / period, "n_fluid": int(sim.nf),
           "completed": err is None, "simulated": float(t[-1]) if len(t) else 0.0,
           "failure_time": err.time if err else None, "failure_cause": err.cause if err else None,
           "stopped_by": None if err is None else ("courant_check" if "Courant" in err.cause else "instability"),
           "adaptive_dt": cfg.numerics.adaptive_dt,
           "min_dt": float(np.min(a["dt"])) if "dt" in a and len(a["dt"]) else float("nan"),
           "max_penetration_m": float(phi.max()) if phi.size else float("nan"),
           "max_penetration_l0": float(phi.max() / cfg.numerics.spacing) if phi.size else float("nan"),
           "initial_max_phi_l0": phi0 / cfg.numerics.spacing, "peak_skip_periods": skip,
           "particles_lost": lost, "pressure_noise_pa": noise, "pressure_noise_rel": noise_rel,
           "energy_drift": drift, "peak_force_n": pk, "wall_s": wall}
    print(f"{name:<18} l0={row['spacing']:<6g} dt={row['dt']:<6g} fill={row['fill']:<4g} f={row['frequency']:<6.4g} "
          f"A={row['amplitude']:<6g} {'ok  ' if row['completed'] else 'FAIL'} t={row['simulated']:7.2f} s  "
          f"pen={row['max_penetration_l0']:+.3f} l0  lost={lost}  noise={noise:8.1f} Pa ({100 * noise_rel:.1f} %)  "
          f"E drift={drift:+.3f}  peak={pk:7.1f} N  wall={wall:6.1f} s"
          + ("" if err is None else f"\n{'':<18} -> {err.cause} at t = {err.time:.3f} s"), flush=True)
    return row, t, a


def stress_cases(quick: bool, k_step: float, wall_clearance: float = 0.0, overrides=()) -> list:
    """The suite's cases as (name, configuration table): the base step k_step times the base spacing (0.01 m,
    quick 0.02 m), the dt ladder at 2 and 4 times it, the fine case at k_step times its own spacing, the coarse
    one at the base step; ``overrides`` are (TABLE.KEY, value) pairs applied to every case."""
    q, wc = quick, wall_clearance
    base_l0 = 0.02 if q else 0.01
    base_dt = round(k_step * base_l0, 12)
    periods_long = 8 if q else 100
    periods = 4 if q else 30
    f_res = 1.2
    cases = []

    def add(name, sp=base_l0, dt=base_dt, n_periods=periods, f=f_res, amp=0.015, fill=0.5, clearance=wc):
        tab = base_table(sp, dt, n_periods / f, clearance, excitation={"amplitude": amp, "frequency": f},
                         tank={"fill": fill})
        tab["output"]["interval"] = max(0.01, dt)
        tab["numerics"]["adaptive_dt"] = False   # the fixed step first (the solver's default is adaptive)
        for key, value in overrides:
            table, _, leaf = key.partition(".")
            tab.setdefault(table, {})[leaf] = value
        cases.append((name, tab))

    add("resonance", n_periods=periods_long)
    add("amplitude_x2", amp=0.030)
    add("amplitude_x3", amp=0.045)
    for fill in (0.2, 0.8):
        f1 = float(natural_frequencies({"tank": {"fill": fill}}, 1)[0])
        add(f"fill_{fill}", fill=fill, f=round(f1, 4))
    for factor in (2, 4):
        dt = round(factor * base_dt, 12)
        add(f"dt_{dt:g}", dt=dt)
    add("coarse", sp=0.03)
    fine = 0.0125 if q else 0.0075
    add("fine", sp=fine, dt=round(k_step * fine, 12), n_periods=2 if q else periods)
    add("wall_clearance_0", clearance=0.0)
    return cases


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="short runs (about 2 min on 2 cores)")
    ap.add_argument("--backend", default="numpy")
    ap.add_argument("--wall-clearance", type=float, default=0.0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    ap.add_argument("--docs", default=str(ROOT / "docs"))
    ap.add_argument("--set", action="append", default=[], metavar="TABLE.KEY=VALUE",
                    help="override a configuration key in every case (a TOML value), e.g. numerics.boundary_model='\"density_only\"'")
    ap.add_argument("--cases", nargs="+", metavar="NAME", help="run only these cases (names as in the table)")
    ap.add_argument("--step-per-spacing", type=float, default=None, metavar="K",
                    help="every case's step dt = K l0 [s/m] (default: the defaults' numerics.dt / numerics.spacing)")
    args = ap.parse_args(argv)
    from benchmarks.convergence import defaults_step_per_spacing
    k_step = args.step_per_spacing if args.step_per_spacing is not None else defaults_step_per_spacing()
    if not k_step > 0:
        ap.error(f"--step-per-spacing must be > 0, got {k_step:g}")
    from sweepfiles.jobfile import JobError, parse_override
    try:   # TABLE.KEY=VALUE, VALUE as TOML or a bare string (as `sweepmps run --set`)
        overrides = [parse_override(item) for item in args.set]
    except JobError as exc:
        ap.error(str(exc))
    commit = source_commit()   # at the start: a long run outlives the commits made meanwhile
    q = args.quick
    cases = stress_cases(q, k_step, args.wall_clearance, overrides)
    suffix = ""
    if args.cases:
        known = [name for name, _ in cases]
        unknown = [c for c in args.cases if c not in known]
        if unknown:
            ap.error(f"unknown case(s) {', '.join(unknown)}; the cases are {', '.join(known)}")
        cases = [(name, tab) for name, tab in cases if name in args.cases]
        suffix = f"-{'quick' if q else 'full'}-{'-'.join(args.cases)}"
    be = make_backend(args.backend, quiet=True)
    tag = host_tag(be)
    rows, traces = [], {}
    for name, tab in cases:
        row, t, a = run_stress(name, tab, args.backend)
        rows.append(row)
        if row["stopped_by"] == "courant_check" and not tab["numerics"].get("adaptive_dt", False):
            # the same step as the largest of an adaptive one (where the fixed step never reaches the Courant
            # limit the adaptive run is the same run, so it is made only where the fixed one stopped; since the
            # defaults' step became 0.1 l0 the violent amplitudes reach the limit too, not only the dt ladder)
            adaptive = {**tab, "numerics": {**tab["numerics"], "adaptive_dt": True}}
            rows.append(run_stress(f"{name}_adaptive", adaptive, args.backend)[0])
        if name in ("resonance", "amplitude_x3", "wall_clearance_0") and "force" in a:
            traces[name] = (t, a["force"][:, 1])
    result = {"benchmark": "stress", "mode": "quick" if q else "full", "commit": commit,
              "date": time.strftime("%Y-%m-%d"), "host": tag, "machine": platform.platform(),
              "cpu_count": os.cpu_count(), "backend": args.backend, "wall_clearance": args.wall_clearance, "overrides": args.set,
              "step_per_spacing": k_step,
              "cases": rows}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"stress-{tag}{suffix}.json"
    path.write_text(json.dumps(result, indent=1, default=float))
    print(f"wrote {path}")
    n_fail = sum(not r["completed"] for r in rows)
    n_check = sum(r["stopped_by"] == "courant_check" for r in rows)
    print(f"{len(rows) - n_fail} of {len(rows)} cases ran to the end; {n_check} stopped on the Courant check "
          f"(a fixed step past the limit), {n_fail - n_check} on an instability")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, 1, figsize=(7, 6))
        for name, (t, f) in traces.items():
            axes[0].plot(t, f, lw=0.7, label=name)
        axes[0].set_xlabel("time [s]")
        axes[0].set_ylabel("F_y [N]")
        if traces:
            axes[0].legend(fontsize=7)
        axes[0].grid(alpha=0.3)
        names = [r["case"] for r in rows]
        pen = [r["max_penetration_l0"] for r in rows]
        cols = ["C2" if r["completed"] else "C3" for r in rows]
        axes[1].bar(range(len(rows)), pen, color=cols)
        axes[1].set_xticks(range(len(rows)), names, rotation=45, ha="right", fontsize=7)
        axes[1].set_ylabel("max phi of fluid [l0]\n(green ran to end, red stopped)")
        axes[1].axhline(0, color="k", lw=0.6)
        axes[1].grid(alpha=0.3)
        fig.suptitle(f"stress ({'quick' if q else 'full'}), {args.backend} on {tag}", fontsize=9)
        fig.tight_layout()
        Path(args.docs).mkdir(parents=True, exist_ok=True)
        png = Path(args.docs) / f"stress-{tag}{suffix}.png"
        fig.savefig(png, dpi=110)
        print(f"wrote {png}")
    except Exception as exc:   # noqa: BLE001
        print(f"no figure: {exc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
