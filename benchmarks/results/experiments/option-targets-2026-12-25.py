"""(Experiment record, 2026-12-25, tenth session.)  The targets that no benchmark's --set reaches, for one set of
numerics overrides (NUMERICS, JSON; default: every operator at r^n and the mean-velocity position update):

  stress   the seeded reruns of the full stress suite's adaptive cases (dt_0.002 / dt_0.004 ladder and A x3,
           seeds 12345 / 1 / 2, as stress-amplitude-x3-seeds-2026-12-24.py): do they run to the end?
  impact   benchmarks.impact's flat and arriving faces at l0 = 0.005 / 0.0025 (/ 0.00125 with FINE=1)
  dam      benchmarks.dam_break at l0 = 0.005 / 0.0025 / 0.00125
  forced   the reference sway (A = 15 mm, 1.2 Hz, l0 = 0.01, 10 s) over seeds 12345 / 1 / 2: peak, raw noise
  rest     benchmarks.convergence's liquid at rest (cylinder and box, 1 s; rest_long: 10 s), l0 = 0.01
  sway     benchmarks.convergence's small sway (A = 5 mm, 0.8 / 1.0 / 1.5 Hz, seed 12345, 10 s), l0 = 0.01

PATCHES (space-separated, from this folder, with their own environment) loads prototypes first; NUMERICS '{}' runs
the defaults.

usage (repository root): python option-targets-2026-12-25.py WHAT OUT.json [JOBS]"""
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
from sweepmps.cli import one_blas_thread  # noqa: E402

os.environ.update(one_blas_thread(os.environ))
from concurrent.futures import ProcessPoolExecutor  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference_case import load_patches  # noqa: E402

load_patches(os.environ.get("PATCHES", ""))      # before the pool forks: its workers inherit the patches

NUMERICS = json.loads(os.environ.get("NUMERICS", json.dumps({"operator_positions": "current",
                                                             "position_update": "mean_velocity"})))
LABEL = "options"


def stress_one(task):
    seed, t_end, case = task
    from benchmarks.stress import run_stress, stress_cases
    tab = {k: dict(v) for k, v in dict(stress_cases(False, 0.1))[case].items()}
    tab["numerics"].update(adaptive_dt=True, seed=seed, t_end=t_end, **NUMERICS)
    row, _, _ = run_stress(f"{case}_adaptive", tab, "numpy")
    return dict(row, seed=seed, numerics=NUMERICS)


def impact_one(task):
    import benchmarks.impact as imp
    imp.MODELS[LABEL] = (NUMERICS, 0.1)
    r = imp.impact(LABEL, *task)
    r.pop("series_t"), r.pop("series_force_n")
    return r


def dam_one(task):
    import benchmarks.dam_break as db
    db.MODELS[LABEL] = NUMERICS
    db.STEP_PER_SPACING[LABEL] = db.STEP_PER_SPACING["defaults"]
    r = db.collapse(LABEL, task)
    return r


def convergence_one(task):
    import benchmarks.convergence as conv
    os.environ[conv.SET_ENV] = json.dumps(NUMERICS)
    return conv.one(task)


if __name__ == "__main__":
    what, out = sys.argv[1], sys.argv[2]
    jobs = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    if what == "stress":
        tasks = [(s, 12.0, c) for c in ("dt_0.002", "amplitude_x3") for s in (12345, 1, 2)]
        tasks += [(s, 6.0, "dt_0.004") for s in (12345, 1, 2)]
        fn = stress_one
    elif what == "impact":
        spacings = (0.005, 0.0025, 0.00125) if os.environ.get("FINE") == "1" else (0.005, 0.0025)
        tasks, fn = [(g, s) for s in spacings for g in ("flat", "arrival")], impact_one
    elif what == "dam":
        tasks, fn = [0.00125, 0.0025, 0.005], dam_one
    elif what == "forced":
        tasks = [("forced_reference", {"spacing": 0.01, "seed": s, "old": False, "t_end": 10.0}) for s in (12345, 1, 2)]
        fn = convergence_one
    elif what == "rest":
        import benchmarks.convergence as conv
        tasks = [("rest", {"tank": t, "old": False}) for t in (conv.CYL, conv.BOX)]
        tasks += [("rest_long", {"tank": t, "old": False}) for t in (conv.CYL, conv.BOX)]
        fn = convergence_one
    elif what == "sway":
        tasks = [("forced_small", {"frequency": f, "old": False, "t_end": 10.0}) for f in (0.8, 1.0, 1.5)]
        fn = convergence_one
    else:
        raise SystemExit(f"unknown WHAT {what!r}: stress, impact, dam, forced, rest or sway")
    rows = []
    with ProcessPoolExecutor(jobs) as pool:
        for r in pool.map(fn, tasks):
            rows.append(r)
            short = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items() if not isinstance(v, list)}
            print(short, flush=True)
            json.dump({"experiment": f"option-targets {what}", "numerics": NUMERICS, "patches": os.environ.get("PATCHES", ""),
                       "wall_repulsion": os.environ.get("WALL_REPULSION", ""), "date": time.strftime("%Y-%m-%d"),
                       "rows": rows}, open(out, "w"), indent=1, default=float)
