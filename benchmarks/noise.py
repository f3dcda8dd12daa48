"""The force noise of the reference forced case under each candidate option, with its cost in f1 (2D, NumPy).

Every lever on the pressure noise measured so far also moves something else (docs/accuracy.md), and one
5-s run of a forced case scatters by about 10 % in its noise and 5 % in its peak from run to run.  So
each option here is run with three seeds of the initial jitter, long enough for the peak to settle:

* forced sway at the reference amplitude, A = 0.015 m, 1.2 Hz, 10 s (l0 = 0.01, dt = 5e-4 s): the peak
  force (analysis.peaks; also at the low-pass cutoffs 2f / 10f / none beside the 4f of its definition, how far
  the reported peak depends on the filter), the raw force noise (rms of the wall force minus its 4 f low-pass, and the
  same of the momentum-balance force), the mean CG iterations per step;
* free decay from a 0.05 rad tilt, 8 s: f1 against linear theory and the damping ratio
  (benchmarks.convergence.decay).

  python -m benchmarks.noise             # ~30 min on 2 cores
  python -m benchmarks.noise --options defaults ecs
  python -m benchmarks.noise --options defaults wall_divergence_normal --seeds 12345 1 2 3 4 5 --gentle \
      --label wall-divergence      # benchmarks/results/noise-options-wall-divergence.json, ~40 min
  python -m benchmarks.noise --options defaults min_pressure --label min-pressure   # ~10 min
  python -m benchmarks.noise --options repulsion_0.5 --label repulsion-0.5           # ~5 min
  python -m benchmarks.noise --options repulsion_0.7 repulsion_1 --label repulsion-0.7-1   # ~12 min

Writes benchmarks/results/noise-options.json (each run's row and the table) and prints the table.

``--flows`` asks instead where the noise comes from: the defaults only (seed 12345, 10 s, l0 = 0.01), at
rest, at 1.2 Hz with A = 2, 5 and 15 mm, at A = 15 mm from 0.8 to 1.4 Hz, and the gentle A = 2 mm at
l0 = 0.0075 and 0.005.  Each row adds the noise per tenth of the excitation period (when in the cycle it
arises) and the run-up: the highest fluid particle's height above the cylinder's axis, in radii (1 is the
roof), and the noise in the samples where it is above 0.8 R against the others.  Writes
benchmarks/results/noise-flows.json (~45 min on 2 cores; ``--keep`` runs only the rows not in it yet, and
each row records the commit it ran at).

``--phase-split`` asks how much of the noise comes back at the same phase every period (impact loads that
repeat, and harmonics of the response above 4 f) and how much does not (particle noise and the impacts'
cycle-to-cycle variation): analysis.peaks.phase_locked_noise over t >= 2 s of 10-s runs, for the reference
case (A = 15 mm, 1.2 Hz) at l0 = 0.01 (three seeds), 0.0075 (two) and 0.005 (one), the gentle A = 2 mm and
A = 15 mm at 1.0 Hz.  Writes benchmarks/results/noise-phase-split.json (~25 min on 2 cores).

``--bands`` asks where in frequency the reference case's noise lies and which bands fall with l0 or move
with dt: the wall force recorded as 1-ms means, its residual above the 4 f low-pass split into bands
(4.8-10-20-50-100-500 Hz, analysis.peaks.band_rms), at l0 = 0.01 and 0.0075 (two seeds each) and 0.005,
at l0 = 0.01 with dt = 1.25e-4, 2.5e-4 and 1e-3 s (each also with the shifting coefficient scaled with dt, so that the
shifting per second is the reference step's, and the last two with the density term's weight gamma = dt / 0.05 s,
so that its rate is the reference step's), with dt = 0.05 l0 at 0.0075 and 0.005, and at dt = 1.25e-4 s
at all three spacings; beside it the per-period maxima of the force low-passed at
4 f and at 20 Hz (mean and standard deviation: how far the impacts vary from period to period).
Writes benchmarks/results/noise-bands.json (~2 h on 2 cores; ``--keep`` runs only the rows not in it yet).

``--sweeps DIR [DIR ...]`` runs nothing: it reads finished runs of the reference case (the 1.2 Hz case of a
``sweepmps run`` folder, e.g. ``results/kobayashi-2d-l0.0025-f1.2``, on either backend) and gives for each its
spacing, step, seed, device and wall time, the peak (analysis.peaks over the whole run and over t <= ``--t-to``,
so that runs of different lengths compare over the same window), the noise as everywhere above (rms of the
5-ms means less their 4 f low-pass over 2 s <= t <= the run's end, and over 2 s <= t <= ``--t-to``; series
sampled finer are first averaged to 5-ms means), the momentum balance's noise, the residual's band rms
(4.8-10-20-35-50-75-100 Hz, what 5-ms means can hold), and its rms by tenth of the period over the window with
the quietest tenth (the noise between the impacts).  Writes benchmarks/results/noise-sweeps[-LABEL].json:
the resolution ladder and the seed spread of the reference case at dt = 0.05 l0 (docs/accuracy.md), and
the figure docs/noise-sweeps[-LABEL].png.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from benchmarks.convergence import CYL, ROOT, _cfg, _run, decay, run_tasks, source_commit

# name -> numerics overrides (sound_speed 65.87 sqrt(g h) is c = 100 m/s in the half-full cylinder)
OPTIONS = {
    "defaults": {},
    "ecs": {"ppe_source": "ecs"},
    "gamma_0.03": {"gamma": 0.03},
    "shifting_0.2": {"shifting_coefficient": 0.2},
    "sound_speed_66": {"sound_speed": 65.87},
    "sound_speed_66_shifting_0.2": {"sound_speed": 65.87, "shifting_coefficient": 0.2},
    "wall_divergence_normal": {"wall_divergence": "normal"},
    "min_pressure": {"gradient_model": "min_pressure"},
    "repulsion_0.2": {"gradient_repulsion": 0.2},   # the default until 2026-12-18 (the "defaults" of older results)
    "repulsion_0.5": {"gradient_repulsion": 0.5},   # the default since
    "repulsion_0.7": {"gradient_repulsion": 0.7},
    "repulsion_1": {"gradient_repulsion": 1.0},
    # eq. 5's lattice coefficient, the default until 2026-12-21 (docs/accuracy.md, "The surface blend and the
    # local coefficient against resolution"), and the surface blend on the defaults.  The experiment
    # noise-options-defaults-2026-12-21.json ran with both options as the defaults for an hour: "defaults" there
    # is the blend + local, "sharp_lattice" the defaults before
    "lattice": {"laplacian_normalisation": "lattice"},
    "blend_0.9": {"surface_blend": 0.9, "surface_blend_target": "surface"},   # the blend towards P_s
    "no_blend": {"surface_blend": 0.0},   # the defaults until 2026-12-21 (fifth session)
    "velocity_filter_0.05": {"velocity_filter": 0.05},
    "near_surface_filter_0.05": {"velocity_filter": 0.05, "velocity_filter_scope": "near_surface"},
    "divergence_current": {"divergence_positions": "current"},   # the PPE source's divergence at r^n (2026-12-24)
}
SEEDS = (12345, 1, 2)


REFERENCE_AMPLITUDE = 0.015   # [m]
CUTOFF_FACTORS = (2.0, 4.0, 10.0, float("inf"))   # the peak's low-pass cutoff in f (inf: the raw samples, 5-ms means)


def forced_kind(amplitude) -> str:
    """A forced row's kind: 'forced' at the reference amplitude, 'gentle' otherwise (--gentle)."""
    return "forced" if amplitude == REFERENCE_AMPLITUDE else "gentle"


