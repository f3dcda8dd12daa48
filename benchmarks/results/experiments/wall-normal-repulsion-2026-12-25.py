# (Experiment record, 2026-12-25, tenth session: a prototype, NumPy only, not kept; loaded with
# PATCHES=wall-normal-repulsion-2026-12-25.py by decay-box-2026-12-25.py and the convergence studies' workers.)
"""Prototype: the corrected gradient's repulsion, eps (P_i - P^_i) C_i sum_b e_ib, taken along the wall's normal
for the fluid-boundary pairs.  A fluid particle that slides along a wall of particles sees that wall's lattice
pass under it, and the repulsion's sum over the wall pairs then has a tangential part that changes sign with its
offset along the wall: a corrugation, which the 3D box's end walls suggest damps the flow that slides along them
(gradient_repulsion 0.5 -> 0.2 takes zeta 5.32 -> 4.34 % and f1 +2.19 -> +1.17 % in the 0.1 m wide box).  Here
each boundary pair's repulsion keeps only its component along the outward normal at the boundary particle
(a dummy: its nearest wall particle's), so that the wall still repels, but only across itself; the difference
part P_j - P_i, exact for linear fields, is untouched.  WALL_REPULSION = 'normal' (default) or 'none' (no
repulsion from boundary pairs at all, for comparison)."""
import os

import numpy as np

import solver.backend_numpy as B
import solver.operators as ops
import solver.simulation as S
from solver.gradients import GRADIENT_MODELS

MODE = os.environ.get("WALL_REPULSION", "normal")
_orig_init = S.Simulation.__init__


def __init__(self, cfg, backend):
    _orig_init(self, cfg, backend)
    walls = self.particles.positions[self.nf:self.nf + self.nw]
    n_wall = self.scene.outward_normal(walls, 1e-3 * self.l0)
    backend._boundary_normals = np.concatenate([n_wall, n_wall[self.dummy_nearest]])


def pressure_gradient(self, nb, p_fw, p_dummy, model="symmetric", repulsion=1.0, wall_repulsion="full"):
    """The model's gradient less the boundary pairs' repulsion C_i sum_b eps (P_i - P^_i) e_ib, plus that
    repulsion with each e_ib projected on its boundary particle's normal (MODE 'normal') or none of it ('none')."""
    grad, wall = _orig_grad(self, nb, p_fw, p_dummy, model, repulsion)
    spec = GRADIENT_MODELS[model]
    if not (spec.corrected and spec.pressure_term == "min_difference") or MODE == "full":
        return grad, wall
    nf, d, n0 = self.nf, self.dim, self.s.n0["gradient"]
    i, j, bi, bj = nb.ff.i, nb.ff.j, nb.fb.i, nb.fb.j
    eb = np.stack(self._weighted_directions(nb.fb, "gradient", 2)[:d], axis=1)       # (pairs, D)
    p_b = np.concatenate([p_fw[nf:], p_dummy])
    w, wb = self._w(nb.ff, "gradient"), self._w(nb.fb, "gradient")
    p_min = ops.neighbourhood_min(np, p_fw[:nf], i, j, w > 0, p_fw.take(j), p_fw.take(i), bi, wb > 0, p_b.take(bj))
    rep_b = repulsion * (p_fw.take(bi) - p_min.take(bi))
    normals = self._boundary_normals.take(bj, axis=0)
    kept = np.sum(eb * normals, axis=1)[:, None] * normals if MODE == "normal" else 0.0 * eb
    removed = np.stack([np.bincount(bi, rep_b * (eb - kept)[:, k], minlength=nf) for k in range(d)], axis=1)
    return grad - (d / n0) * np.einsum("nkl,nl->nk", self.correction_matrix(nb), removed), wall


_orig_grad = B.NumpyBackend.pressure_gradient
S.Simulation.__init__ = __init__
B.NumpyBackend.pressure_gradient = pressure_gradient
