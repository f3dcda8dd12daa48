# (Experiment record, 2026-12-25, twelfth session: a prototype, loaded with PATCHES=density-term-interior-2026-12-25.py.)
"""Prototype: eq. 7's density term only in the fluid rows with n* >= DM_LIMIT n_ref (default 0.97); the others take
n* = n_ref in the source, i.e. the divergence term alone.  The third session's density-term-2026-12-23.py as a patch
without its command line: the near-surface rows' n* deficit is the kernel cut off by the free surface, not a
compression, and the density term reads it as one.  Both backends' arrays (xp from the backend)."""
import os

import solver.simulation as S

LIMIT = float(os.environ.get("DM_LIMIT", "0.97"))
_orig_init = S.Simulation.__init__


def __init__(self, cfg, backend):
    _orig_init(self, cfg, backend)
    sim, src = self, self.source

    def source(div, n_star, n_ref, rho, dt, gamma):
        xp, nf, ref = sim.xp, sim.nf, sim.n_reference_fluid
        n_eff = n_star.copy()
        n_eff[:nf] = xp.where(n_star[:nf] >= LIMIT * ref, n_star[:nf], ref)
        return src(div, n_eff, n_ref, rho, dt, gamma)

    self.source = source


S.Simulation.__init__ = __init__
