"""How the liquid's pressure force on the tank is read, by name (``output.wall_force``).

* ``pair_reaction``    -- the eq. 4 pair terms between fluid and wall/dummy particles,
  V0 sum (D/n0) (P_i + P_j) r_ij W / r^2 with V0 = l0^D: the exact reaction of the
  symmetric gradient, a consistent estimate otherwise.
* ``surface_integral`` -- the integral of the pressure over the tank's exact inner surface:
  each surface element (``Scene.surface_quadrature``, size l0/4) takes the pressure of its
  nearest wall particle, extrapolated from the particle to the element by the normal
  momentum balance at a wall at rest, P_s = P_w + rho (g - a_tank) . (r_s - r_w); dry wall
  particles (out of the PPE or at P = 0) give nothing.  Set up once: per wall particle the
  sum of its elements' area vectors S_w and their mean offset d_w, so that each step costs
  F = sum_w S_w max(P_w + rho b . d_w, 0) over the wetted wall particles; the moment about the
  centre of rotation takes each patch's force at its centroid.

The viscous wall stress is added to either by the simulation.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .registry import registry

WALL_FORCES, register_wall_force = registry()


@register_wall_force("pair_reaction")
class PairReaction:
    def __init__(self, scene, wall_positions, l0, dimension, backend):
        self.volume = l0 ** dimension * scene.force_scale

    def __call__(self, xp, wall_pressure, pair_sum, density, body, centre):
        """(force (D,), moment (3,) about ``centre``: not defined by the pair terms, NaN)."""
        return self.volume * pair_sum, xp.full(3, xp.nan)


@register_wall_force("surface_integral")
class SurfaceIntegral:
    def __init__(self, scene, wall_positions, l0, dimension, backend):
        pts, vec = scene.surface_quadrature(0.25 * l0)
        _, owner = cKDTree(wall_positions).query(pts)
        nw, d = len(wall_positions), dimension
        area = np.linalg.norm(vec, axis=1)
        s = np.zeros((nw, d))
        off = np.zeros((nw, d))
        for k in range(d):
            s[:, k] = np.bincount(owner, vec[:, k], minlength=nw)
            off[:, k] = np.bincount(owner, area * (pts[:, k] - wall_positions[owner, k]), minlength=nw)
        a_w = np.bincount(owner, area, minlength=nw)
        off /= np.maximum(a_w, 1e-300)[:, None]
        used = np.flatnonzero(a_w > 0)   # wall particles that own a piece of the surface
        self.index = backend.asarray(used, dtype=np.int64)
        self.area_vectors = backend.asarray(s[used])
        self.offsets = backend.asarray(off[used])
        self.centroids = backend.asarray(wall_positions[used] + off[used])   # where each patch's force acts
        self.dim = d

    def __call__(self, xp, wall_pressure, pair_sum, density, body, centre):
        """(force (D,) [N], moment (3,) about ``centre`` [N m], tank frame; 2D: the moment about x)."""
        from .motion import project
        p_w = wall_pressure[self.index]
        b = body if body.ndim == 1 else body[self.index]
        p_s = xp.where(p_w > 0, xp.maximum(p_w + density * project(xp, self.offsets, b), 0.0), 0.0)
        df = p_s[:, None] * self.area_vectors
        arm = self.centroids - centre
        if self.dim == 2:
            mx = xp.sum(arm[:, 0] * df[:, 1] - arm[:, 1] * df[:, 0])
            moment = xp.stack([mx, xp.zeros_like(mx), xp.zeros_like(mx)])
        else:
            moment = xp.sum(xp.cross(arm, df), axis=0)
        return p_s @ self.area_vectors, moment
