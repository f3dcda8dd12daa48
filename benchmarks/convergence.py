"""The accuracy targets of a convergent MPS, measured (2D, NumPy backend): free decay, rest, forced sway.

Runs the solver directly on the 2D half-full horizontal cylinder (D = 0.47 m) unless said:

* free decay from a 0.05 rad tilt on a spacing ladder (dt = 0.05 l0) and over three seeds of the
  initial jitter at l0 = 0.01: f1 and the damping ratio zeta from a damped-sine fit of the liquid's
  centre of mass, against linear theory (analysis.linear); the fitted order of the f1 error;
* free decay at fills 0.2 and 0.8 (l0 = 0.01): the resonance against linear theory;
* at rest for 1 s, cylinder and box (l0 = 0.01): mass against rho V, vertical wall-pressure force
  and momentum-balance force against rho g V, lateral force, bottom pressure, rms speed against
  0.01 sqrt(g h);
* small-amplitude forced sway (A = 5 mm, ramped over 3 periods, l0 = 0.01) at 0.8, 1.0, 1.5 Hz: the force
  amplitude at the forcing frequency over the second half of the run (least squares with the free
  oscillation at f1 beside it)
  against ``sweepmps theory``;
* forced sway at the reference amplitude (A = 0.015 m, 1.2 Hz): peak force (analysis.peaks) on a
  spacing ladder and over three seeds at l0 = 0.01, and the raw force noise (rms of raw minus its
  4 f low-pass) relative to the peak.

``--old`` runs the defaults before the accuracy work instead (min_pressure gradient, no shifting,
P = 0 on the surface particles, lattice walls, plain wall rows, walls at rest in the divergence, eq. 4 pair
reading of the wall force; the particle mass from the exact volume in both).

The step: every run of the current defaults takes their ratio dt = 0.1 l0 (1e-3 s at l0 = 0.01; since
2026-12-24, with the walls moving by the body force in the divergence); ``--old`` runs keep each study's own
step as written below (5e-4 s, or 0.05 l0), ``--dt-per-spacing K`` gives every run dt = K l0, and
``--set dt=...`` one step for all.

  python -m benchmarks.convergence --quick [--old]   # ~8 min each on 2 cores
  python -m benchmarks.convergence [--old]           # l0 down to 0.005: ~1 h on 2 cores
  python -m benchmarks.convergence --tilts           # f1 against the starting tilt: ~10 min on 2 cores
  python -m benchmarks.convergence --fine            # l0 = 0.0075 and 0.005 at dt = 5e-4 s: ~15 min on 2 cores
  python -m benchmarks.convergence --ensemble        # f1 over 4 seeds per l0 (0.02 ... 0.005), and perturbed runs: ~20 min
  python -m benchmarks.convergence --sway-ensemble [--spacing 0.0075]  # the small forced sway at 0.8 / 1.0 / 1.5 Hz
                                                     # over 3 seeds: ~8 min (l0 = 0.01), ~20 min (0.0075)
  python -m benchmarks.convergence --fill-ensemble   # f1 at fills 0.2 and 0.8 over 4 seeds, l0 = 0.01 / 0.0075: ~15 min
  python -m benchmarks.convergence --rest-long       # at rest for 10 s, cylinder and box, two l0, two surface pressures: ~8 min
  python -m benchmarks.convergence --tilt-ensemble   # f1 against the tilt over 4 seeds, l0 = 0.01 / 0.0075: ~12 min

``--set KEY=VALUE`` (repeatable) runs any study with numerics options over the defaults (or over ``--old``):
  python -m benchmarks.convergence --ensemble --set velocity_filter=0.05 --set velocity_filter_scope=near_surface
``--dt-per-spacing K`` gives every run of a study the step dt = K l0 (K in s/m; 0.1 is 1e-3 s at l0 = 0.01):
  python -m benchmarks.convergence --ensemble --dt-per-spacing 0.1    # ~12 min on 2 cores

Writes benchmarks/results/convergence-<new|old>[-<mode>][-set-KEY-VALUE...][-dt-K-l0].json (-quick, -fine, -tilts, -ensemble, -sway-ensemble[-l0-<l0>]
[-f-<f>...], -fill-ensemble, -tilt-ensemble, -rest-long) and prints a markdown table.
``--tilts``: the free decay from 0.025 / 0.05 / 0.1 rad at l0 = 0.01 (seed 12345), from 0.025 rad at
0.007 and 0.005 and with seeds 1 and 2, and f1 extrapolated to zero tilt in tilt^2 through 0.025 and
0.05 rad (the 0.05 rad rows of the ladder come from the full run's JSON, if there).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit

ROOT = Path(__file__).resolve().parent.parent

G = 9.81
CYL = {"shape": "horizontal_cylinder", "diameter": 0.47, "length": 0.94, "fill": 0.5}
BOX = {"shape": "box", "length": 0.4, "height": 0.3, "fill": 0.5}
OLD = {"numerics": {"gradient_model": "min_pressure", "shifting": "none", "surface_pressure": "zero",
                    "surface_blend": 0.0, "laplacian_normalisation": "lattice",
                    "wall_layout": "lattice", "wall_rows": "plain", "density_relaxation_time": 0.0,
                    "divergence_wall_velocity": "rest",
                    "divergence_positions": "predicted"},
       "output": {"wall_force": "pair_reaction"}}


SET_ENV = "SWEEPMPS_BENCH_NUMERICS"   # --set's numerics overrides, as JSON (the pool's workers inherit it)


DT_ENV = "SWEEPMPS_BENCH_DT_PER_SPACING"   # --dt-per-spacing's K [s/m] (the pool's workers inherit it)


def numerics_set() -> dict:
    """The numerics overrides of ``--set KEY=VALUE`` (empty without): applied to every run, after ``--old``."""
    return json.loads(os.environ.get(SET_ENV, "{}"))


def dt_per_spacing() -> float | None:
    """``--dt-per-spacing``'s K [s/m]: every run's step is then dt = K l0 (None without)."""
    value = os.environ.get(DT_ENV)
    return float(value) if value else None


def _cfg(tank, numerics, excitation, old, interval=0.005):
    from solver import config_from_dict
    table = {"tank": tank, "excitation": {"amplitude": 0.0, **excitation},
             "numerics": {"dimension": 2, **numerics}, "output": {"interval": interval}}
    if old:
        table["numerics"].update(OLD["numerics"])
        table["output"].update(OLD["output"])
    table["numerics"].update(numerics_set())
    k = step_per_spacing(old)
    if k is not None:   # the spacing as the configuration has it (its default where the study gives none)
        table["numerics"]["dt"] = k * config_from_dict(table).numerics.spacing
    return config_from_dict(table)


def step_per_spacing(old: bool) -> float | None:
    """The ratio dt / l0 [s/m] every run of a study takes: ``--dt-per-spacing``'s K where given; else, for the
    current defaults, the defaults' own ratio (numerics.dt / numerics.spacing, 0.1: the walls moving with the
    body force are measured at it), unless ``--set dt=`` fixes the step; None (each study's own step, 5e-4 s or
    0.05 l0, the old defaults' practice) for ``--old``."""
    k = dt_per_spacing()
    if k is not None or old or "dt" in numerics_set():
        return k
    return defaults_step_per_spacing()


def defaults_step_per_spacing() -> float:
    """The defaults' own dt / l0 [s/m] (numerics.dt / numerics.spacing: 0.1 since 2026-12-24), the step rule of
    every benchmark that runs the current defaults at several spacings."""
    from solver.config import NumericsConfig
    return NumericsConfig().dt / NumericsConfig().spacing


def _run(cfg, on_sample=None):
    from solver import InstabilityError, Simulation, make_backend, run
    sim = Simulation(cfg, make_backend("numpy", quiet=True))
    t0 = time.perf_counter()
    err = None
    try:
        series = run(sim, on_sample=None if on_sample is None else (lambda sim_, s: on_sample(sim)))
    except InstabilityError as exc:
        series, err = exc.series, str(exc)
    return sim, series.arrays(), time.perf_counter() - t0, err


def _linear_f1(fill):
    from analysis.linear import natural_frequencies
    return float(natural_frequencies({"tank": {**CYL, "fill": fill}}, 1, antisymmetric_only=True)[0])


def fit_damped_sine(t, y, f_guess: float, zeta_guess: float = 0.02) -> tuple[float, float]:
    """(f [Hz], zeta) of a e^{-zeta 2 pi f t} cos(2 pi f t + phase) + offset fitted to the samples y(t): a free decay's
    frequency and damping ratio from its centre of mass (scipy's curve_fit from f_guess and zeta_guess; it raises
    where the fit fails)."""
    def damped(t, amp, zeta, f, ph, off):
        return amp * np.exp(-zeta * 2 * np.pi * f * t) * np.cos(2 * np.pi * f * t + ph) + off

    p, _ = curve_fit(damped, t, y, p0=[np.ptp(y) / 2, zeta_guess, f_guess, 0.0, 0.0], maxfev=20000)
    return float(p[2]), float(p[1])


def decay(spacing, seed, fill, old, t_end, tilt=0.05, dt=None, perturbation=0.0):
    """Free decay from a tilted surface: f1 and zeta from a damped-sine fit of the centre of mass.

    ``perturbation`` [m]: at the first sample every fluid position moves by that times a standard normal
    draw (its own seeded generator), to measure how far a rounding-sized change carries (``--ensemble``).
    """
    dt = 0.05 * spacing if dt is None else dt
    cfg = _cfg({**CYL, "fill": fill}, {"spacing": spacing, "dt": dt, "t_end": t_end, "seed": seed},
               {"initial_tilt": tilt}, old)
    yc = []

    def sample(s):
        if perturbation and not yc:
            s.pos = s.pos + perturbation * s.backend.asarray(np.random.default_rng(7).standard_normal(s.pos.shape))
        yc.append(float(s.pos[:, 0].mean()))

    sim, a, wall, err = _run(cfg, sample)
    y = np.array(yc)
    t = (np.arange(len(y)) + 1) * cfg.output.interval
    f_lin = _linear_f1(fill)

    try:
        f1, zeta = fit_damped_sine(t, y, f_lin)
    except Exception:   # noqa: BLE001 -- a failed fit is a result (nan)
        f1 = zeta = float("nan")
    return {"kind": "decay", "spacing": spacing, "seed": seed, "fill": fill, "tilt": tilt, "dt": cfg.numerics.dt,
            "perturbation_m": perturbation, "n_fluid": sim.nf, "f1_hz": f1,
            "f1_linear_hz": f_lin, "f1_error": f1 / f_lin - 1, "damping_ratio": zeta, "wall_s": wall,
            "steps": sim.steps, "ms_per_step": 1e3 * wall / max(sim.steps, 1), "error": err}


def rest(tank, old, spacing=0.01):
    cfg = _cfg(tank, {"spacing": spacing, "dt": 5e-4, "t_end": 1.0}, {}, old)
    sim, a, wall, err = _run(cfg)
    late = a["time"] > 0.6
    weight = 1000.0 * G * sim.scene.liquid_volume()
    probe = sim.particles.positions[np.asarray(sim.probe_index)[0]]
    p_ref = 1000.0 * G * (sim.scene.z_fill - probe[:, -1].mean())
    return {"kind": "rest", "tank": tank["shape"], "spacing": spacing, "mass_error": sim.liquid_mass / (1000.0 * sim.scene.liquid_volume()) - 1,
            "fz_wall_error": float(-a["force"][late, 2].mean() / weight - 1),
            "fz_momentum_error": float(-a["force_momentum"][late, 2].mean() / weight - 1),
            "fy_wall_over_weight": float(a["force"][late, 1].mean() / weight),
            "bottom_pressure_error": float(a["probe_pressure"][late, 0].mean() / p_ref - 1),
            "rms_speed_over_sqrt_gh": float(math.sqrt(2 * a["kinetic_energy"][late].mean() / sim.liquid_mass)
                                            / math.sqrt(G * sim.scene.fill_depth)),
            "wall_s": wall, "error": err}


def rest_long(tank, old, spacing=0.01, t_end=10.0, surface_pressure=None):
    """The liquid left at rest for ``t_end``: its rms speed over sqrt(g h), second by second (does it settle?)."""
    extra = {} if surface_pressure is None else {"surface_pressure": surface_pressure}
    cfg = _cfg(tank, {"spacing": spacing, "dt": 5e-4, "t_end": t_end, **extra}, {}, old)
    sim, a, wall, err = _run(cfg)
    t = a["time"]
    speed2 = 2 * a["kinetic_energy"] / sim.liquid_mass / (G * sim.scene.fill_depth)
    per_second = [float(np.sqrt(speed2[(t > k) & (t <= k + 1)].mean())) for k in range(int(round(t_end)))]
    return {"kind": "rest_long", "tank": tank["shape"], "spacing": spacing, "surface_pressure": cfg.numerics.surface_pressure,
            "rms_speed_over_sqrt_gh_per_second": per_second, "wall_s": wall, "error": err}


def forced_small(frequency, old, t_end, spacing=0.01, seed=12345):
    from analysis.linear import force_amplitude
    amp = 0.005
    cfg = _cfg(CYL, {"spacing": spacing, "dt": 5e-4, "t_end": t_end, "seed": seed},
               {"amplitude": amp, "frequency": frequency, "ramp_periods": 3.0}, old)
    sim, a, wall, err = _run(cfg)
    from analysis.peaks import harmonic_amplitude
    measured = harmonic_amplitude(a["time"], a["force"][:, 1], frequency, _linear_f1(0.5), t_start=0.5 * t_end)
    theory = float(force_amplitude({"tank": CYL}, frequency, amp))
    return {"kind": "forced_small", "spacing": spacing, "seed": seed, "frequency": frequency, "amplitude": amp,
            "force_amplitude_n": measured,
            "linear_force_amplitude_n": theory, "force_error": measured / theory - 1, "wall_s": wall, "error": err}


def forced_reference(spacing, seed, old, t_end):
    from analysis.peaks import lowpass, peak_force
    cfg = _cfg(CYL, {"spacing": spacing, "dt": 0.05 * spacing, "t_end": t_end, "seed": seed},
               {"amplitude": 0.015, "frequency": 1.2}, old)
    sim, a, wall, err = _run(cfg)
    t, fy = a["time"], a["force"][:, 1]
    pk = peak_force(t, fy, 1.2) if len(t) > 10 else float("nan")
    noise = float(np.sqrt(np.mean((fy - lowpass(t, fy, 4 * 1.2)) ** 2))) if len(t) > 10 else float("nan")
    return {"kind": "forced_reference", "spacing": spacing, "seed": seed, "peak_force_n": pk,
            "noise_rms_n": noise, "noise_over_peak": noise / pk, "wall_s": wall,
            "ms_per_step": 1e3 * wall / max(sim.steps, 1), "error": err}


def one(task):
    name, kwargs = task
    try:
        return {**globals()[name](**kwargs), "task": name}
    except Exception as exc:   # noqa: BLE001 -- an unstable or failed run is a result too
        return {"kind": name, **{k: v for k, v in kwargs.items() if k != "old"}, "error": f"{type(exc).__name__}: {exc}"}


def fit_order(h, err):
    h, err = np.asarray(h, float), np.abs(np.asarray(err, float))
    ok = np.isfinite(err) & (err > 0)
    return float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0]) if ok.sum() >= 2 else float("nan")


