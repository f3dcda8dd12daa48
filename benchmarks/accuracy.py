"""Accuracy against run time of the MPS solver (2D half-full horizontal cylinder).

Runs the solver directly (no sweep framework):

1. free decay (excitation.amplitude = 0, excitation.initial_tilt = 0.05 rad) on a
   spacing ladder (and a dt ladder at one spacing): the first natural frequency f1
   from the wall gauge's elevation (gauge 0, near the left wall) by zero crossings
   (mean of the half-period intervals between mean-level crossings), against linear
   theory (analysis.linear, P2 finite elements, 1.1973 Hz for D = 0.47 m).  The primary
   signal is the liquid's centre of mass y_c(t) (an on_sample callback): the gauges' elevation
   is quantised to about l0/2 (the highest particle near the gauge), which spoils zero
   crossings at coarse spacing; the gauges' estimate (antisymmetric part of the two wall
   gauges, low-passed at 2.5 f1) is recorded beside it as f1_wall_gauges_hz; the volume
   drift (last over first sample of the 'volume' diagnostic); wall time per
   simulated second;
2. forced sway at 1.2 Hz, A = 0.015 m (numerics.adaptive_dt on: dt the ladder's step at most, cut to the
   Courant limit where the flow needs it): peak force (analysis.peaks.peak_force) against
   the finest run of the ladder;
3. a least-squares convergence order of the f1 error against the spacing, and the
   cheapest settings (wall time per simulated second) reaching 5 % and 2 %.

Writes benchmarks/results/accuracy-<host>[-full].json and docs/accuracy-<host>[-full].png
(log-log error against wall time).

  python -m benchmarks.accuracy --quick     # < 3 min on 2 cores
  python -m benchmarks.accuracy             # full: spacings down to 0.005 m, ~25 min on one core

All runs use the solver's default hard wall (numerics.wall_clearance = 0; --wall-clearance
overrides it).  The spacing ladders run at dt = K l0, K the defaults' own ratio (numerics.dt / numerics.spacing,
0.1 s/m since 2026-12-24) unless --step-per-spacing gives another; --fixed-dt DT runs every spacing at one step
instead (5e-4 s in full mode is the study before 2026-12-24).  The dt ladder at one spacing keeps its steps.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import socket
import sys
import time
from pathlib import Path

import numpy as np

from solver import InstabilityError, Simulation, config_from_dict, make_backend, run

ROOT = Path(__file__).resolve().parent.parent

from analysis.linear import natural_frequencies  # noqa: E402
from analysis.peaks import lowpass, peak_force  # noqa: E402


def host_tag(backend) -> str:
    dev = getattr(backend, "device_name", None) or ""
    name = dev if dev and "cpu" not in dev.lower() else socket.gethostname()
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)[:40] or "host"


def run_case(table: dict, backend_name: str = "numpy", on_sample=None):
    """Run one case; returns (series arrays, wall seconds, sim, error or None)."""
    cfg = config_from_dict(table)
    be = make_backend(backend_name, quiet=True)
    sim = Simulation(cfg, be)
    cb = (lambda sim_, s: on_sample(sim, s)) if on_sample else None
    t0 = time.perf_counter()
    err = None
    try:
        series = run(sim, on_sample=cb)
    except InstabilityError as exc:
        series, err = exc.series, exc
    wall = time.perf_counter() - t0
    return (series.arrays() if series is not None else {}), wall, sim, err


def crossing_frequency(t, x, skip=0.0):
    """Frequency [Hz] of an oscillation from the mean-level crossings (linear interpolation) after t >= skip."""
    m = (t >= skip) & np.isfinite(x)
    t, x = t[m], x[m] - np.nanmean(x[m])
    s = np.sign(x)
    idx = np.nonzero(s[1:] * s[:-1] < 0)[0]
    if idx.size < 3:
        return float("nan")
    tc = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    return float(1.0 / (2.0 * np.mean(np.diff(tc))))


def fft_frequency(t, x):
    m = np.isfinite(x)
    t, x = t[m], x[m] - np.mean(x[m])
    if t.size < 8:
        return float("nan")
    n = 8 * t.size
    spec = np.abs(np.fft.rfft(x * np.hanning(t.size), n))
    fr = np.fft.rfftfreq(n, float(np.median(np.diff(t))))
    spec[fr < 0.3] = 0
    return float(fr[np.argmax(spec)])


def base_table(spacing, dt, t_end, wall_clearance, **extra):
    tab = {"tank": {"shape": "horizontal_cylinder", "diameter": 0.47, "length": 0.94, "fill": 0.5},
           "numerics": {"dimension": 2, "spacing": spacing, "dt": dt, "t_end": t_end,
                        "wall_clearance": wall_clearance},
           "output": {"interval": max(0.01, dt)}}
    for k, v in extra.items():
        tab.setdefault(k, {}).update(v)
    return tab


def fit_order(h, err):
    h, err = np.asarray(h, float), np.asarray(err, float)
    ok = np.isfinite(err) & (err > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small ladder, short runs (< 3 min on 2 cores)")
    ap.add_argument("--backend", default="numpy")
    ap.add_argument("--wall-clearance", type=float, default=0.0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    ap.add_argument("--docs", default=str(ROOT / "docs"))
    steps = ap.add_mutually_exclusive_group()
    steps.add_argument("--step-per-spacing", type=float, default=None, metavar="K",
                       help="the ladders' step dt = K l0 [s/m] (default: the defaults' numerics.dt / numerics.spacing)")
    steps.add_argument("--fixed-dt", type=float, default=None, metavar="DT",
                       help="every spacing of the ladders at this one step [s] (the practice before 2026-12-24)")
    args = ap.parse_args(argv)
    from benchmarks.convergence import defaults_step_per_spacing
    k_step = args.step_per_spacing if args.step_per_spacing is not None else defaults_step_per_spacing()
    for name, value in (("--step-per-spacing", k_step), ("--fixed-dt", args.fixed_dt)):
        if value is not None and not value > 0:
            ap.error(f"{name} must be > 0, got {value:g}")

    def ladder_step(sp):
        return args.fixed_dt if args.fixed_dt is not None else round(k_step * sp, 12)
    from benchmarks.convergence import source_commit
    commit = source_commit()   # at the start: a long run outlives the commits made meanwhile
    if args.quick:
        spacings, decay_end, dts, dt_spacing = [0.02, 0.015, 0.01], 2.6, [2e-3, 1e-3, 5e-4], 0.015
        forced_spacings, forced_end = [0.02, 0.015, 0.0125], 4.2
    else:
        spacings, decay_end, dts, dt_spacing = [0.02, 0.015, 0.01, 0.0075, 0.005], 8.0, \
            [2e-3, 1e-3, 5e-4, 2.5e-4], 0.01
        forced_spacings, forced_end = [0.02, 0.015, 0.01, 0.0075, 0.005], 12.0
    f_lin = float(natural_frequencies({"tank": {"fill": 0.5, "diameter": 0.47}}, 1)[0])
    be = make_backend(args.backend, quiet=True)
    tag = host_tag(be)
    rows = []

    def decay(sp, step):
        tab = base_table(sp, step, decay_end, args.wall_clearance,
                         excitation={"amplitude": 0.0, "initial_tilt": 0.05})
        yc = []
        a, wall, sim, err = run_case(tab, args.backend,
                                     on_sample=lambda s, _: yc.append(float(s.xp.mean(s.pos[:, 0]))))
        t = a.get("time", np.zeros(0))
        yc = np.asarray(yc)
        tc = t[1:1 + yc.size]                    # on_sample runs after each sample but the first (t = 0)
        f_zc = crossing_frequency(tc, yc, skip=0.0) if yc.size > 4 else float("nan")
        f_fft = fft_frequency(tc, yc) if yc.size > 4 else float("nan")
        if "elevation" in a and len(t) > 8:
            el = a["elevation"]
            anti = 0.5 * (el[:, 0] - el[:, -1])  # the two wall gauges, antisymmetric part (mode 1)
            f_gauge = crossing_frequency(t, lowpass(t, anti, 2.5 * f_lin), skip=0.1)
        else:
            f_gauge = float("nan")
        vol = a.get("volume", np.array([np.nan]))
        sim_t = float(t[-1]) if len(t) else 0.0
        row = {"kind": "free_decay", "spacing": sp, "dt": step, "n_fluid": int(sim.nf), "t_end": decay_end,
               "simulated": sim_t, "completed": err is None, "error_message": str(err) if err else None,
               "f1_zero_crossings_hz": f_zc, "f1_fft_hz": f_fft, "f1_wall_gauges_hz": f_gauge,
               "f1_linear_hz": f_lin,
               "f1_error": abs(f_zc / f_lin - 1) if math.isfinite(f_zc) else float("nan"),
               "volume_drift": float(vol[-1] / vol[0] - 1) if len(vol) > 1 else float("nan"),
               "wall_s": wall, "wall_per_simulated_s": wall / sim_t if sim_t > 0 else float("nan")}
        rows.append(row)
        print(f"decay  l0={sp:<7g} dt={step:<7g} N={sim.nf:<6d} f1={f_zc:.4f} Hz (fft {f_fft:.3f}) "
              f"gauges {f_gauge:.3f}  err={100 * row['f1_error']:.2f} %  vol {100 * row['volume_drift']:+.2f} %  "
              f"{row['wall_per_simulated_s']:.2f} s/s" + ("" if err is None else f"  STOPPED: {err}"), flush=True)

    for sp in spacings:
        decay(sp, ladder_step(sp))
    for step in dts:
        if dt_spacing in spacings and math.isclose(step, ladder_step(dt_spacing)):
            continue
        decay(dt_spacing, step)
    forced = []
    for sp in forced_spacings:
        step = ladder_step(sp)
        tab = base_table(sp, step, forced_end, args.wall_clearance, excitation={"amplitude": 0.015, "frequency": 1.2},
                         numerics={"adaptive_dt": True})
        a, wall, sim, err = run_case(tab, args.backend)
        t = a.get("time", np.zeros(0))
        pk = peak_force(t, a["force"][:, 1], 1.2) if len(t) else float("nan")
        sim_t = float(t[-1]) if len(t) else 0.0
        forced.append({"kind": "forced_1.2Hz", "spacing": sp, "dt": step, "n_fluid": int(sim.nf), "t_end": forced_end,
                       "simulated": sim_t, "completed": err is None, "error_message": str(err) if err else None,
                       "peak_force_n": pk, "wall_s": wall,
                       "wall_per_simulated_s": wall / sim_t if sim_t > 0 else float("nan")})
        print(f"forced l0={sp:<7g} dt={step:<7g} N={sim.nf:<6d} peak={pk:.1f} N  {forced[-1]['wall_per_simulated_s']:.2f} s/s"
              + ("" if err is None else f"  STOPPED: {err}"), flush=True)
    finite = [r for r in forced if math.isfinite(r["peak_force_n"])]
    if finite:
        ref = min(finite, key=lambda r: r["spacing"])
        for r in forced:
            r["peak_error_vs_finest"] = abs(r["peak_force_n"] / ref["peak_force_n"] - 1) \
                if math.isfinite(r["peak_force_n"]) and r is not ref else (0.0 if r is ref else float("nan"))
    rows += forced
    ladder = [r for r in rows if r["kind"] == "free_decay" and math.isclose(r["dt"], ladder_step(r["spacing"]))]
    order = fit_order([r["spacing"] for r in ladder], [r["f1_error"] for r in ladder])
    fe = [r for r in forced if r.get("peak_error_vs_finest", 0) > 0]
    order_peak = fit_order([r["spacing"] for r in fe], [r["peak_error_vs_finest"] for r in fe])
    recommend = {}
    for tol in (0.05, 0.02):
        ok = [r for r in rows if r["kind"] == "free_decay" and r["completed"] and r["f1_error"] <= tol]
        best = min(ok, key=lambda r: r["wall_per_simulated_s"]) if ok else None
        recommend[f"{tol:.0%}"] = ({"spacing": best["spacing"], "dt": best["dt"],
                                    "wall_per_simulated_s": best["wall_per_simulated_s"],
                                    "f1_error": best["f1_error"]} if best else None)
    print(f"\nlinear f1 = {f_lin:.4f} Hz; fitted order of the f1 error in l0: {order:.2f}; "
          f"of the peak force vs the finest: {order_peak:.2f}")
    for k, v in recommend.items():
        print(f"cheapest settings within {k} of f1: " + (f"l0 = {v['spacing']} m, dt = {v['dt']} s "
                                                        f"({v['wall_per_simulated_s']:.2f} s per simulated s)"
                                                        if v else "none of the runs"))
    suffix = "" if args.quick else "-full"
    result = {"benchmark": "accuracy", "mode": "quick" if args.quick else "full", "host": tag,
              "commit": commit, "date": time.strftime("%Y-%m-%d"),
              "machine": platform.platform(), "cpu_count": os.cpu_count(), "backend": args.backend,
              "wall_clearance": args.wall_clearance, "step_per_spacing": None if args.fixed_dt else k_step,
              "fixed_dt": args.fixed_dt, "f1_linear_hz": f_lin, "order_f1": order,
              "order_peak_force": order_peak, "recommend": recommend, "runs": rows}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"accuracy-{tag}{suffix}.json"
    path.write_text(json.dumps(result, indent=1, default=float))
    print(f"wrote {path}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for kind, mk, key, lab in (("free_decay", "o", "f1_error", "f1 error vs linear theory"),
                                   ("forced_1.2Hz", "s", "peak_error_vs_finest", "1.2 Hz peak force vs finest")):
            rs = [r for r in rows if r["kind"] == kind and r.get(key, 0) and math.isfinite(r.get(key, np.nan))
                  and r[key] > 0]
            if not rs:
                continue
            ax.loglog([r["wall_per_simulated_s"] for r in rs], [r[key] for r in rs], mk, label=lab)
            for r in rs:
                ax.annotate(f"{r['spacing']:g}/{r['dt']:g}", (r["wall_per_simulated_s"], r[key]), fontsize=7)
        for tol in (0.05, 0.02):
            ax.axhline(tol, color="0.6", ls=":", lw=0.8)
        ax.set_xlabel("wall time per simulated second [s]")
        ax.set_ylabel("relative error")
        ax.set_title(f"2D half-full cylinder ({result['mode']}), {args.backend} on {tag} (labels l0/dt)", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        fig.tight_layout()
        Path(args.docs).mkdir(parents=True, exist_ok=True)
        png = Path(args.docs) / f"accuracy-{tag}{suffix}.png"
        fig.savefig(png, dpi=110)
        print(f"wrote {png}")
    except Exception as exc:   # noqa: BLE001
        print(f"no figure: {exc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