def forced(option, seed, t_end=10.0, amplitude=REFERENCE_AMPLITUDE):
    from analysis.peaks import lowpass, peak_force
    cfg = _cfg(CYL, {"spacing": 0.01, "dt": 5e-4, "t_end": t_end, "seed": seed, **OPTIONS[option]},
               {"amplitude": amplitude, "frequency": 1.2}, False)
    sim, a, wall, err = _run(cfg)
    t = a["time"]
    row = {"kind": forced_kind(amplitude), "option": option, "seed": seed, "amplitude_m": amplitude,
           "wall_s": wall, "error": err,
           "cg_iterations": float(np.mean(a["cg_iterations"]))}
    for key, name in (("force", "wall"), ("force_momentum", "momentum")):
        fy = a[key][:, 1]
        row[f"peak_{name}_n"] = peak_force(t, fy, 1.2)
        row[f"noise_{name}_n"] = float(np.sqrt(np.mean((fy - lowpass(t, fy, 4 * 1.2)) ** 2)))
    # the question: how far the reported peak depends on the low-pass cutoff (2f / 4f / 10f / none)
    row["peak_wall_by_cutoff_n"] = {str(c): peak_force(t, a["force"][:, 1], 1.2, cutoff_factor=c)
                                    for c in CUTOFF_FACTORS}
    return row


FLOWS = [(0.0, 1.2, 0.01), (0.002, 1.2, 0.01), (0.005, 1.2, 0.01), (0.015, 1.2, 0.01), (0.015, 0.8, 0.01),
         (0.015, 1.0, 0.01), (0.015, 1.1, 0.01), (0.015, 1.3, 0.01), (0.015, 1.4, 0.01),
         (0.002, 1.2, 0.0075), (0.002, 1.2, 0.005)]   # (A [m], f [Hz], l0 [m]); the gentle flow against l0 too


def flow(amplitude, frequency, spacing=0.01, seed=12345, t_end=10.0, t_from=2.0):
    """The defaults' force noise in one forced (or still) flow, with when in the cycle it arises and the run-up."""
    from analysis.peaks import lowpass, peak_force
    cfg = _cfg(CYL, {"spacing": spacing, "dt": 5e-4, "t_end": t_end, "seed": seed},
               {"amplitude": amplitude, "frequency": frequency}, False)
    radius = 0.5 * CYL["diameter"]
    top = []
    sim, a, wall, err = _run(cfg, on_sample=lambda s: top.append(float(s.backend.to_host(s.pos)[:, -1].max())))
    t, fy = a["time"], a["force"][:, 1]
    top = np.array(top[-len(t):]) / radius       # one value per sample after the first (t = 0, before any step)
    top = np.concatenate([np.full(len(t) - len(top), top[0]), top])
    residual = fy - lowpass(t, fy, 4 * frequency)
    m = t >= t_from
    phase = (t[m] * frequency) % 1.0
    tenth = np.minimum((phase * 10).astype(int), 9)
    high = top[m] > 0.8
    rms = lambda x: float(np.sqrt(np.mean(x ** 2))) if x.size else float("nan")   # noqa: E731
    row = {"kind": "flow", "amplitude_m": amplitude, "frequency_hz": frequency, "spacing_m": spacing, "seed": seed, "wall_s": wall,
           "error": err, "peak_n": peak_force(t, fy, frequency) if amplitude > 0 else float("nan"),
           "noise_n": rms(residual[m]), "noise_by_tenth_n": [rms(residual[m][tenth == k]) for k in range(10)],
           "run_up_max_r": float(top[m].max()), "share_above_0.8r": float(high.mean()),
           "noise_above_0.8r_n": rms(residual[m][high]), "noise_below_0.8r_n": rms(residual[m][~high]),
           "lateral_force_mean_n": float(np.mean(fy[m]))}
    row["noise_share"] = row["noise_n"] / row["peak_n"] if amplitude > 0 else float("nan")
    return row


