# (Experiment record, 2026-12-25, eleventh session: a prototype, loaded with PATCHES=fluid-reference-boundary-2026-12-25.py.)
"""Prototype: the relaxed density reference of a fluid row counts its boundary neighbours at the lattice's weight.

density_reference = 'relaxed' (the 3D default) takes n_ref = ratio n0 (ratio = 0.98615 in 3D) for every fluid row,
as if its whole neighbourhood were the relaxed liquid's.  Beside a wall part of that neighbourhood is wall and dummy
particles, which do not relax: at its true density a fluid particle there has n = ratio (n0 - B_i) + B_i, B_i its
boundary neighbours' part of n*.  So the density term sees a liquid at its true density beside a wall as compressed
by (1 - ratio) B_i / n_ref and pushes it off the wall.  (The wall rows already take their own boundary part out of the
ratio: Simulation._reference_density.)  This prototype gives each fluid row n_ref,i = ratio n0 + (1 - ratio) B_i in
the PPE source, B_i from the step's n* pairs; the thresholds keep ratio n0.  NumPy only; a no-op with the lattice's n0
(2D)."""
import numpy as np

import solver.simulation as S

_orig_init = S.Simulation.__init__


def __init__(self, cfg, backend):
    _orig_init(self, cfg, backend)
    n0 = self.n0["number_density"]
    ratio = self.n_reference_fluid / n0
    if ratio == 1.0:
        return
    be, src, state = backend, self.source, {}
    number_density = be.number_density

    def number_density_stashed(nb):
        out = number_density(nb)
        state["boundary"] = np.bincount(nb.fb.i, be._w(nb.fb, "number_density"), minlength=be.nf)
        return out

    def source(div, n_star, n_ref, rho, dt, gamma):
        ref = np.array(n_ref, dtype=float, copy=True)
        ref[:be.nf] = ratio * n0 + (1.0 - ratio) * state["boundary"]
        return src(div, n_star, ref, rho, dt, gamma)

    be.number_density = number_density_stashed
    self.source = source


S.Simulation.__init__ = __init__
