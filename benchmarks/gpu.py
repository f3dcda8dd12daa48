"""Benchmark of the CuPy backend on the reference 3D case (one GPU); prints a table, writes JSON.

    python benchmarks/gpu.py [--steps 1000] [--warmup 400] [--out DIR]

The reference case: 3D horizontal cylinder (D 0.47 m, L 0.94 m, half full), spacing 0.01 m
(~141 k particles, ~99 k PPE unknowns), dt 5e-4 s, the default sway (A 0.015 m, f 1.2 Hz).
After ``--warmup`` steps (the sloshing state) it times ``--steps`` steps with CUDA events between
steps (GPU timeline, host syncs included), then a profiled stretch with events around each backend
call (per-phase breakdown), CG per-iteration costs of both CG paths on a captured PPE, the float32
and mixed precisions (error vs float64 over the first steps) and, optionally, NumPy's ms/step.
Each part has a time cap.  Results go to DIR/gpu-<card>.json and benchmarks/results/gpu-<card>.json.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

PHASES = {"neighbours": "neighbour search", "number_density": "density+surface",
          "f_vector_norm": "density+surface", "fluid_wall_contact": "density+surface",
          "divergence": "PPE assembly", "ppe_matrix": "PPE assembly", "pcg": "CG",
          "viscous_acceleration": "update: viscosity", "collision": "update: collision",
          "pressure_gradient": "update: pressure gradient"}


def make_cfg(dim, spacing, dt, precision="float64"):
    from solver.config import config_from_dict
    return config_from_dict({"numerics": {"dimension": dim, "spacing": spacing, "dt": dt, "t_end": 1e3,
                                          "precision": precision}})


def commit_id():
    c = os.environ.get("SWEEPMPS_COMMIT")
    if c:
        return c
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except Exception:
        return "unknown"


def advance(sim, n, cap_s, events=None, iters=None, forces=None):
    """Run up to n steps (stopping after cap_s seconds), as Simulation.run does (checks every check_every)."""
    import cupy as cp
    t0 = time.perf_counter()
    done = 0
    for _ in range(n):
        r = sim.step()
        if sim.steps % sim.backend.check_every == 0:
            sim.check(r["dt"])
        if iters is not None:
            iters.append(r["cg_iterations"])
        if forces is not None:
            forces.append(r["force"])
        if events is not None:
            e = cp.cuda.Event()
            e.record()
            events.append(e)
        done += 1
        if time.perf_counter() - t0 > cap_s:
            break
    cp.cuda.get_current_stream().synchronize()
    return done, time.perf_counter() - t0


def step_times(events):
    import cupy as cp
    return np.array([cp.cuda.get_elapsed_time(a, b) for a, b in zip(events[:-1], events[1:])])


def instrument(backend, records, captured):
    """Wrap the backend's operators with CUDA events (no syncs)."""
    import cupy as cp
    for name, phase in PHASES.items():
        f = getattr(backend, name)

        def wrapper(*a, _f=f, _phase=phase, _name=name, **k):
            e0 = cp.cuda.Event()
            e0.record()
            out = _f(*a, **k)
            e1 = cp.cuda.Event()
            e1.record()
            records.append((_phase, e0, e1))
            if _name == "pcg":
                captured["pcg"] = a
            return out
        setattr(backend, name, wrapper)


def uninstrument(backend):
    for name in PHASES:
        if name in backend.__dict__:
            delattr(backend, name)


def cg_bench(backend, args, n_short=5, n_long=None):
    """us per iteration of a CG path: (time(n_long) - time(n_short)) / (n_long - n_short), tol unreachable."""
    import cupy as cp
    a, b, x0, diag, _tol, _maxiter = args
    n_long = n_long or (205 if backend.cg_path == "fast" else 35)
    out = {}
    for m in (n_short, n_long):
        best = []
        for _ in range(3):
            backend._last_iters = m
            cp.cuda.get_current_stream().synchronize()
            t0 = time.perf_counter()
            backend.pcg(a, b, x0, diag, 1e-300, m)
            cp.cuda.get_current_stream().synchronize()
            best.append(time.perf_counter() - t0)
        out[m] = min(best)
    return 1e6 * (out[n_long] - out[n_short]) / (n_long - n_short)