SPLITS = [(0.015, 1.2, 0.01, 12345), (0.015, 1.2, 0.01, 1), (0.015, 1.2, 0.01, 2), (0.015, 1.2, 0.0075, 12345),
          (0.015, 1.2, 0.0075, 1), (0.015, 1.2, 0.005, 12345), (0.002, 1.2, 0.01, 12345), (0.015, 1.0, 0.01, 12345)]
# (A [m], f [Hz], l0 [m], seed): the reference case over seeds and spacings, a gentle and an off-resonance flow


def phase_split(amplitude, frequency, spacing, seed, t_end=10.0, t_from=2.0):
    """The noise of one forced flow split into its phase-locked part and the rest (analysis.peaks.phase_locked_noise),
    for the wall-pressure force and the momentum-balance force."""
    from analysis.peaks import peak_force, phase_locked_noise
    # adaptive: at l0 = 0.005 a fixed 5e-4 s stops on the Courant check (0.92 at 5.6 s); at 0.01 the limit
    # (10 m/s) is not reached and the steps are the fixed ones
    cfg = _cfg(CYL, {"spacing": spacing, "dt": 5e-4, "adaptive_dt": True, "t_end": t_end, "seed": seed},
               {"amplitude": amplitude, "frequency": frequency}, False)
    sim, a, wall, err = _run(cfg)
    t = a["time"]
    row = {"kind": "split", "amplitude_m": amplitude, "frequency_hz": frequency, "spacing_m": spacing, "seed": seed,
           "t_from": t_from, "min_sampled_dt_s": float(np.min(a["dt"])), "wall_s": wall, "error": err}
    for key, name in (("force", "wall"), ("force_momentum", "momentum")):
        fy = a[key][:, 1]
        row[f"peak_{name}_n"] = peak_force(t, fy, frequency)
        d = phase_locked_noise(t, fy, frequency, t_start=t_from)
        row.update({f"{k}_{name}_n": v for k, v in d.items() if k != "periods"})
        row["periods"] = d["periods"]
    return row


BANDS = [(0.01, 5e-4, 12345, ()), (0.01, 5e-4, 1, ()), (0.0075, 5e-4, 12345, ()), (0.0075, 5e-4, 1, ()),
         (0.005, 5e-4, 12345, ()), (0.01, 2.5e-4, 12345, ()), (0.01, 1e-3, 12345, ()), (0.0075, 3.75e-4, 12345, ()),
         (0.005, 2.5e-4, 12345, ()), (0.01, 1.25e-4, 12345, ()),
         (0.01, 2.5e-4, 12345, (("shifting_coefficient", 0.05),)), (0.01, 1e-3, 12345, (("shifting_coefficient", 0.2),)),
         (0.01, 1.25e-4, 12345, (("shifting_coefficient", 0.025),)),
         (0.01, 1.25e-4, 1, ()), (0.0075, 1.25e-4, 12345, ()), (0.005, 1.25e-4, 12345, ()),
         (0.01, 2.5e-4, 12345, (("density_relaxation_time", 0.05),)),
         (0.01, 1.25e-4, 12345, (("density_relaxation_time", 0.05),))]
# (l0 [m], dt [s], seed, numerics overrides): the reference case over l0 at the reference step, over dt at
# l0 = 0.01, with dt refined with l0 (dt = 0.05 l0), over dt with the shifting per second held (the
# shift is A l0^2 <grad 1> per step: A / dt per second), over l0 at dt = 1.25e-4 s, and over dt with the
# density term's rate held (gamma = dt / 0.05 s instead of 0.01 per step)
BANDS_SAMPLING = 0.001                                # [s]: 1-ms interval means, every band up to 500 Hz
BAND_EDGES = (4.8, 10.0, 20.0, 50.0, 100.0, 500.0)    # [Hz]; 4.8 Hz is the 4 f low-pass of the noise's definition


