# (Experiment record, 2026-12-25, thirteenth session: a prototype, loaded with PATCHES=near-surface-divergence-2026-12-25.py.)
"""Prototype: eq. 7's divergence normalised by the row's own kernel sum where the free surface cuts the kernel off.

eq. 7 takes d / n0 for every row, so on a support the surface cuts short a linear velocity field's divergence reads
n_i / n0 of its value (n_i = sum_j W_ij over the divergence's own neighbours, fluid and wall), while the PPE's
Laplacian ('local' normalisation) is normalised by its own support.  Here the fluid rows with n* < DIV_LIMIT n_ref
(default 0.97) take d / n_i instead (zeroth order; the sixth session of 2026-12-22 tried it for the force noise,
not for f1).  NumPy backend only."""
import os

import numpy as np

import solver.backend_numpy as B

LIMIT = float(os.environ.get("DIV_LIMIT", "0.97"))


def _install(cls):
    orig = cls.divergence

    def divergence(self, nb, vel, walls="full"):
        out = orig(self, nb, vel, walls)
        nf, k = self.nf, nb.n_fw
        w, wb = self._w(nb.ff, "gradient"), self._w(nb.fb, "gradient")
        n_div = (np.bincount(nb.ff.i, w, minlength=nf) + np.bincount(nb.ff.j, w, minlength=nf)
                 + np.bincount(nb.fb.i[:k], wb[:k], minlength=nf))
        n_star = self.number_density(nb)[:nf]
        near = n_star < LIMIT * self.s.n0["number_density"]   # (the lattice n0: the prototype does not see n_ref)
        scale = np.where(near & (n_div > 0), self.s.n0["gradient"] / np.maximum(n_div, 1e-300), 1.0)
        out = out.copy()
        out[:nf] *= scale
        return out

    cls.divergence = divergence


for name in dir(B):
    obj = getattr(B, name)
    if isinstance(obj, type) and hasattr(obj, "divergence") and obj.__module__ == B.__name__:
        _install(obj)
