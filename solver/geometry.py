"""Scenes: the tank's surface as a signed distance, and the initial particles.

Coordinates are the tank's frame.  In 3D the axes are (x, y, z): the
cylinder's axis along x, the sway along y, gravity along -z.  In 2D the scene
is the y-z cross-section and positions are (y, z).

Particles sit on one lattice of spacing l0, chosen by the signed distance
phi (negative inside the liquid's domain) to the tank's inner surface:

* fluid  : phi < 0 and below the initial free surface;
* wall   : 0 <= phi < l0 (one layer, solved in the PPE);
* dummy  : l0 <= phi < l0 + re_max (number density and pressure gradient only).

The lattice is offset by half a spacing from the walls of the box and from the
rest free surface, so that each fluid particle stands for one cell of volume
l0^D and the liquid's volume equals N_fluid l0^D.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import CaseConfig

FLUID, WALL, DUMMY = 0, 1, 2


@dataclass(frozen=True)
class Scene:
    """A tank shape: its signed distance and what the outputs need to know of it."""

    name: str
    dimension: int
    half_extent: np.ndarray      # half sizes of the bounding box of the inner surface [m]
    centre: np.ndarray           # centre of that bounding box [m]
    z_fill: float                # rest free-surface height [m]
    fill_depth: float            # rest liquid depth [m]
    force_scale: float           # 2D: length of the tank out of plane [m]; 3D: 1
    radius: float = 0.0          # cylinder radius [m]
    length: float = 0.0          # along x for the cylinder (3D) [m]

    def signed_distance(self, p, xp=np):
        """phi(p) [m]: negative inside the tank, zero on its inner surface (exact for both shapes)."""
        if self.name == "horizontal_cylinder":
            if self.dimension == 2:
                return xp.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2) - self.radius
            d_r = xp.sqrt(p[:, 1] ** 2 + p[:, 2] ** 2) - self.radius
            d_x = xp.abs(p[:, 0]) - 0.5 * self.length
            outside = xp.sqrt(xp.maximum(d_r, 0) ** 2 + xp.maximum(d_x, 0) ** 2)
            return xp.minimum(xp.maximum(d_r, d_x), 0.0) + outside
        q = xp.abs(p - xp.asarray(self.centre)) - xp.asarray(self.half_extent)
        outside = xp.sqrt(xp.sum(xp.maximum(q, 0.0) ** 2, axis=1))
        return xp.minimum(q.max(axis=1), 0.0) + outside

    def outward_normal(self, p, h: float, xp=np):
        """Unit gradient of phi at points p, by central differences of step h [m]."""
        d = p.shape[1]
        cols = []
        for k in range(d):
            e = xp.zeros(d, dtype=p.dtype)
            e[k] = h
            cols.append(self.signed_distance(p + e, xp) - self.signed_distance(p - e, xp))
        g = xp.stack(cols, axis=1)
        return g / xp.maximum(xp.sqrt(xp.sum(g * g, axis=1, keepdims=True)), 1e-300)


def make_scene(cfg: CaseConfig) -> Scene:
    t, d = cfg.tank, cfg.numerics.dimension
    if t.shape == "horizontal_cylinder":
        r = 0.5 * t.diameter
        z_fill = -r + t.fill * t.diameter
        half = np.array([0.5 * t.length, r, r])[3 - d:]
        return Scene("horizontal_cylinder", d, half, np.zeros(d), z_fill, t.fill * t.diameter,
                     t.length if d == 2 else 1.0, radius=r, length=t.length)
    half = np.array([0.5 * t.width, 0.5 * t.length, 0.5 * t.height])[3 - d:]
    centre = np.array([0.0, 0.0, 0.5 * t.height])[3 - d:]
    if t.shape == "dam_break":
        return Scene("dam_break", d, half, centre, t.column_height, t.column_height, t.width if d == 2 else 1.0)
    return Scene("box", d, half, centre, t.fill * t.height, t.fill * t.height, t.width if d == 2 else 1.0)


@dataclass
class ParticleSet:
    """The initial particles: positions [m] and type codes, fluid first, then wall, then dummy."""

    positions: np.ndarray
    kinds: np.ndarray
    n_fluid: int
    n_wall: int
    n_dummy: int

    @property
    def n_total(self) -> int:
        return self.positions.shape[0]


def _axis_points(lo: float, hi: float, anchor: float, l0: float) -> np.ndarray:
    """Lattice coordinates anchor + (i + 1/2) l0 covering [lo, hi]."""
    i0 = math.floor((lo - anchor) / l0) - 1
    i1 = math.ceil((hi - anchor) / l0) + 1
    return anchor + (np.arange(i0, i1 + 1) + 0.5) * l0


def build_particles(cfg: CaseConfig, scene: Scene) -> ParticleSet:
    """Fill the scene's lattice with fluid, wall and dummy particles.

    Every lattice site within l0 + re_max of the tank's surface is a fluid, wall or dummy site, so
    a wall particle of a tank full of liquid has the complete lattice neighbourhood (n = n0), on a
    staircase wall too.
    """
    n = cfg.numerics
    l0, d = n.spacing, n.dimension
    re_max = max(n.re_number_density, n.re_gradient, n.re_laplacian) * l0
    thickness = l0 + re_max
    lo = scene.centre - scene.half_extent - thickness
    hi = scene.centre + scene.half_extent + thickness
    if scene.name == "horizontal_cylinder":
        # x (3D): cells from the end caps; y: symmetric about the axis (points at +-l0/2, ...)
        anchors = ([-0.5 * scene.length] if d == 3 else []) + [0.0]
    else:
        anchors = [scene.centre[k] - scene.half_extent[k] for k in range(d - 1)]
    # z: the rest free surface is a cell boundary
    anchors.append(scene.z_fill)
    axes = [_axis_points(lo[k], hi[k], anchors[k], l0) for k in range(d)]
    grids = np.meshgrid(*axes, indexing="ij")
    p = np.stack([g.ravel() for g in grids], axis=1)
    phi = scene.signed_distance(p)
    tilt = math.tan(cfg.excitation.initial_tilt)
    y = p[:, d - 2]
    z = p[:, d - 1]
    if scene.name == "dam_break":
        y0 = scene.centre[d - 2] - scene.half_extent[d - 2]
        in_liquid = (y < y0 + cfg.tank.column_width) & (z < scene.z_fill)
    else:
        in_liquid = z < scene.z_fill + tilt * y
    fluid = (phi < 0) & in_liquid
    wall = (phi >= 0) & (phi < l0)
    dummy = (phi >= l0) & (phi < thickness)
    fluid_p = p[fluid]
    jitter = n.initial_jitter
    if jitter > 0:
        # a fixed-seed disorder of the fluid lattice: the same case always starts the same way
        rng = np.random.default_rng(12345)
        moved = fluid_p + rng.uniform(-jitter, jitter, fluid_p.shape) * l0
        inside = scene.signed_distance(moved) < -1e-6 * l0
        fluid_p = np.where(inside[:, None], moved, fluid_p)
    order = [fluid_p, p[wall], p[dummy]]
    kinds = np.concatenate([np.full(len(a), k, np.int8) for k, a in zip((FLUID, WALL, DUMMY), order)])
    return ParticleSet(np.concatenate(order), kinds, int(fluid.sum()), int(wall.sum()), int(dummy.sum()))


def default_probes(scene: Scene, l0: float) -> np.ndarray:
    """Wall pressure probes [m]: the bottom, 45 degrees below the axis and the rest waterline's height."""
    d = scene.dimension
    if scene.name == "horizontal_cylinder":
        r = scene.radius
        pts = [(0.0, -r), (-r * math.sqrt(0.5), -r * math.sqrt(0.5)), (r * math.sqrt(0.5), -r * math.sqrt(0.5)),
               (-r, 0.0), (r, 0.0)]
    else:
        hy = scene.half_extent[d - 2]
        zf = scene.z_fill
        pts = [(0.0, 0.0), (-hy, 0.1 * zf), (hy, 0.1 * zf), (-hy, 0.5 * zf), (hy, 0.5 * zf)]
    pts = np.array(pts)
    if d == 3:
        pts = np.concatenate([np.zeros((len(pts), 1)), pts], axis=1)
    return pts


def default_gauges(scene: Scene) -> np.ndarray:
    """Free-surface gauge positions y [m]: near both walls and at the centre."""
    d = scene.dimension
    half = scene.radius if scene.name == "horizontal_cylinder" else scene.half_extent[d - 2]
    if scene.name == "horizontal_cylinder":
        # at the rest waterline of a partly filled circle the wall is at |y| = w
        w = math.sqrt(max(scene.radius ** 2 - scene.z_fill ** 2, 0.0))
        half = w
    return np.array([-0.85 * half, 0.0, 0.85 * half]) + (scene.centre[d - 2] if scene.name != "horizontal_cylinder" else 0)
