"""The initial particles: one lattice of spacing l0, sorted by the scene into fluid, wall and dummy.

Particles sit on one lattice of spacing l0, chosen by the signed distance
phi (negative inside the liquid's domain) to the tank's inner surface:

* fluid  : phi < 0 and below the initial free surface;
* wall   : 0 <= phi < l0 (one layer, solved in the PPE);
* dummy  : l0 <= phi < l0 + re_max (number density and pressure gradient only).

The lattice is offset by half a spacing from the walls of the box and from the
rest free surface, so that each fluid particle stands for one cell of volume
l0^D and the liquid's volume equals N_fluid l0^D.

What depends on the tank's shape -- the signed distance, where the lattice is
anchored, where the liquid starts, and wall layers off the lattice -- is asked
of the scene (:mod:`solver.scenes`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import CaseConfig
from .scenes import Scene

__all__ = ["FLUID", "WALL", "DUMMY", "ParticleSet", "Lattice", "build_particles"]

FLUID, WALL, DUMMY = 0, 1, 2


@dataclass
class ParticleSet:
    """The initial particles: positions [m] and type codes, fluid first, then wall, then dummy."""

    positions: np.ndarray
    kinds: np.ndarray
    n_fluid: int
    n_wall: int
    n_dummy: int
    full_lattice: np.ndarray = None   # lattice sites of the tank filled to the top (wall reference density)

    @property
    def n_total(self) -> int:
        return self.positions.shape[0]


@dataclass
class Lattice:
    """The lattice sites around a scene, as the scene's :meth:`Scene.place_particles` sees them."""

    points: np.ndarray   # (N, D) sites [m]
    phi: np.ndarray      # the scene's signed distance at the sites [m]
    axes: list           # the sites' coordinates along each axis [m]
    spacing: float       # l0 [m]
    thickness: float     # l0 + re_max: how deep the wall and dummy layers reach behind the surface [m]


def _axis_points(lo: float, hi: float, anchor: float, l0: float) -> np.ndarray:
    """Lattice coordinates anchor + (i + 1/2) l0 covering [lo, hi]."""
    i0 = math.floor((lo - anchor) / l0) - 1
    i1 = math.ceil((hi - anchor) / l0) + 1
    return anchor + (np.arange(i0, i1 + 1) + 0.5) * l0


def build_particles(cfg: CaseConfig, scene: Scene) -> ParticleSet:
    """Fill the scene's lattice with fluid particles, and the layers behind the tank's surface with
    wall and dummy particles (``numerics.wall_layout``: lattice sites, or a layout of the scene's own,
    such as rings that follow a cylinder's surface).

    On the lattice layout every site within l0 + re_max of the tank's surface is a fluid, wall or
    dummy site, so a wall particle of a tank full of liquid has the complete lattice neighbourhood
    (n = n0), on a staircase wall too; the simulation corrects the walls' reference density for any
    other layout (its ``full_lattice``).
    """
    n = cfg.numerics
    l0, d = n.spacing, n.dimension
    re_max = max(n.re_number_density, n.re_gradient, n.re_laplacian) * l0
    thickness = l0 + re_max
    lo = scene.centre - scene.half_extent - thickness
    hi = scene.centre + scene.half_extent + thickness
    anchors = scene.lattice_anchors(l0)
    axes = [_axis_points(lo[k], hi[k], anchors[k], l0) for k in range(d)]
    grids = np.meshgrid(*axes, indexing="ij")
    p = np.stack([g.ravel() for g in grids], axis=1)
    phi = scene.signed_distance(p)
    in_liquid = scene.initial_liquid(p, math.tan(cfg.excitation.initial_tilt))
    fluid_p, wall_p, dummy_p, full = scene.place_particles(Lattice(p, phi, axes, l0, thickness), in_liquid,
                                                           n.wall_layout)
    jitter = n.initial_jitter
    if jitter > 0:
        # a seeded disorder of the fluid lattice: the same case always starts the same way
        rng = np.random.default_rng(n.seed)
        moved = fluid_p + rng.uniform(-jitter, jitter, fluid_p.shape) * l0
        inside = scene.signed_distance(moved) < -1e-6 * l0
        fluid_p = np.where(inside[:, None], moved, fluid_p)
    order = [fluid_p, wall_p, dummy_p]
    kinds = np.concatenate([np.full(len(a), k, np.int8) for k, a in zip((FLUID, WALL, DUMMY), order)])
    return ParticleSet(np.concatenate(order), kinds, len(fluid_p), len(wall_p), len(dummy_p), full)
