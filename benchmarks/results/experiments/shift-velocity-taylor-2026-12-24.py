# (Experiment record, 2026-12-24, eighth session: a prototype of the NumPy backend, loaded through
# reference_case.load_patches / PATCHES=shift-velocity-taylor-2026-12-24.py.)
"""Prototype: the shifted particle's velocity re-interpolated to where it moves, u_i += (dr_i . grad) u_i
(Xu et al. 2009's Taylor correction), the velocity gradient from the fluid pairs with their own corrective matrix
(exact for a linear velocity field on any arrangement; walls left out, so the wall's no-slip does not enter),
on the step's pair geometry and the corrected velocity u^{n+1}.  SHIFT_TAYLOR_SCOPE: "all" (default) or
"interior" (none on the rows the shifting treats as near-surface)."""
import os
import numpy as np
import solver.simulation as S
from solver import operators as ops

_init = S.Simulation.__init__
SCOPE = os.environ.get("SHIFT_TAYLOR_SCOPE", "all")


def velocity_gradient(be, nb, vel):
    """G_i[a, b] = d u_a / d x_b over the fluid pairs, with their own moment matrix, shape (Nf, D, D)."""
    nf, d = be.nf, be.dim
    i, j, rij = nb.ff.i, nb.ff.j, nb.ff.rij
    f = be._w(nb.ff, "gradient") / np.maximum(nb.ff.r ** 2, 1e-30)
    du = vel[j] - vel[i]
    m = np.zeros((nf, d, d)); s = np.zeros((nf, d, d))
    for a in range(d):
        for b in range(d):
            t = rij[:, a] * rij[:, b] * f
            m[:, a, b] = np.bincount(i, t, minlength=nf) + np.bincount(j, t, minlength=nf)
            t2 = du[:, a] * rij[:, b] * f
            s[:, a, b] = np.bincount(i, t2, minlength=nf) + np.bincount(j, t2, minlength=nf)
    n0 = be.s.n0["gradient"]
    c = ops.correction_matrix(np, (d / n0) * m, 1e-3)
    return np.einsum("nab,nbc->nac", (d / n0) * s, c)


def __init__(self, *a, **k):
    _init(self, *a, **k)
    shifter, hard_wall, stash = self.shifter, self._hard_wall, {}

    def shift(be, nb, vectors, surf_f, n_star, n0, n, l0):
        dr = shifter(be, nb, vectors, surf_f, n_star, n0, n, l0)
        stash.update(nb=nb, dr=dr, near=n_star < n.f_vector_density_limit * n0)
        return dr

    def wall(pos, vel):
        dr = stash.pop("dr", None)
        if dr is not None:
            nf = self.nf
            g = velocity_gradient(self.backend, stash["nb"], vel)
            du = np.einsum("nab,nb->na", g, dr)
            if SCOPE == "interior":
                du[stash["near"]] = 0.0
            vel = vel.copy()
            vel[:nf] += du.astype(vel.dtype)
        return hard_wall(pos, vel)

    self.shifter, self._hard_wall = shift, wall


S.Simulation.__init__ = __init__