def bands(spacing, dt, seed, overrides=(), t_end=10.0, t_from=2.0, frequency=1.2, amplitude=REFERENCE_AMPLITUDE):
    """The reference case's noise by frequency band, and the spread of its impacts from period to period.

    The force is recorded as 1-ms interval means (so every band up to 500 Hz is there); the issue's noise is
    also computed from 10-ms means, the series' default sampling.  Band rms: analysis.peaks.band_rms of
    the wall force less its 4 f low-pass over t >= t_from.  Per-period maxima of the force low-passed at
    4 f (the peak's definition) and at 20 Hz (what a load cell of that bandwidth would read): mean and
    standard deviation over the periods from t_from on."""
    from analysis.peaks import band_rms, lowpass, peak_force, period_maxima
    cfg = _cfg(CYL, {"spacing": spacing, "dt": dt, "adaptive_dt": True, "t_end": t_end, "seed": seed, **dict(overrides)},
               {"amplitude": amplitude, "frequency": frequency}, False, interval=BANDS_SAMPLING)
    sim, a, wall, err = _run(cfg)
    t, fy = a["time"], a["force"][:, 1]
    k = int(round(0.01 / BANDS_SAMPLING))          # samples per 10-ms mean (the default output.interval)
    n = len(t) // k * k
    t10, f10 = t[:n].reshape(-1, k).mean(1), fy[:n].reshape(-1, k).mean(1)
    late10 = t10 >= t_from
    row = {"kind": "bands", "spacing_m": spacing, "dt_s": dt, "seed": seed, "overrides": dict(overrides),
           "t_from": t_from, "wall_s": wall,
           "error": err, "min_sampled_dt_s": float(np.min(a["dt"])), "band_edges_hz": list(BAND_EDGES),
           "peak_n": peak_force(t10, f10, frequency)}
    row["noise_10ms_n"] = float(np.sqrt(np.mean((f10 - lowpass(t10, f10, 4 * frequency))[late10] ** 2)))
    residual = fy - lowpass(t, fy, 4 * frequency)
    row["noise_1ms_n"] = float(np.sqrt(np.mean(residual[t >= t_from] ** 2)))
    row["band_rms_n"] = band_rms(t, residual, BAND_EDGES, t_start=t_from)
    skip = int(np.ceil(t_from * frequency))
    for name, cutoff in (("4f", 4.0), ("20hz", 20.0 / frequency)):
        mx = period_maxima(t, fy, frequency, skip_periods=skip, cutoff_factor=cutoff)
        row[f"period_max_{name}_mean_n"], row[f"period_max_{name}_sd_n"] = float(np.nanmean(mx)), float(np.nanstd(mx))
    return row


def summarise_bands(rows) -> str:
    edges = BAND_EDGES
    out = ["| l0 [m] | dt [s] | seed | options | peak [N] | noise, 10-ms means [N] | noise / peak | noise, 1-ms means [N] | " +
           " | ".join(f"{lo:g}-{hi:g} Hz [N]" for lo, hi in zip(edges[:-1], edges[1:])) +
           " | per-period maxima, 4f low-pass: mean (SD) [N] | 20 Hz low-pass: mean (SD) [N] |",
           "| --- " * (10 + len(edges) - 1) + "|"]
    for r in rows:
        if r.get("peak_n") is None:
            out.append(f"| {r['spacing']} | {r['dt']} | {r['seed']} | {dict(r.get('overrides', ()))} | failed: {r.get('error')} |")
            continue
        opts = ", ".join(f"{k} = {v:g}" for k, v in (r.get("overrides") or {}).items()) or "defaults"
        out.append(f"| {r['spacing_m']} | {r['dt_s']:g} | {r['seed']} | {opts} | {r['peak_n']:.1f} | {r['noise_10ms_n']:.1f} | "
                   f"{100 * r['noise_10ms_n'] / r['peak_n']:.1f} % | {r['noise_1ms_n']:.1f} | " +
                   " | ".join(f"{v:.1f}" for v in r["band_rms_n"]) +
                   f" | {r['period_max_4f_mean_n']:.0f} ({r['period_max_4f_sd_n']:.0f}) | "
                   f"{r['period_max_20hz_mean_n']:.0f} ({r['period_max_20hz_sd_n']:.0f}) |")
    return "\n".join(out)


