"""Cost estimates of a job's cases (particles x steps) and the ``--dry-run`` table.

The runner orders its queue by these costs (largest first, so that the last
case to start is a small one) and the progress line turns them into a time left.
Estimating also validates what only the built scene can tell (probe
coordinates, a scene holding no fluid), so it runs before anything is written.
"""

from __future__ import annotations

import json
import math

from sweepfiles.jobfile import Job

from .errors import UserError


def estimate_costs(job: Job) -> dict:
    """case_id -> {n_fluid, n_wall, n_dummy, n_particles, steps, cost}; cost ~ particles x steps.

    Particle sets come from :func:`solver.geometry.build_particles` (cached per geometry).
    """
    from solver.geometry import build_particles
    from solver.scenes import make_scene

    cache, out = {}, {}
    for c in job.cases:
        cfg = c.config
        dim = cfg.numerics.dimension
        for pt in cfg.output.probes:
            if not isinstance(pt, tuple) or len(pt) != dim:
                raise UserError(f"{job.path}: output.probes: expected points of {dim} coordinates "
                                f"([[y, z], ...] in 2D, [[x, y, z], ...] in 3D), got {list(cfg.output.probes)!r}")
        d = cfg.to_dict()
        key = json.dumps([d["tank"], d["numerics"], d["excitation"]["initial_tilt"]], sort_keys=True)
        if key not in cache:
            ps = build_particles(cfg, make_scene(cfg))
            cache[key] = (int(ps.n_fluid), int(ps.n_wall), int(ps.n_dummy))
        nf, nw, nd = cache[key]
        if nf == 0:
            raise UserError(f"{job.path}: case {c.case_id}: the scene holds no fluid particle "
                            f"(check tank.fill and numerics.spacing)")
        steps = int(math.ceil(cfg.numerics.t_end / cfg.numerics.dt - 1e-9))
        n = nf + nw + nd
        out[c.case_id] = {"n_fluid": nf, "n_wall": nw, "n_dummy": nd, "n_particles": n, "steps": steps,
                          "cost": float(n) * steps}
    return out


def dry_run_lines(job: Job, costs: dict) -> list[str]:
    """The ``--dry-run`` table: one line per case (id, particles, steps, cost, swept values) and the total."""
    lines = [f"{job.path}: {len(job.cases)} case(s); swept: {', '.join(job.sweep_keys) or 'nothing'}"]
    width = max((len(c.case_id) for c in job.cases), default=7)
    lines.append(f"{'case_id':<{width}}  {'particles':>10}  {'fluid':>9}  {'steps':>8}  {'cost':>10}  values")
    total = 0.0
    for c in job.cases:
        k = costs[c.case_id]
        total += k["cost"]
        vals = " ".join(f"{key}={v}" for key, v in c.values.items())
        lines.append(f"{c.case_id:<{width}}  {k['n_particles']:>10}  {k['n_fluid']:>9}  {k['steps']:>8}  "
                     f"{k['cost']:>10.3g}  {vals}")
    lines.append(f"total cost {total:.3g} particle-steps")
    return lines
