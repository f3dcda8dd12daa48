"""The CuPy CG's iterations replayed as CUDA graphs against launching each kernel, one machine, one state.

    python -m benchmarks.gpu_cg_graph [--out DIR]

For the 2D and 3D reference cases (benchmarks/gpu.py's configuration: l0 = 0.01 m, dt = 5e-4 s, A = 15 mm,
1.2 Hz) one CuPy run to t0 (2D 1.0 s, 3D 0.3 s) gives a sloshing state; from it, simulations with each
launch configuration step in turn, twice each (2D 1000 steps, 3D 300): ms per step, CG iterations per step.
The configurations: ``direct`` (each CG kernel launched from Python), ``graph`` (cg_check iterations
replayed as a CUDA graph) and ``graph, B blocks`` (the CG kernels looping grid-stride over B blocks, so
fewer atomics on the scalars).  Then, on a PPE captured at that state, microseconds per CG iteration
(benchmarks.gpu.cg_bench) against the number of blocks.  Writes DIR/gpu-cg-graph-<card>.json and
benchmarks/results/ too.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os

import numpy as np

from benchmarks.gpu import ROOT, advance, card_slug, cg_bench, commit_id, reference_cfg


def main(argv=None):
    import cupy as cp
    from solver.cuda.backend_cupy import CupyBackend
    from solver.driver import run
    from solver.simulation import Simulation

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "benchmarks", "results"))
    args = ap.parse_args(argv)
    name = CupyBackend().device_name
    res = {"benchmark": "gpu_cg_graph", "device_name": name, "commit": commit_id(),
           "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"), "rows": []}
    for dim, t0, n in ((2, 1.0, 1000), (3, 0.3, 300)):
        base = Simulation(reference_cfg(dim), CupyBackend())
        run(base, t_end=t0)
        state = base.state()
        del base
        sm = cp.cuda.runtime.getDeviceProperties(0)["multiProcessorCount"]
        configs = (("direct", False, 0), ("graph", True, 0), (f"graph, {4 * sm} blocks", True, 4 * sm))
        for rep in range(2):
            for label, graph, blocks in configs:
                be = CupyBackend(cg_graph=graph)
                be.cg_blocks = blocks
                s = Simulation(reference_cfg(dim), be)
                s.load_state(state)
                advance(s, 20)                       # compiles, captures, warms the allocator
                s.load_state(state)
                its = []
                done, wall = advance(s, n, iters=its)
                row = {"dim": dim, "from_t": t0, "steps": done, "config": label, "cg_graph": graph, "cg_blocks": blocks,
                       "repeat": rep, "ms_per_step": 1e3 * wall / done,
                       "cg_iterations_per_step": float(np.mean(its)), "graph_in_use": s.backend.cg_graph}
                res["rows"].append(row)
                print(json.dumps(row), flush=True)
        # us per CG iteration against the number of blocks, on the PPE of one step from the state
        be = CupyBackend()
        s = Simulation(reference_cfg(dim), be)
        s.load_state(state)
        captured = {}
        pcg = be.pcg

        def grab(*a):
            captured["args"] = a
            return pcg(*a)
        be.pcg = grab
        s.step()
        be.pcg = pcg
        for blocks in (0, 16 * sm, 8 * sm, 4 * sm, 2 * sm, sm):
            be.cg_blocks = blocks
            us = cg_bench(be, captured["args"])
            res["rows"].append({"dim": dim, "cg_blocks": blocks, "cg_us_per_iteration": us,
                                "ppe_rows": captured["args"][0].n})
            print(f"{dim}D CG, {blocks or 'all'} blocks: {us:.2f} us per iteration", flush=True)
    for dim in (2, 3):
        ms = {}
        for r in res["rows"]:
            if r["dim"] == dim and "config" in r:
                ms.setdefault(r["config"], []).append(r["ms_per_step"])
        res[f"{dim}d_ms_per_step_mean"] = {k: float(np.mean(v)) for k, v in ms.items()}
        print(f"{dim}D ms per step: " + ", ".join(f"{k} {np.mean(v):.2f}" for k, v in ms.items()), flush=True)
    fname = f"gpu-cg-graph-{card_slug(name)}.json"
    for d in {args.out, os.path.join(ROOT, "benchmarks", "results")}:
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, fname), "w") as f:
            json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
