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

    def liquid_volume(self) -> float:
        """The rest liquid's exact volume [m^3] (2D: area times force_scale), which sets the particle mass."""
        if self.name == "horizontal_cylinder":
            r, c = self.radius, self.z_fill
            area = c * math.sqrt(max(r * r - c * c, 0.0)) + r * r * math.asin(max(min(c / r, 1.0), -1.0)) \
                + 0.5 * math.pi * r * r
            return area * (self.length if self.dimension == 3 else self.force_scale)
        return float(np.prod(2 * self.half_extent[:-1])) * self.fill_depth * self.force_scale

    def surface_quadrature(self, h: float):
        """Points on the tank's inner surface and their outward area vectors n dA [m^2], elements of size ~h.

        The wall force integrates the pressure over these (2D: per metre times force_scale).
        """
        d = self.dimension
        if self.name == "horizontal_cylinder":
            r = self.radius
            m = max(8, int(math.ceil(2 * math.pi * r / h)))
            th = (np.arange(m) + 0.5) * 2 * math.pi / m
            ring = np.stack([np.cos(th), np.sin(th)], axis=1)
            if d == 2:
                return r * ring, ring * (2 * math.pi * r / m * self.force_scale)
            nx = max(1, int(math.ceil(self.length / h)))
            x = -0.5 * self.length + (np.arange(nx) + 0.5) * self.length / nx
            pts = [np.column_stack([np.repeat(x, m), np.tile(r * ring, (nx, 1))])]
            vec = [np.column_stack([np.zeros(nx * m), np.tile(ring * (2 * math.pi * r / m * self.length / nx), (nx, 1))])]
            nr = max(1, int(math.ceil(r / h)))
            for side in (-1.0, 1.0):   # end caps: rings of equal width, ~h long elements
                for k in range(nr):
                    rm = (k + 0.5) * r / nr
                    mk = max(4, int(math.ceil(2 * math.pi * rm / h)))
                    tk = (np.arange(mk) + 0.5) * 2 * math.pi / mk
                    area = math.pi * (((k + 1) * r / nr) ** 2 - (k * r / nr) ** 2) / mk
                    pts.append(np.column_stack([np.full(mk, side * 0.5 * self.length), rm * np.cos(tk), rm * np.sin(tk)]))
                    vec.append(np.column_stack([np.full(mk, side * area), np.zeros(mk), np.zeros(mk)]))
            return np.concatenate(pts), np.concatenate(vec)
        pts, vec = [], []
        lo, hi = self.centre - self.half_extent, self.centre + self.half_extent
        for k in range(d):
            others = [q for q in range(d) if q != k]
            axes = []
            for q in others:
                nq = max(1, int(math.ceil((hi[q] - lo[q]) / h)))
                axes.append(lo[q] + (np.arange(nq) + 0.5) * (hi[q] - lo[q]) / nq)
            grids = np.meshgrid(*axes, indexing="ij") if axes else []
            area = float(np.prod([(hi[q] - lo[q]) / len(a) for q, a in zip(others, axes)])) * self.force_scale
            for side, level in ((-1.0, lo[k]), (1.0, hi[k])):
                p = np.zeros((grids[0].size if grids else 1, d))
                for q, g in zip(others, grids):
                    p[:, q] = g.ravel()
                p[:, k] = level
                v = np.zeros_like(p)
                v[:, k] = side * area
                pts.append(p)
                vec.append(v)
        return np.concatenate(pts), np.concatenate(vec)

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
    full_lattice: np.ndarray = None   # lattice sites of the tank filled to the top (wall reference density)

    @property
    def n_total(self) -> int:
        return self.positions.shape[0]


def _axis_points(lo: float, hi: float, anchor: float, l0: float) -> np.ndarray:
    """Lattice coordinates anchor + (i + 1/2) l0 covering [lo, hi]."""
    i0 = math.floor((lo - anchor) / l0) - 1
    i1 = math.ceil((hi - anchor) / l0) + 1
    return anchor + (np.arange(i0, i1 + 1) + 0.5) * l0


