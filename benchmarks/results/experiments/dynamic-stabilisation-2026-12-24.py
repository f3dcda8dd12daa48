"""(Experiment record, 2026-12-24, fifth session.)  A stabiliser set by the pairs' overlap instead of the collision model.

At l0 = 0.0025 the collision model's reach makes the impacts' force noise (docs/accuracy.md, "The collision
model's reach").  This prototype, after Tsuruta, Khayyer & Gotoh's dynamic stabilisation (2013; written here
from its idea, not its text: the distance and the mass weights as below), replaces the collision model's
restitution of the approach speed by a velocity that restores every pair's separation to d = DIST l0 within one
step, whatever its speed:  dv_i = -sum_j w_ij (d - r_ij) / dt e_ij over pairs with r_ij < d, e_ij = (r_j - r_i)
/ r_ij, w = 1/2 for two fluid particles (momentum conserved), 1 against a wall or dummy particle (fixed); dt is
numerics.dt (the adaptive step is below it in a few per cent of the steps).  NumPy only, registered at run time
as numerics.stabiliser = "overlap_prototype"; not part of the solver.
Run from the repository root:
    python benchmarks/results/experiments/dynamic-stabilisation-2026-12-24.py OUT SEED DIST
(the 2D reference case, 1.2 Hz, l0 = 0.0025, dt = 2.5e-4 s, 5 s, 1-ms output), then
    python -m benchmarks.noise --sweeps OUT ... --t-to 5.0
"""
import os
import sys

from sweepmps.cli import one_blas_thread

os.environ.update(one_blas_thread(os.environ))   # as `sweepmps run`, before NumPy loads

import numpy as np  # noqa: E402

from solver import stabilisers  # noqa: E402

DIST = float(sys.argv[3]) if len(sys.argv) > 3 else 0.5


@stabilisers.register_stabiliser("overlap_prototype")
def overlap_prototype(backend, nb, vel, numerics, l0):
    nf, d, dt = backend.nf, DIST * l0, numerics.dt
    dv = np.zeros_like(vel)
    wall_impulse = np.zeros(vel.shape[1])
    g = nb.ff
    m = g.r < d
    if m.any():
        i, j, e = g.i[m], g.j[m], g.rij[m] / g.r[m, None]
        push = (0.5 * (d - g.r[m]) / dt)[:, None] * e
        for k in range(vel.shape[1]):
            dv[:, k] -= np.bincount(i, push[:, k], nf) - np.bincount(j, push[:, k], nf)
    g = nb.fb
    m = g.r < d
    if m.any():
        i, e = g.i[m], g.rij[m] / g.r[m, None]
        push = ((d - g.r[m]) / dt)[:, None] * e
        for k in range(vel.shape[1]):
            dv[:, k] -= np.bincount(i, push[:, k], nf)
        wall_impulse = push.sum(axis=0)
    return dv, wall_impulse


if __name__ == "__main__":
    import sweepmps

    out, seed = sys.argv[1], int(sys.argv[2])
    sweepmps.run("jobs/kobayashi_2d.toml", out=out, backend="numpy", overrides={
        "excitation.frequency": [1.2], "numerics.spacing": 0.0025, "numerics.dt": 2.5e-4, "numerics.t_end": 5.0,
        "numerics.seed": seed, "numerics.stabiliser": "overlap_prototype", "output.interval": 0.001,
        "output.checkpoint_interval": 0.25})
