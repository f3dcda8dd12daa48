"""(Experiment record, 2026-12-25, tenth session.)  The 2D half-full cylinder's free decay (benchmarks.convergence's
decay: tilt 0.05 rad, 8 s, dt = 0.1 l0) for one variant: a prototype patch (PATCHES, from this folder, with its
environment) and/or numerics overrides (NUMERICS, JSON); seeds and spacings from the command line.
usage (repository root): python decays-patched-2026-12-25.py OUT.json L0[,L0...] SEED[,SEED...] [JOBS]"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from sweepmps.cli import one_blas_thread  # noqa: E402

os.environ.update(one_blas_thread(os.environ))
from reference_case import load_patches  # noqa: E402

load_patches(os.environ.get("PATCHES", ""))
import benchmarks.convergence as conv  # noqa: E402

if "NUMERICS" in os.environ:
    os.environ[conv.SET_ENV] = os.environ["NUMERICS"]

if __name__ == "__main__":
    out = sys.argv[1]
    spacings = [float(x) for x in sys.argv[2].split(",")]
    seeds = [int(x) for x in sys.argv[3].split(",")]
    jobs = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    # (twelfth session) TILT [rad]: the starting tilt (default benchmarks.convergence's 0.05)
    tilt = float(os.environ.get("TILT", 0.05))
    tasks = [("decay", {"spacing": s, "seed": k, "fill": 0.5, "old": False, "t_end": 8.0, "tilt": tilt})
             for s in spacings for k in seeds]
    rows = conv.run_tasks(tasks, jobs)
    variant = {"patches": os.environ.get("PATCHES", ""), "numerics": json.loads(os.environ.get("NUMERICS", "{}")),
               "wall_repulsion": os.environ.get("WALL_REPULSION", ""), "tilt": tilt}
    json.dump({"experiment": "decays-patched", "variant": variant, "commit": conv.source_commit(), "rows": rows},
              open(out, "w"), indent=1, default=float)
    for r in rows:
        print(r["spacing"], r["seed"], "f1 %+.3f %%, zeta %.3f %%" % (100 * r["f1_error"], 100 * r["damping_ratio"]))