def build_particles(cfg: CaseConfig, scene: Scene) -> ParticleSet:
    """Fill the scene's lattice with fluid particles, and the layers behind the tank's surface with
    wall and dummy particles (``numerics.wall_layout``: lattice sites, or rings that follow a
    cylinder's surface).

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
    wall_p, dummy_p = p[(phi >= 0) & (phi < l0)], p[(phi >= l0) & (phi < thickness)]
    full = p[phi < 0]   # the lattice of a full tank: the reference neighbourhood of the wall particles
    fluid_p = p[fluid]
    if scene.name == "horizontal_cylinder" and n.wall_layout == "conformal":
        wall_p, dummy_p, full = _conformal_cylinder_walls(scene, p, phi, axes, l0, thickness)
        fluid_p = _fill_curved_edge(scene, p, phi, in_liquid, l0)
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


def _fill_curved_edge(scene: Scene, p, phi, in_liquid, l0: float):
    """Fluid sites of a cylinder whose count times l0^D is the liquid's exact volume.

    The sites inside the circle hold about 1 % less than the circle's area at l0 = 0.01 (the staircase
    edge); behind conformal walls that liquid would spread and its level sink (by 2.3 mm at rest).  So
    the lattice sites just outside the surface (0 <= phi < l0/2), nearest first, are taken too until
    there are round(V / l0^D), and every site closer than l0/4 to the surface is moved inward along
    the normal to l0/4.
    """
    target = int(round(scene.liquid_volume() / (l0 ** scene.dimension * scene.force_scale)))
    inside = in_liquid & (phi < 0)
    band = np.flatnonzero(in_liquid & (phi >= 0) & (phi < 0.5 * l0))
    extra = band[np.argsort(phi[band], kind="stable")[:max(target - np.count_nonzero(inside), 0)]]
    q = np.concatenate([p[inside], p[extra]])
    phi_q = scene.signed_distance(q)
    near = phi_q > -0.25 * l0
    if near.any():
        normal = scene.outward_normal(q[near], 1e-3 * l0)
        q[near] -= (phi_q[near] + 0.25 * l0)[:, None] * normal
    return q


def _conformal_cylinder_walls(scene: Scene, p, phi, axes, l0: float, thickness: float):
    """Wall and dummy layers of a cylinder that follow its surface: rings at r = R + (k + 1/2) l0
    (k = 0 the wall layer) with points l0 apart along the circle; in 3D one ring per lattice plane
    x along the axis, and the end caps (|x| > L/2) from the lattice as before.

    On the lattice the wall layer's distance from the curved surface varies between 0 and l0 around
    the circle and with l0, which moves the free-decay frequency by several percent
    (docs/accuracy.md); rings put every wall particle half a spacing outside the surface.
    """
    r0, d = scene.radius, scene.dimension

    def ring(rk):
        m = int(round(2 * math.pi * rk / l0))
        th = (np.arange(m) + 0.5) * 2 * math.pi / m
        return np.stack([rk * np.cos(th), rk * np.sin(th)], axis=1)

    layers = int(math.ceil(thickness / l0 - 0.5))
    rings = [(k, ring(r0 + (k + 0.5) * l0)) for k in range(layers)]
    # the reference neighbourhood of a full tank: the same rings continued inside the surface
    inner = np.concatenate([ring(r0 - (k + 0.5) * l0) for k in range(layers)])
    if d == 2:
        walls = [q for k, q in rings if k == 0]
        dummies = [q for k, q in rings if k > 0]
        full = inner
    else:
        xs = axes[0][np.abs(axes[0]) < 0.5 * scene.length]
        lift = lambda q: np.column_stack([np.repeat(xs, len(q)), np.tile(q, (len(xs), 1))])  # noqa: E731
        cap = np.abs(p[:, 0]) > 0.5 * scene.length
        walls = [lift(q) for k, q in rings if k == 0] + [p[cap & (phi >= 0) & (phi < l0)]]
        dummies = [lift(q) for k, q in rings if k > 0] + [p[cap & (phi >= l0) & (phi < thickness)]]
        deep = (phi < 0) & (np.hypot(p[:, 1], p[:, 2]) < r0 - layers * l0)
        full = np.concatenate([lift(inner), p[deep]])
    return np.concatenate(walls), np.concatenate(dummies), full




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