def card_slug(name):
    low = name.lower()
    for k in ("h100", "h200", "a100", "l40s", "l4", "v100"):
        if k in low:
            return k
    return re.sub(r"[^a-z0-9]+", "-", low).strip("-") or "gpu"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dimension", type=int, default=3)
    ap.add_argument("--spacing", type=float, default=0.01)
    ap.add_argument("--dt", type=float, default=5e-4)
    ap.add_argument("--warmup", type=int, default=400)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--profile-steps", type=int, default=200)
    ap.add_argument("--cap", type=float, default=120.0, help="seconds for the timed run")
    ap.add_argument("--precisions", default="mixed,float32")
    ap.add_argument("--precision-steps", type=int, default=200)
    ap.add_argument("--precision-cap", type=float, default=60.0)
    ap.add_argument("--numpy-steps", type=int, default=0)
    ap.add_argument("--out", default=os.environ.get("OUT", "."))
    args = ap.parse_args(argv)

    import cupy as cp
    from solver.backend import make_backend
    from solver.simulation import Simulation

    t_start = time.perf_counter()
    cfg = make_cfg(args.dimension, args.spacing, args.dt)
    be = make_backend("cupy")
    t0 = time.perf_counter()
    sim = Simulation(cfg, be)
    setup_s = time.perf_counter() - t0
    print(f"device {be.device_name}; {sim.nf} fluid + {sim.nw} wall + {sim.nd} dummy particles; setup {setup_s:.1f} s",
          flush=True)
    t0 = time.perf_counter()
    w_done, w_s = advance(sim, args.warmup, args.cap)
    print(f"warm-up: {w_done} steps in {w_s:.1f} s (t = {sim.t:.3f} s)", flush=True)

    # timed run
    ev0 = cp.cuda.Event()
    ev0.record()
    events, iters = [ev0], []
    builds0 = be.n_builds
    done, wall_s = advance(sim, args.steps, args.cap, events=events, iters=iters)
    ms = step_times(events)
    res = {
        "card": card_slug(be.device_name), "device_name": be.device_name, "commit": commit_id(),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "case": "horizontal_cylinder (D 0.47 m, L 0.94 m, fill 0.5), sway A 0.015 m f 1.2 Hz",
        "dimension": args.dimension, "spacing": args.spacing, "dt": args.dt, "precision": "float64",
        "cg_path": be.cg_path, "n_particles": sim.nf + sim.nw + sim.nd, "n_fluid": sim.nf, "n_wall": sim.nw,
        "n_dummy": sim.nd, "ppe_rows": sim.nf + sim.nw, "setup_s": round(setup_s, 2),
        "warmup_steps": w_done, "t_start_s": round(sim.t - done * args.dt, 4), "steps_measured": done,
        "ms_per_step": float(np.median(ms)), "ms_per_step_mean": float(ms.mean()),
        "ms_per_step_p10": float(np.percentile(ms, 10)), "ms_per_step_p90": float(np.percentile(ms, 90)),
        "wall_ms_per_step": 1e3 * wall_s / max(done, 1),
        "cg_iterations": float(np.mean(iters)), "cg_iterations_median": float(np.median(iters)),
        "neighbour_rebuilds": be.n_builds - builds0, "target_ms_per_step": 2.0,
    }
    res["ms_per_cg_iteration_all_in"] = res["ms_per_step"] / max(res["cg_iterations_median"], 1)
    print(f"timed: {done} steps, median {res['ms_per_step']:.3f} ms/step (mean {res['ms_per_step_mean']:.3f}), "
          f"CG {res['cg_iterations']:.1f} it/step, {res['neighbour_rebuilds']} rebuilds", flush=True)

    # profiled stretch: per-phase breakdown
    records, captured = [], {}
    instrument(be, records, captured)
    ev0 = cp.cuda.Event()
    ev0.record()
    pev, piters = [ev0], []
    pdone, _ = advance(sim, args.profile_steps, args.cap / 2, events=pev, iters=piters)
    uninstrument(be)
    total = float(step_times(pev).sum())
    phases = {}
    for phase, e0, e1 in records:
        phases[phase] = phases.get(phase, 0.0) + cp.cuda.get_elapsed_time(e0, e1)
    phases = {k: v / max(pdone, 1) for k, v in phases.items()}
    per_step = total / max(pdone, 1)
    update = per_step - sum(v for k, v in phases.items() if not k.startswith("update"))
    res["phases_ms_per_step"] = {
        "neighbour search": phases.get("neighbour search", 0.0),
        "density+surface": phases.get("density+surface", 0.0),
        "PPE assembly": phases.get("PPE assembly", 0.0),
        "CG": phases.get("CG", 0.0),
        "update (everything else)": update,
        "  of which viscosity": phases.get("update: viscosity", 0.0),
        "  of which collision": phases.get("update: collision", 0.0),
        "  of which pressure gradient": phases.get("update: pressure gradient", 0.0),
        "total (profiled)": per_step,
    }
    res["profiled_steps"] = pdone
    res["profiled_cg_iterations"] = float(np.mean(piters)) if piters else 0.0
    if piters:
        res["cg_ms_per_iteration_in_steps"] = phases.get("CG", 0.0) / max(np.mean(piters), 1)

    # CG paths on the last captured PPE
    if "pcg" in captured:
        try:
            a = captured["pcg"]
            res["cg_fast_us_per_iteration"] = cg_bench(be, a)
            be.cg_path = "cupyx"
            res["cg_cupyx_us_per_iteration"] = cg_bench(be, a)
            be.cg_path = "fast"
            res["ppe_nnz"] = a[0].nnz()
        except Exception as exc:  # report, keep the rest
            res["cg_bench_error"] = repr(exc)
            be.cg_path = "fast"

    # precisions: error of the force vs float64 over the first steps, and speed
    prec = []
    if args.precisions:
        budget = args.precision_cap
        ref_f = None
        for p in ["float64"] + [q for q in args.precisions.split(",") if q]:
            if budget <= 0:
                break
            t1 = time.perf_counter()
            try:
                s2 = Simulation(make_cfg(args.dimension, args.spacing, args.dt, p), make_backend("cupy"))
                e0 = cp.cuda.Event()
                e0.record()
                ev, it, fo = [e0], [], []
                n2, _ = advance(s2, args.precision_steps, budget, events=ev, iters=it, forces=fo)
                f = np.array([cp.asnumpy(x) for x in fo], float)
                row = {"precision": p, "steps": n2, "ms_per_step": float(np.median(step_times(ev)[n2 // 2:])),
                       "cg_iterations": float(np.mean(it))}
                if p == "float64":
                    ref_f = f
                elif ref_f is not None:
                    m = min(len(f), len(ref_f))
                    row["force_rel_err_vs_float64"] = float(np.max(np.abs(f[:m] - ref_f[:m])) /
                                                            max(np.max(np.abs(ref_f[:m])), 1e-300))
                prec.append(row)
                del s2
            except Exception as exc:
                prec.append({"precision": p, "error": repr(exc)})
            budget -= time.perf_counter() - t1
    res["precisions"] = prec

    if args.numpy_steps > 0:
        from solver.backend_numpy import NumpyBackend
        s3 = Simulation(cfg, NumpyBackend())
        s3.step()
        t1 = time.perf_counter()
        for _ in range(args.numpy_steps):
            s3.step()
        res["numpy_ms_per_step_from_rest"] = 1e3 * (time.perf_counter() - t1) / args.numpy_steps

    res["benchmark_s"] = round(time.perf_counter() - t_start, 1)
    # table
    print(f"\n{'quantity':44s} value")
    for k in ("device_name", "commit", "n_particles", "ppe_rows", "ppe_nnz", "steps_measured", "ms_per_step",
              "ms_per_step_p10", "ms_per_step_p90", "wall_ms_per_step", "cg_iterations",
              "ms_per_cg_iteration_all_in", "cg_ms_per_iteration_in_steps", "cg_fast_us_per_iteration",
              "cg_cupyx_us_per_iteration", "neighbour_rebuilds", "numpy_ms_per_step_from_rest"):
        if k in res:
            v = res[k]
            print(f"{k:44s} {v:.4g}" if isinstance(v, float) else f"{k:44s} {v}")
    for k, v in res["phases_ms_per_step"].items():
        print(f"phase {k:38s} {v:.4f} ms/step")
    for row in prec:
        print("precision", row)
    name = f"gpu-{res['card']}.json"
    text = json.dumps(res, indent=2)
    for d in (args.out, os.path.join(ROOT, "benchmarks", "results")):
        try:
            os.makedirs(d, exist_ok=True)
            with open(os.path.join(d, name), "w") as f:
                f.write(text + "\n")
        except OSError as exc:
            print(f"could not write {d}/{name}: {exc}", file=sys.stderr)
    return res


if __name__ == "__main__":
    main()