def summarise_splits(rows) -> str:
    out = ["| A [mm] | f [Hz] | l0 [m] | seed | peak [N] | noise [N] | phase-locked [N] | not locked [N] | "
           "noise / peak | not locked / peak | momentum force: noise / phase-locked / not locked [N] |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        if r.get("error"):
            out.append(f"| {1e3 * r['amplitude_m']:.0f} | {r['frequency_hz']} | {r['spacing_m']} | {r['seed']} | {r['error']} |")
            continue
        pk = r["peak_wall_n"]
        out.append(f"| {1e3 * r['amplitude_m']:.0f} | {r['frequency_hz']} | {r['spacing_m']} | {r['seed']} | {pk:.1f} | "
                   f"{r['noise_wall_n']:.1f} | {r['phase_locked_wall_n']:.1f} | {r['not_locked_wall_n']:.1f} | "
                   f"{100 * r['noise_wall_n'] / pk:.1f} % | {100 * r['not_locked_wall_n'] / pk:.1f} % | "
                   f"{r['noise_momentum_n']:.1f} / {r['phase_locked_momentum_n']:.1f} / {r['not_locked_momentum_n']:.1f} |")
    return "\n".join(out)


def summarise_flows(rows) -> str:
    out = ["| l0 [m] | A [mm] | f [Hz] | peak [N] | noise [N] | noise / peak | noise by tenth of the period [N] | run-up [R] | "
           "time above 0.8 R | noise above / below 0.8 R [N] |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        if r.get("noise_n") is None:
            out.append(f"| {r.get('spacing', 0.01)} | {1e3 * r['amplitude']:.0f} | {r['frequency']} | failed: {r.get('error')} "
                       "| | | | | | |")
            continue
        share = "-" if not np.isfinite(r["noise_share"]) else f"{100 * r['noise_share']:.1f} %"
        peak = "-" if not np.isfinite(r["peak_n"]) else f"{r['peak_n']:.1f}"
        out.append(f"| {r.get('spacing_m', 0.01)} | {1e3 * r['amplitude_m']:.0f} | {r['frequency_hz']} | {peak} | {r['noise_n']:.1f} | {share} | "
                   f"{' '.join(f'{x:.0f}' for x in r['noise_by_tenth_n'])} | {r['run_up_max_r']:.2f} | "
                   f"{100 * r['share_above_0.8r']:.0f} % | {r['noise_above_0.8r_n']:.1f} / {r['noise_below_0.8r_n']:.1f} |")
    return "\n".join(out)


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
        return {"forced": forced, "decay": free_decay, "flow": flow, "split": phase_split, "bands": bands}[fn](**kwargs)
    except Exception as exc:   # noqa: BLE001 -- a failed run is a result too
        kind = forced_kind(kwargs.get("amplitude", REFERENCE_AMPLITUDE)) if fn == "forced" else fn
        return {"kind": kind, **kwargs, "error": f"{type(exc).__name__}: {exc}"}


def summarise(rows, options) -> str:
    def pick(kind, option, key):
        v = [r.get(key) for r in rows if r["kind"] == kind and r["option"] == option]
        return np.array([x if x is not None else np.nan for x in v], float)

    out = ["| option | noise (wall) [N] | noise / peak | peak [N] (seeds) | noise (momentum) [N] | CG iterations | "
           "f1 error (seeds) | damping ratio | A = 2 mm: noise / peak [N] | peak at cutoff 2f / 4f / 10f / none [N] |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for o in options:
        nw, pk, nm = pick("forced", o, "noise_wall_n"), pick("forced", o, "peak_wall_n"), pick("forced", o, "noise_momentum_n")
        cg, f1, z = pick("forced", o, "cg_iterations"), pick("decay", o, "f1_error"), pick("decay", o, "damping_ratio")
        seeds = " / ".join(f"{x:.1f}" for x in pk)
        f1s = " / ".join(f"{100 * x:+.2f}" for x in f1)
        gn, gp = pick("gentle", o, "noise_wall_n"), pick("gentle", o, "peak_wall_n")
        gentle = " ; ".join(f"{a:.1f} / {b:.1f}" for a, b in zip(gn, gp)) or "-"
        by_cut = [r.get("peak_wall_by_cutoff_n") for r in rows if r["kind"] == "forced" and r["option"] == o]
        by_cut = " / ".join(f"{np.mean([b[str(c)] for b in by_cut]):.0f}" for c in CUTOFF_FACTORS) \
            if by_cut and all(by_cut) else "-"
        out.append(f"| {o} | {np.mean(nw):.1f} ({' / '.join(f'{x:.1f}' for x in nw)}) | {100 * np.mean(nw / pk):.1f} % | "
                   f"{np.mean(pk):.1f} ({seeds}) | {np.mean(nm):.1f} | {np.mean(cg):.1f} | {f1s} % "
                   f"(spread {100 * (np.nanmax(f1) - np.nanmin(f1)):.2f}) | {100 * np.mean(z):.2f} % | {gentle} | {by_cut} |")
    return "\n".join(out)


def kept_rows(path, keep: bool) -> list:
    """With ``keep``: the rows of an earlier result file that ran without error (``--keep``), else none."""
    return [r for r in json.loads(path.read_text())["rows"] if r.get("error") is None] if keep and path.exists() else []


def write_noise_result(name: str, benchmark: str, commit: str, rows: list, table: str, **extra) -> int:
    """benchmarks/results/<name>.json with the commit and date; prints the table."""
    path = ROOT / "benchmarks" / "results" / f"{name}.json"
    path.write_text(json.dumps({"benchmark": benchmark, "commit": commit, "date": time.strftime("%Y-%m-%d"), **extra,
                                "rows": rows, "table": table}, indent=1, default=float))
    print("\n" + table + f"\n\nwrote {path}")
    return 0


SWEEP_BAND_EDGES = (4.8, 10.0, 20.0, 35.0, 50.0, 75.0, 100.0)   # [Hz]; 5-ms means hold up to 100 Hz
SWEEP_SAMPLING = 0.005                                          # [s] the noise's definition: 5-ms means
# numerics keys whose value a sweep row records, with the value a run's config meant where it lacks the key (the
# key did not exist yet), and their labels in the figure and the table where the runs differ in them
SWEEP_SETTINGS = {"divergence_wall_velocity": "rest", "courant_max": 0.5, "adaptive_dt": False,
                  "collision_distance": 0.5, "restitution": 0.2, "density_relaxation_time": 0.0, "surface_blend": 0.0,
                  "shifting_coefficient": 0.1, "gamma": 0.01, "divergence_positions": "predicted"}
SWEEP_SETTING_LABELS = {"divergence_wall_velocity": "walls", "courant_max": "Courant max", "adaptive_dt": "adaptive",
                        "collision_distance": "collision [l0]", "restitution": "restitution",
                        "density_relaxation_time": "tau [s]",
                        "surface_blend": "blend", "shifting_coefficient": "shifting A", "gamma": "gamma",
                        "divergence_positions": "divergence at"}


def sweep_row(folder, frequency=1.2, t_from=2.0, t_to=7.5) -> dict:
    """The reference case of one finished ``sweepmps run`` folder: its numerics, peak, noise and bands."""
    import xarray as xr

    from analysis.peaks import band_rms, coarser_means, lowpass, peak_force, phase_rms
    path = ROOT / folder / "sweep.nc"   # ROOT / an absolute path is that path
    if not path.exists():
        raise SystemExit(f"noise --sweeps: {path} not found (the folder of a finished sweepmps run)")
    ds = xr.open_dataset(path)
    if "frequency" not in ds.dims or not np.isclose(ds.frequency.values, frequency).any():
        raise SystemExit(f"noise --sweeps: {path} has no {frequency:g} Hz case")
    case = ds.sel(frequency=frequency, method="nearest")
    cfg = json.loads(str(case.config.values))
    row = {"kind": "sweep", "folder": str(folder), "spacing_m": cfg["numerics"]["spacing"], "dt_s": cfg["numerics"]["dt"],
           "seed": cfg["numerics"]["seed"], "t_end_s": cfg["numerics"]["t_end"], "n_fluid": int(case.n_fluid),
           "backend": str(case.backend.values), "device": str(case.device.values),
           "wall_s": float(case.wall_time), "created": str(ds.attrs.get("created", "")),
           "sampling_s": float(case.time[1] - case.time[0]), "t_from": t_from, "t_to": t_to,
           "cg_iterations": float(np.nanmean(case.cg_iterations.values))}
    # the settings the defaults have changed since the earliest runs (absent from a run's config: the value then)
    for key, before in SWEEP_SETTINGS.items():
        row[key] = cfg["numerics"].get(key, before)
    for key, name in (("force", "wall"), ("force_momentum", "momentum")):
        raw = case[key].isel(component=1).values
        ok = np.isfinite(raw)
        t, fy = coarser_means(case.time.values[ok], raw[ok], SWEEP_SAMPLING)
        residual = fy - lowpass(t, fy, 4 * frequency)
        window = t <= t_to + 1e-9
        row[f"peak_{name}_n"] = peak_force(t, fy, frequency)
        row[f"peak_{name}_to_n"] = peak_force(t[window], fy[window], frequency)
        row[f"noise_{name}_n"] = float(np.sqrt(np.mean(residual[t >= t_from] ** 2)))
        # the window's own low-pass, as a run that ended at t_to would have it
        r_to = fy[window] - lowpass(t[window], fy[window], 4 * frequency)
        row[f"noise_{name}_to_n"] = float(np.sqrt(np.mean(r_to[t[window] >= t_from] ** 2)))
        if name == "wall":
            row["band_edges_hz"] = list(SWEEP_BAND_EDGES)
            row["band_rms_n"] = band_rms(t, residual, SWEEP_BAND_EDGES, t_start=t_from)
            # where in the period it lies (the window's residual): the quietest tenth holds no impact
            row["rms_by_tenth_to_n"] = phase_rms(t[window], r_to, frequency, bins=10, t_start=t_from)
            row["noise_quietest_tenth_to_n"] = float(np.nanmin(row["rms_by_tenth_to_n"]))
    return row


def sweep_settings(rows) -> list[str]:
    """Those of ``SWEEP_SETTINGS`` in which the rows differ (for labels and the table)."""
    return [k for k in SWEEP_SETTINGS if len({str(r.get(k, SWEEP_SETTINGS[k])) for r in rows}) > 1]


def plot_sweeps(rows, path, frequency=1.2, window=None) -> None:
    """Three panels: the 4 f low-passed force of each run over ``window`` (default: the last 1.5 s of the common
    window, ending at its t_to); its residual (5-ms means less the low-pass) there; noise / peak against l0, one
    point a run.  A run is labelled by l0, seed and dt, and by those of ``SWEEP_SETTINGS`` that differ between
    the runs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xarray as xr

    from analysis.peaks import coarser_means, lowpass
    if window is None:
        t_to = rows[0]["t_to"]
        window = (max(rows[0]["t_from"], t_to - 1.5), t_to)
    differing = sweep_settings(rows)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2), gridspec_kw={"width_ratios": [2, 2, 1.2]})
    for k, r in enumerate(rows):
        case = xr.open_dataset(ROOT / r["folder"] / "sweep.nc").sel(frequency=frequency, method="nearest")
        raw = case.force.isel(component=1).values
        ok = np.isfinite(raw)
        t, fy = coarser_means(case.time.values[ok], raw[ok], SWEEP_SAMPLING)
        low = lowpass(t, fy, 4 * frequency)
        w = (t >= window[0]) & (t <= window[1])
        label = f"l0 = {r['spacing_m']:g}, seed {r['seed']}, dt {r['dt_s']:g} s"
        label += "".join(f", {SWEEP_SETTING_LABELS[k]} {r.get(k, SWEEP_SETTINGS[k])}" for k in differing)
        ax[0].plot(t[w], low[w], lw=1.2, label=label, color=f"C{k}")
        ax[1].plot(t[w], (fy - low)[w] - 60.0 * k, lw=0.7, color=f"C{k}")
        ax[2].plot(r["spacing_m"], 100 * r["noise_wall_to_n"] / r["peak_wall_to_n"], "o", color=f"C{k}")
    ax[0].set(xlabel="t [s]", ylabel="F_y, 4 f low-pass [N/m]", title="force (per length)")
    ax[0].legend(fontsize=7)
    ax[1].set(xlabel="t [s]", ylabel="5-ms means less the low-pass [N/m], offset 60 a run", title="the noise")
    ax[2].axhline(5.0, color="k", ls="--", lw=0.8)
    ax[2].set(xscale="log", xlabel="l0 [m]", ylabel=f"noise / peak [%], 2 s <= t <= {rows[0]['t_to']:g} s",
              title="against l0 (dashed: the target)", ylim=(0, None))
    spacings = sorted({r["spacing_m"] for r in rows})
    ax[2].set_xticks(spacings, [f"{x:g}" for x in spacings])
    ax[2].minorticks_off()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summarise_sweeps(rows) -> str:
    differing = sweep_settings(rows)
    head = ("| l0 [m] | dt [s] | " + "".join(f"{SWEEP_SETTING_LABELS[k]} | " for k in differing)
            + "seed | fluid | device | t_end [s] | peak [N] | noise [N] (/ peak) | momentum noise [N] "
            "| peak to t_to [N] | noise to t_to [N] (/ peak) | quietest tenth of the period [N] (/ peak) "
            "| band rms 4.8-10-20-35-50-75-100 Hz [N] | CG it. | wall [s] |")
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    for r in rows:
        extra = "".join(f"{r.get(k, SWEEP_SETTINGS[k])} | " for k in differing)
        q = r.get("noise_quietest_tenth_to_n")   # absent from rows written before it was measured
        quiet = "-" if q is None else f"{q:.1f} ({100 * q / r['peak_wall_to_n']:.1f} %)"
        lines.append(
            f"| {r['spacing_m']:g} | {r['dt_s']:g} | {extra}{r['seed']} | {r['n_fluid']} | {r['device']} | {r['t_end_s']:g} "
            f"| {r['peak_wall_n']:.1f} | {r['noise_wall_n']:.1f} ({100 * r['noise_wall_n'] / r['peak_wall_n']:.1f} %) "
            f"| {r['noise_momentum_n']:.1f} | {r['peak_wall_to_n']:.1f} "
            f"| {r['noise_wall_to_n']:.1f} ({100 * r['noise_wall_to_n'] / r['peak_wall_to_n']:.1f} %) "
            f"| {quiet} "
            f"| {' / '.join(f'{b:.1f}' for b in r['band_rms_n'])} | {r['cg_iterations']:.0f} | {r['wall_s']:.0f} |")
    return "\n".join(lines)


def impacts_row(folder, frequency=1.2, t_from=2.0, t_to=5.0) -> dict:
    """One finished run's impacts (analysis.peaks.impact_impulses over t_from <= t <= t_to of its 5-ms means): the
    largest residual of each half period, the impulse about it, and the noise that those impulses alone give."""
    import xarray as xr

    from analysis.peaks import coarser_means, impact_impulses, lowpass
    base = sweep_row(folder, frequency=frequency, t_from=t_from, t_to=t_to)
    case = xr.open_dataset(ROOT / folder / "sweep.nc").sel(frequency=frequency, method="nearest")
    raw = case.force.isel(component=1).values
    ok = np.isfinite(raw)
    t, fy = coarser_means(case.time.values[ok], raw[ok], SWEEP_SAMPLING)
    w = t <= t_to + 1e-9
    t, fy = t[w], fy[w]
    low = lowpass(t, fy, 4 * frequency)
    residual = (fy - low) * np.sign(low)
    imp = impact_impulses(t, residual, frequency, t_start=t_from, t_end=t_to)
    keep = ("folder", "spacing_m", "dt_s", "seed", "device", "t_from", "t_to", "peak_wall_to_n", "noise_wall_to_n")
    row = {k: base[k] for k in keep}
    row.update(imp)
    row["impulse_mean_n_s"] = float(np.mean(imp["impulses"]))
    row["impulse_sd_n_s"] = float(np.std(imp["impulses"]))
    row["impact_peak_mean_n"] = float(np.mean(imp["peaks"]))
    row["impact_peak_sd_n"] = float(np.std(imp["peaks"]))
    return row


def summarise_impacts(rows) -> str:
    head = ("| l0 [m] | dt [s] | seed | device | noise [N] (/ peak) | impacts | largest residual a half period: "
            "mean (sd) [N] | impulse about it, +-10 ms: mean (sd) [N s] | the impulses alone [N] (/ peak) |")
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    for r in rows:
        pk = r["peak_wall_to_n"]
        lines.append(f"| {r['spacing_m']:g} | {r['dt_s']:g} | {r['seed']} | {r['device']} "
                     f"| {r['noise_wall_to_n']:.1f} ({100 * r['noise_wall_to_n'] / pk:.1f} %) | {len(r['impulses'])} "
                     f"| {r['impact_peak_mean_n']:.0f} ({r['impact_peak_sd_n']:.0f}) "
                     f"| {r['impulse_mean_n_s']:.2f} ({r['impulse_sd_n_s']:.2f}) "
                     f"| {r['impulse_only_rms']:.1f} ({100 * r['impulse_only_rms'] / pk:.1f} %) |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--options", nargs="+", default=list(OPTIONS), choices=list(OPTIONS))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS), help="seeds of the initial jitter")
    ap.add_argument("--gentle", action="store_true", help="also the gentle flow, A = 2 mm at 1.2 Hz (first seed)")
    ap.add_argument("--label", default="", help="write noise-options-LABEL.json instead of noise-options.json")
    ap.add_argument("--flows", action="store_true", help="the defaults' noise against amplitude and frequency")
    ap.add_argument("--keep", action="store_true", help="with --flows (--bands): keep the rows of noise-flows.json "
                    "(noise-bands.json) already there (same A, f, l0; same l0, dt, seed) and run only the others")
    ap.add_argument("--phase-split", action="store_true", help="split the noise into its phase-locked part and the rest")
    ap.add_argument("--bands", action="store_true", help="the reference case's noise by frequency band, over l0 and dt")
    ap.add_argument("--sweeps", nargs="+", metavar="DIR", help="summarise finished runs of the reference case, run nothing")
    ap.add_argument("--t-to", type=float, default=7.5, help="with --sweeps: the common window's end [s] (default 7.5)")
    ap.add_argument("--impacts", nargs="+", metavar="DIR", help="the impacts of finished runs of the reference case "
                    "(each half period's largest residual and its impulse, over 2 s <= t <= --t-to), run nothing")
    args = ap.parse_args(argv)
    commit = source_commit()   # "+modified" where the code differs from the commit
    if args.impacts:
        rows = [impacts_row(d, t_to=args.t_to) for d in args.impacts]
        rows.sort(key=lambda r: (-r["spacing_m"], -r["dt_s"], r["seed"] != 12345, r["seed"]))
        return write_noise_result(f"noise-impacts{'-' + args.label if args.label else ''}", "noise --impacts", commit,
                                  rows, summarise_impacts(rows))
    if args.sweeps:
        rows = [sweep_row(d, t_to=args.t_to) for d in args.sweeps]
        rows.sort(key=lambda r: (-r["spacing_m"], r["seed"] != 12345, r["seed"]))
        name = f"noise-sweeps{'-' + args.label if args.label else ''}"
        plot_sweeps(rows, ROOT / "docs" / f"{name}.png")
        return write_noise_result(name, "noise --sweeps", commit, rows, summarise_sweeps(rows),
                                  figure=f"docs/{name}.png")
    if args.bands:
        key = lambda r: (r.get("spacing_m", r.get("spacing")), r.get("dt_s", r.get("dt")), r["seed"],   # noqa: E731
                         tuple(sorted(dict(r.get("overrides", ())).items())))
        kept = kept_rows(ROOT / "benchmarks" / "results" / "noise-bands.json", args.keep)
        done = {key(r) for r in kept}
        todo = sorted((c for c in BANDS if c not in done), key=lambda c: (c[0], c[1]))   # the finest first
        rows = kept + [{**r, "commit": commit} for r in run_tasks(
            [("bands", {"spacing": sp, "dt": dt, "seed": k, "overrides": o}) for sp, dt, k, o in todo], args.jobs, one)]
        rows.sort(key=lambda r: (-key(r)[0], bool(key(r)[3]), -key(r)[1], r["seed"] != 12345))
        return write_noise_result("noise-bands", "noise --bands", commit, rows, summarise_bands(rows))
    if args.phase_split:
        todo = sorted(SPLITS, key=lambda c: c[2])   # the finest first
        rows = [{**r, "commit": commit} for r in run_tasks(
            [("split", {"amplitude": a, "frequency": f, "spacing": sp, "seed": k}) for a, f, sp, k in todo], args.jobs, one)]
        rows.sort(key=lambda r: (-r["amplitude_m"], -r["frequency_hz"], -r["spacing_m"], r["seed"] != 12345))
        return write_noise_result("noise-phase-split", "noise --phase-split", commit, rows, summarise_splits(rows))
    if args.flows:
        key = lambda r: (r.get("spacing_m", r.get("spacing", 0.01)), r.get("amplitude_m", r.get("amplitude")),   # noqa: E731
                         r.get("frequency_hz", r.get("frequency")))
        kept = kept_rows(ROOT / "benchmarks" / "results" / "noise-flows.json", args.keep)
        done = {key(r) for r in kept}
        todo = [("flow", {"amplitude": a, "frequency": f, "spacing": sp}) for a, f, sp in FLOWS if (sp, a, f) not in done]
        rows = kept + [{**r, "commit": commit} for r in run_tasks(todo, args.jobs, one)]
        rows.sort(key=lambda r: (-key(r)[0], *key(r)[1:]))
        return write_noise_result("noise-flows", "noise --flows", commit, rows, summarise_flows(rows))
    tasks = [("forced", {"option": o, "seed": s}) for o in args.options for s in args.seeds]
    tasks += [("decay", {"option": o, "seed": s}) for o in args.options for s in args.seeds]
    if args.gentle:
        tasks += [("forced", {"option": o, "seed": args.seeds[0], "amplitude": 0.002}) for o in args.options]
    rows = run_tasks(tasks, args.jobs, one)
    return write_noise_result(f"noise-options{'-' + args.label if args.label else ''}", "noise", commit, rows,
                              summarise(rows, args.options), seeds=args.seeds,
                              options={o: OPTIONS[o] for o in args.options})

if __name__ == "__main__":
    raise SystemExit(main())