def summarise(rows):
    pct = lambda v: f"{100 * v:+.2f} %" if v is not None and math.isfinite(v) else "-"  # noqa: E731
    out = []
    ladder = sorted((r for r in rows if r["kind"] == "decay" and r["seed"] == 12345 and r["fill"] == 0.5
                     and r.get("tilt", 0.05) == 0.05 and "f1_error" in r), key=lambda r: -r["spacing"])
    out.append("| l0 [m] | fluid particles | f1 error | damping ratio | ms per step |")
    out.append("| --- | --- | --- | --- | --- |")
    for r in ladder:
        out.append(f"| {r['spacing']:g} | {r['n_fluid']} | {pct(r['f1_error'])} | {100 * r['damping_ratio']:.2f} % | "
                   f"{r['ms_per_step']:.2f} |" + (f" stopped: {r['error'][:60]}" if r.get("error") else ""))
    order = fit_order([r["spacing"] for r in ladder], [r["f1_error"] for r in ladder])
    out.append(f"\nFitted order of |f1 error| in l0: {order:.2f}")
    seeds = [r for r in rows if r["kind"] == "decay" and r["spacing"] == 0.01 and r["fill"] == 0.5
             and r.get("tilt", 0.05) == 0.05 and "f1_error" in r]
    if seeds:
        e = np.array([r["f1_error"] for r in seeds])
        damping = ", ".join(f"{100 * r['damping_ratio']:.2f} %" for r in seeds)
        out.append(f"Three seeds at l0 = 0.01: f1 error {', '.join(pct(v) for v in e)}; spread {100 * np.ptp(e):.2f} %; "
                   f"damping {damping}")
    for r in rows:
        if r["kind"] == "decay" and r["fill"] != 0.5:
            out.append(f"Fill {r['fill']}: f1 {r['f1_hz']:.4f} Hz against {r['f1_linear_hz']:.4f} Hz ({pct(r['f1_error'])}), "
                       f"damping {100 * r['damping_ratio']:.2f} %")
    out.append("\n| at rest | mass vs rho V | Fz wall pressures | Fz momentum | Fy / weight | bottom pressure | rms speed / sqrt(g h) |")
    out.append("| --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        if r["kind"] == "rest" and "fz_wall_error" in r:
            out.append(f"| {r['tank']} | {pct(r['mass_error'])} | {pct(r['fz_wall_error'])} | {pct(r['fz_momentum_error'])} | "
                       f"{r['fy_wall_over_weight']:+.4f} | {pct(r['bottom_pressure_error'])} | {r['rms_speed_over_sqrt_gh']:.4f} |")
    out.append("\n| forced, A = 5 mm | f [Hz] | force amplitude [N] | linear theory [N] | error |")
    out.append("| --- | --- | --- | --- | --- |")
    for r in rows:
        if r["kind"] == "forced_small" and "force_error" in r:
            out.append(f"| | {r['frequency']:g} | {r['force_amplitude_n']:.2f} | {r['linear_force_amplitude_n']:.2f} | "
                       f"{pct(r['force_error'])} |")
    out.append("\n| forced, A = 15 mm, 1.2 Hz | l0 [m] | seed | peak [N] | noise rms [N] | noise / peak | ms per step |")
    out.append("| --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        if r["kind"] == "forced_reference" and "peak_force_n" in r:
            out.append(f"| | {r['spacing']:g} | {r['seed']} | {r['peak_force_n']:.1f} | {r['noise_rms_n']:.1f} | "
                       f"{100 * r['noise_over_peak']:.1f} % | {r['ms_per_step']:.2f} |"
                       + (f" stopped: {r['error'][:50]}" if r.get("error") else ""))
    pk = [r["peak_force_n"] for r in rows if r["kind"] == "forced_reference" and r.get("spacing") == 0.01
          and math.isfinite(r.get("peak_force_n", float("nan")))]
    if len(pk) > 1:
        out.append(f"\nPeak spread over seeds at l0 = 0.01: {100 * np.ptp(pk) / np.mean(pk):.1f} % of the mean")
    return "\n".join(out)


def summarise_tilts(rows, ladder_rows=()):
    """f1 error against the starting tilt, and its extrapolation to zero tilt in tilt^2."""
    pct = lambda v: f"{100 * v:+.2f} %" if v is not None and math.isfinite(v) else "-"  # noqa: E731
    rows = [r for r in list(rows) + list(ladder_rows) if r.get("kind") == "decay" and r.get("fill") == 0.5
            and "f1_error" in r]
    out = ["| l0 [m] | seed | tilt [rad] | f1 error | damping ratio |", "| --- | --- | --- | --- | --- |"]
    seen = set()
    for r in sorted(rows, key=lambda r: (-r["spacing"], r["seed"], r.get("tilt", 0.05))):
        key = (r["spacing"], r["seed"], r.get("tilt", 0.05))
        if key in seen:
            continue
        seen.add(key)
        out.append(f"| {r['spacing']:g} | {r['seed']} | {r.get('tilt', 0.05):g} | {pct(r['f1_error'])} | "
                   f"{100 * r['damping_ratio']:.2f} % |")
    by = {(r["spacing"], r["seed"], r.get("tilt", 0.05)): r["f1_error"] for r in rows}
    ext = []
    for sp in sorted({k[0] for k in by}, reverse=True):
        a, b = by.get((sp, 12345, 0.025)), by.get((sp, 12345, 0.05))
        if a is not None and b is not None:
            ext.append(f"l0 = {sp:g}: {pct((4 * a - b) / 3)}")
    if ext:
        out.append("\nf1 error extrapolated to zero tilt (in tilt^2, through 0.025 and 0.05 rad, seed 12345): " + "; ".join(ext))
    return "\n".join(out)


def run_tasks(tasks, jobs: int, worker=None) -> list:
    """Run tasks in a process pool through ``worker`` (default :func:`one`: (function name, kwargs)),
    printing each row as it comes."""
    rows = []
    with ProcessPoolExecutor(jobs) as pool:
        for r in pool.map(worker or one, tasks):
            rows.append(r)
            print(json.dumps(r, default=float), flush=True)
    return rows


def spacing_ladder_args(description: str, spacings, argv=None):
    """The command line of a benchmark over a ladder of spacings (benchmarks.dam_break, benchmarks.impact): ``--quick``
    runs the two coarsest only, ``--jobs`` sets the processes.  Returns (the arguments, the spacings to run, the
    commit the code runs at)."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--quick", action="store_true", help=f"l0 = {spacings[0]:g} and {spacings[1]:g} only")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    return args, tuple(spacings[:2] if args.quick else spacings), source_commit()


def source_commit() -> str:
    """The commit the code runs at, "+modified" where tracked files other than results (benchmarks/results and
    the figures in docs/, which a benchmark writes before a later one reads the commit) differ from it."""
    git = lambda *a: subprocess.run(["git", *a], capture_output=True, text=True, cwd=ROOT).stdout.strip()   # noqa: E731
    changed = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)benchmarks/results",
                  ":(exclude)docs/*.png")
    return git("rev-parse", "--short", "HEAD") + ("+modified" if changed else "")


START_COMMIT = None   # set by main() when the run starts: a long run outlives the commits made meanwhile


def write_result(label: str, rows: list, table: str) -> int:
    """benchmarks/results/convergence-<label>.json with the commit the run started at, and date; prints the table."""
    commit = START_COMMIT or source_commit()
    overrides = numerics_set()
    label += set_suffix()
    path = ROOT / "benchmarks" / "results" / f"convergence-{label}.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps({"benchmark": "convergence", "label": label, "commit": commit, "numerics_set": overrides,
                                "date": time.strftime("%Y-%m-%d"), "rows": rows, "table": table}, indent=1, default=float))
    print("\n" + table + f"\n\nwrote {path}")
    return 0


def summarise_fine(rows) -> str:
    lines = ["| l0 [m] | f1 error, fill 0.5 | f1 error, fill 0.8 | rms speed at rest / sqrt(g h), cylinder / box | "
             "Fz at rest (wall), cylinder / box | 1.5 Hz force against theory |",
             "| --- | --- | --- | --- | --- | --- |"]
    for s in sorted({r.get("spacing") for r in rows if r.get("spacing")}, reverse=True):
        def get(kind, key, **match):
            for r in rows:
                if r.get("kind") == kind and r.get("spacing") == s and all(r.get(k) == v for k, v in match.items()):
                    return r.get(key, float("nan"))
            return float("nan")
        lines.append(f"| {s:g} | {100 * get('decay', 'f1_error', fill=0.5):+.2f} % | {100 * get('decay', 'f1_error', fill=0.8):+.2f} % | "
                     f"{get('rest', 'rms_speed_over_sqrt_gh', tank='horizontal_cylinder'):.4f} / {get('rest', 'rms_speed_over_sqrt_gh', tank='box'):.4f} | "
                     f"{100 * get('rest', 'fz_wall_error', tank='horizontal_cylinder'):+.2f} / {100 * get('rest', 'fz_wall_error', tank='box'):+.2f} % | "
                     f"{100 * get('forced_small', 'force_error'):+.1f} % |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--old", action="store_true", help="the defaults before the accuracy work")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--tilts", action="store_true", help="f1 against the starting tilt (see above)")
    ap.add_argument("--fine", action="store_true", help="the l0 = 0.01 targets at 0.0075 and 0.005, dt = 5e-4 s")
    ap.add_argument("--ensemble", action="store_true", help="f1 and zeta over seeds at every spacing, dt = 5e-4 s, "
                    "and the l0 = 0.01 decay under rounding-sized perturbations")
    ap.add_argument("--sway-ensemble", action="store_true", help="the small forced sway (A = 5 mm, 0.8 / 1.0 / 1.5 Hz, "
                    "l0 = 0.01, 10 s) over three seeds")
    ap.add_argument("--spacing", type=float, default=0.01, help="l0 [m] of --sway-ensemble (default 0.01)")
    ap.add_argument("--frequencies", type=float, nargs="+", default=[0.8, 1.0, 1.5],
                    help="sway frequencies [Hz] of --sway-ensemble (default 0.8 1.0 1.5)")
    ap.add_argument("--rest-long", action="store_true", help="the liquid at rest for 10 s, cylinder and box, l0 = 0.01 "
                    "and 0.0075, surface pressure half_cell (default) and zero: the rms speed second by second")
    ap.add_argument("--tilt-ensemble", action="store_true", help="f1 against the starting tilt (0.025 / 0.1 rad; 0.05 from "
                    "--ensemble) over four seeds, l0 = 0.01 and 0.0075")
    ap.add_argument("--fill-ensemble", action="store_true", help="the resonance (free-decay f1) at fills 0.2 and 0.8 "
                    "over four seeds, l0 = 0.01 and 0.0075")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a numerics option for every run of the study (repeatable; e.g. velocity_filter=0.05); "
                         "the result's label gets -set-KEY-VALUE")
    ap.add_argument("--dt-per-spacing", type=float, metavar="K", help="every run's step dt = K l0 [s/m] instead of "
                    "the study's own (e.g. 0.1: 1e-3 s at l0 = 0.01); the result's label gets -dt-K-l0")
    args = ap.parse_args(argv)
    if args.dt_per_spacing is not None:
        if not args.dt_per_spacing > 0:
            ap.error(f"--dt-per-spacing: {args.dt_per_spacing:g} must be positive")
        if any(item.split("=", 1)[0].strip() == "dt" for item in args.set):
            ap.error("--dt-per-spacing and --set dt=... both set the step; give one")
        os.environ[DT_ENV] = repr(args.dt_per_spacing)
    if args.set:
        from sweepfiles.jobfile import JobError, parse_override
        from solver import ConfigError, config_from_dict
        try:   # VALUE as TOML or a bare string, as `sweepmps run --set numerics.KEY=VALUE`
            overrides = dict(parse_override(f"numerics.{item}") for item in args.set)
            overrides = {k.split(".", 1)[1]: v for k, v in overrides.items()}
            config_from_dict({"numerics": {"dimension": 2, **overrides}})
        except (JobError, ConfigError) as exc:
            ap.error(str(exc))
        os.environ[SET_ENV] = json.dumps(overrides)
    global START_COMMIT
    START_COMMIT = source_commit()
    old = args.old
    if args.ensemble:
        return ensemble_study(args.jobs, old)
    if args.fill_ensemble:
        return fill_ensemble_study(args.jobs, old)
    if args.tilt_ensemble:
        return tilt_ensemble_study(args.jobs, old)
    if args.rest_long:
        return rest_long_study(args.jobs, old)
    if args.sway_ensemble:
        return sway_ensemble_study(args.jobs, old, args.spacing, tuple(args.frequencies))
    if args.tilts:
        return tilt_study(args.jobs, old)
    if args.fine:
        return fine_study(args.jobs, old)
    if args.quick:
        spacings, decay_end, forced_end, ref_spacings = [0.02, 0.015, 0.0125, 0.01], 8.0, 8.0, [0.02, 0.01]
    else:
        spacings, decay_end, forced_end, ref_spacings = [0.02, 0.0125, 0.01, 0.007, 0.005], 8.0, 10.0, \
            [0.02, 0.0125, 0.01, 0.007]
    tasks = [("decay", {"spacing": s, "seed": 12345, "fill": 0.5, "old": old, "t_end": decay_end}) for s in spacings]
    tasks += [("decay", {"spacing": 0.01, "seed": k, "fill": 0.5, "old": old, "t_end": decay_end}) for k in (1, 2)]
    tasks += [("decay", {"spacing": 0.01, "seed": 12345, "fill": f, "old": old, "t_end": decay_end}) for f in (0.2, 0.8)]
    tasks += [("rest", {"tank": t, "old": old}) for t in (CYL, BOX)]
    tasks += [("forced_small", {"frequency": f, "old": old, "t_end": forced_end}) for f in (0.8, 1.0, 1.5)]
    tasks += [("forced_reference", {"spacing": s, "seed": 12345, "old": old, "t_end": forced_end}) for s in ref_spacings]
    tasks += [("forced_reference", {"spacing": 0.01, "seed": k, "old": old, "t_end": forced_end}) for k in (1, 2)]
    tasks.sort(key=lambda t: t[1].get("spacing", 0.01))     # the longest first
    rows = run_tasks(tasks, args.jobs)
    return write_result(("old" if old else "new") + ("-quick" if args.quick else ""), rows, summarise(rows))


def fine_study(jobs: int, old: bool) -> int:
    """The targets that l0 = 0.01 misses or just meets, at l0 = 0.0075 and 0.005 with the reference step
    dt = 5e-4 s (gamma acts per step, so the step is kept, not scaled with l0): free decay at fills 0.5
    and 0.8, rest in the cylinder and the box, small forced sway at 1.5 Hz."""
    tasks = []
    for s in (0.0075, 0.005):
        tasks += [("decay", {"spacing": s, "seed": 12345, "fill": f, "old": old, "t_end": 8.0, "dt": 5e-4}) for f in (0.5, 0.8)]
        tasks += [("rest", {"tank": t, "old": old, "spacing": s}) for t in (CYL, BOX)]
        tasks += [("forced_small", {"frequency": 1.5, "old": old, "t_end": 10.0, "spacing": s})]
    tasks.sort(key=lambda t: t[1]["spacing"])
    rows = run_tasks(tasks, jobs)
    table = summarise_fine(rows)
    label = ("old" if old else "new") + "-fine"
    return write_result(label, rows, table)


ENSEMBLE_SPACINGS = (0.02, 0.015, 0.01, 0.0075, 0.005)
ENSEMBLE_SEEDS = (12345, 1, 2, 3)
PERTURBATIONS = (1e-12, 1e-9, 1e-6)   # [m]


def ensemble_study(jobs: int, old: bool) -> int:
    """The free decay's f1 and zeta as distributions: four seeds at every spacing (dt = 5e-4 s, 8 s,
    tilt 0.05 rad), and at l0 = 0.01 seed 12345 with every fluid position moved by 1e-12, 1e-9 and
    1e-6 m at the first sample.  A particle liquid amplifies a change of rounding size to a different
    flow within the run, so one run's f1 is one draw; the table gives each spacing's mean, standard
    deviation and standard error, and the order fitted to the means."""
    tasks = [("decay", {"spacing": s, "seed": k, "fill": 0.5, "old": old, "t_end": 8.0, "dt": 5e-4})
             for s in ENSEMBLE_SPACINGS for k in ENSEMBLE_SEEDS]
    tasks += [("decay", {"spacing": 0.01, "seed": 12345, "fill": 0.5, "old": old, "t_end": 8.0, "dt": 5e-4,
                         "perturbation": e}) for e in PERTURBATIONS]
    tasks.sort(key=lambda t: t[1]["spacing"])     # the longest first
    rows = run_tasks(tasks, jobs)
    return write_result(("old" if old else "new") + "-ensemble", rows, summarise_ensemble(rows))


def set_suffix() -> str:
    """The result label's suffix for ``--set``'s numerics options and ``--dt-per-spacing`` (empty without)."""
    per = dt_per_spacing()
    return "".join(f"-set-{k}-{v}" for k, v in sorted(numerics_set().items())) + ("" if per is None else f"-dt-{per:g}-l0")


def ensemble_label(old: bool) -> str:
    """The label of the ``--ensemble`` result the other studies read their f1 from (the same options)."""
    return f"{'old' if old else 'new'}-ensemble{set_suffix()}"


def ensemble_decays(old: bool, spacing: float) -> list:
    """The half-full free decays of ``--ensemble`` at ``spacing`` that ran (convergence-<new|old>-ensemble.json,
    with the same ``--set`` options' suffix; unperturbed; empty where that file or spacing is missing)."""
    path = ROOT / "benchmarks" / "results" / f"convergence-{ensemble_label(old)}.json"
    if not path.exists():
        return []
    return [r for r in json.loads(path.read_text())["rows"]
            if r.get("kind") == "decay" and r.get("spacing") == spacing and r.get("fill") == 0.5
            and not r.get("perturbation_m") and r.get("error") is None and math.isfinite(r.get("f1_error", math.nan))]


def rest_long_study(jobs: int, old: bool) -> int:
    """Does the liquid left at rest settle?  10 s in the cylinder and the box at l0 = 0.01 and 0.0075, with the
    half-cell surface pressure (the default) and with P = 0 on the surface particles."""
    tasks = [("rest_long", {"tank": t, "old": old, "spacing": s, "surface_pressure": sp})
             for s in (0.0075, 0.01) for t in (CYL, BOX) for sp in ("half_cell", "zero")]
    rows = run_tasks(tasks, jobs)
    return write_result(("old" if old else "new") + "-rest-long", rows, summarise_rest_long(rows))


def summarise_rest_long(rows) -> str:
    lines = ["| tank | l0 [m] | surface pressure | rms speed / sqrt(g h), each second 0-1 ... 9-10 s | mean 5-10 s |",
             "| --- | --- | --- | --- | --- |"]
    for r in rows:
        if r.get("error"):
            lines.append(f"| {r['tank']} | {r['spacing']:g} | {r.get('surface_pressure')} | {r['error']} | |")
            continue
        v = r["rms_speed_over_sqrt_gh_per_second"]
        lines.append(f"| {r['tank']} | {r['spacing']:g} | {r['surface_pressure']} | {' '.join(f'{x:.4f}' for x in v)} | "
                     f"{float(np.sqrt(np.mean(np.square(v[5:])))):.4f} |")
    return "\n".join(lines)


def tilt_ensemble_study(jobs: int, old: bool) -> int:
    """f1 against the starting tilt as distributions: 0.025 and 0.1 rad, four seeds each at l0 = 0.01 and
    0.0075 (dt = 5e-4 s, 8 s); the 0.05 rad rows come from convergence-<new|old>-ensemble.json.  The
    zero-tilt value is extrapolated in tilt^2 through the means at 0.025 and 0.05 rad."""
    spacings = (0.01, 0.0075)
    tasks = [("decay", {"spacing": s, "seed": k, "fill": 0.5, "old": old, "t_end": 8.0, "dt": 5e-4, "tilt": t})
             for s in spacings for t in (0.025, 0.1) for k in ENSEMBLE_SEEDS]
    tasks.sort(key=lambda t: t[1]["spacing"])     # the longest first
    rows = run_tasks(tasks, jobs)
    lines = ["| l0 [m] | tilt [rad] | f1 error, each seed (12345 / 1 / 2 / 3) | mean | standard deviation | zeta, mean |",
             "| --- | --- | --- | --- | --- | --- |"]
    notes = []
    for s in spacings:
        means = {}
        for t in (0.025, 0.05, 0.1):
            g = ensemble_decays(old, s) if t == 0.05 else [
                r for r in rows if r.get("kind") == "decay" and r.get("spacing") == s and r.get("tilt") == t
                and r.get("error") is None and math.isfinite(r.get("f1_error", math.nan))]
            if not g:
                continue
            e = np.array([r["f1_error"] for r in g])
            means[t] = float(e.mean())
            lines.append(f"| {s:g} | {t:g} | {' / '.join(f'{100 * x:+.2f}' for x in e)} % | {100 * e.mean():+.2f} % | "
                         f"{100 * (np.std(e, ddof=1) if e.size > 1 else math.nan):.2f} % | "
                         f"{100 * np.mean([r['damping_ratio'] for r in g]):.2f} % |")
        if 0.025 in means and 0.05 in means:
            notes.append(f"l0 = {s:g}: {100 * (4 * means[0.025] - means[0.05]) / 3:+.2f} %")
    if notes:
        lines += ["", "f1 error extrapolated to zero tilt (in tilt^2, through the means at 0.025 and 0.05 rad): "
                  + "; ".join(notes)]
    return write_result(("old" if old else "new") + "-tilt-ensemble", rows, "\n".join(lines))


FILL_ENSEMBLE_SPACINGS = (0.01, 0.0075)


def fill_ensemble_study(jobs: int, old: bool) -> int:
    """The resonance against the fill as distributions: free decay (dt = 5e-4 s, 8 s, tilt 0.05 rad) at
    fills 0.2 and 0.8, four seeds each at l0 = 0.01 and 0.0075 (the half-full rows are --ensemble's)."""
    tasks = [("decay", {"spacing": s, "seed": k, "fill": f, "old": old, "t_end": 8.0, "dt": 5e-4})
             for s in FILL_ENSEMBLE_SPACINGS for f in (0.2, 0.8) for k in ENSEMBLE_SEEDS]
    tasks.sort(key=lambda t: t[1]["spacing"])     # the longest first
    rows = run_tasks(tasks, jobs)
    lines = ["| fill | l0 [m] | f1 linear [Hz] | f1 error, each seed (12345 / 1 / 2 / 3) | mean | standard deviation | "
             "zeta, mean |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for f in (0.2, 0.8):
        for s in FILL_ENSEMBLE_SPACINGS:
            g = [r for r in rows if r.get("fill") == f and r.get("spacing") == s and r.get("error") is None
                 and math.isfinite(r.get("f1_error", math.nan))]
            if not g:
                continue
            e = np.array([r["f1_error"] for r in g])
            lines.append(f"| {f} | {s:g} | {g[0]['f1_linear_hz']:.4f} | {' / '.join(f'{100 * x:+.2f}' for x in e)} % | "
                         f"{100 * e.mean():+.2f} % | {100 * (np.std(e, ddof=1) if e.size > 1 else math.nan):.2f} % | "
                         f"{100 * np.mean([r['damping_ratio'] for r in g]):.2f} % |")
    return write_result(("old" if old else "new") + "-fill-ensemble", rows, "\n".join(lines))


def sway_ensemble_study(jobs: int, old: bool, spacing: float = 0.01, frequencies=(0.8, 1.0, 1.5)) -> int:
    """The small forced sway against linear theory over three seeds (one run is one draw, as for f1)."""
    tasks = [("forced_small", {"frequency": f, "old": old, "t_end": 10.0, "seed": k, "spacing": spacing})
             for f in frequencies for k in ENSEMBLE_SEEDS[:3]]
    rows = run_tasks(tasks, jobs)
    lines = [summarise_sway(rows, spacing, old)]
    label = ("old" if old else "new") + "-sway-ensemble" + ("" if spacing == 0.01 else f"-l0-{spacing:g}") \
        + ("" if tuple(frequencies) == (0.8, 1.0, 1.5) else "-f-" + "-".join(f"{f:g}" for f in frequencies))
    return write_result(label, rows, "\n".join(lines))


def summarise_sway(rows, spacing: float, old: bool = False) -> str:
    """The sway ensemble's table, with the share of the error that the f1 error explains: kappa =
    d ln|F| / d ln f1 of linear theory times the free decay's mean f1 error at the same spacing (from
    convergence-<new|old>-ensemble.json, where it has that spacing)."""
    from analysis.linear import force_frequency_sensitivity
    decays = ensemble_decays(old, spacing)
    f1_error = float(np.mean([r["f1_error"] for r in decays])) if decays else float("nan")
    lines = [f"l0 = {spacing:g} m; the free decay's mean f1 error at this l0: {100 * f1_error:+.2f} % "
             f"(`convergence-{ensemble_label(old)}.json`).", "",
             "| f [Hz] | theory [N] | force amplitude, each seed [N] | error, each seed | mean error | "
             "standard deviation | kappa = d ln F / d ln f1 | kappa x f1 error | mean error - kappa x f1 error |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for f in sorted({r["frequency"] for r in rows}):
        g = [r for r in rows if r.get("frequency") == f and r.get("error") is None]
        if not g:
            continue
        e = np.array([r["force_error"] for r in g])
        kappa = force_frequency_sensitivity({"tank": CYL}, f)
        lines.append(f"| {f} | {g[0]['linear_force_amplitude_n']:.2f} | {' / '.join(format(r['force_amplitude_n'], '.2f') for r in g)} | "
                     f"{' / '.join(f'{100 * x:+.1f}' for x in e)} % | {100 * e.mean():+.1f} % | "
                     f"{100 * (np.std(e, ddof=1) if e.size > 1 else float('nan')):.1f} % | {kappa:+.2f} | "
                     f"{100 * kappa * f1_error:+.1f} % | {100 * (e.mean() - kappa * f1_error):+.1f} % |")
    return "\n".join(lines)


def summarise_ensemble(rows) -> str:
    ok = [r for r in rows if r.get("kind") == "decay" and r.get("error") is None and math.isfinite(r.get("f1_error", math.nan))]
    lines = ["| l0 [m] | runs | f1 error: each seed | mean | standard deviation | standard error | zeta: mean (range) |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    means, spacings = [], []
    for s in sorted({r["spacing"] for r in ok}, reverse=True):
        g = [r for r in ok if r["spacing"] == s and not r.get("perturbation_m")]
        f = np.array([r["f1_error"] for r in g])
        z = np.array([r["damping_ratio"] for r in g])
        if not f.size:
            continue
        sd = float(np.std(f, ddof=1)) if f.size > 1 else float("nan")
        means.append(float(f.mean()))
        spacings.append(s)
        lines.append(f"| {s:g} | {f.size} | {' / '.join(f'{100 * x:+.2f}' for x in f)} % | {100 * f.mean():+.2f} % | "
                     f"{100 * sd:.2f} % | {100 * sd / math.sqrt(f.size):.2f} % | {100 * z.mean():.2f} % "
                     f"({100 * z.min():.2f} ... {100 * z.max():.2f}) |")
    lines.append("")
    lines.append(f"Order fitted to the means: {fit_order(spacings, means):.2f} (all spacings), "
                 f"{fit_order(spacings[:3], means[:3]):.2f} (the three coarsest).")
    pert = sorted((r for r in ok if r.get("perturbation_m")), key=lambda r: r["perturbation_m"])
    if pert:
        base = next((r for r in ok if r["spacing"] == 0.01 and r["seed"] == 12345 and not r.get("perturbation_m")), None)
        lines.append("")
        lines.append("| l0 = 0.01, seed 12345, positions moved at the first sample by | f1 error | zeta |")
        lines.append("| --- | --- | --- |")
        for r in ([base] if base else []) + pert:
            lines.append(f"| {r.get('perturbation_m') or 0:g} m | {100 * r['f1_error']:+.2f} % | {100 * r['damping_ratio']:.2f} % |")
    return "\n".join(lines)


def tilt_study(jobs: int, old: bool) -> int:
    tasks = [("decay", {"spacing": 0.01, "seed": 12345, "fill": 0.5, "old": old, "t_end": 8.0, "tilt": t})
             for t in (0.025, 0.05, 0.1)]
    tasks += [("decay", {"spacing": s, "seed": 12345, "fill": 0.5, "old": old, "t_end": 8.0, "tilt": 0.025})
              for s in (0.007, 0.005)]
    tasks += [("decay", {"spacing": 0.01, "seed": k, "fill": 0.5, "old": old, "t_end": 8.0, "tilt": 0.025}) for k in (1, 2)]
    tasks.sort(key=lambda t: t[1]["spacing"])
    rows = run_tasks(tasks, jobs)
    label = ("old" if old else "new") + "-tilts"
    ladder_path = ROOT / "benchmarks" / "results" / f"convergence-{'old' if old else 'new'}.json"
    ladder = json.loads(ladder_path.read_text())["rows"] if ladder_path.exists() else []
    table = summarise_tilts(rows, ladder)
    return write_result(label, rows, table)


if __name__ == "__main__":
    sys.exit(main())
