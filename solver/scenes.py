"""Scenes: one class per tank type, registered by name (``tank.shape``) in :data:`SCENES`.

Coordinates are the tank's frame.  In 3D the axes are (x, y, z): the
cylinder's axis along x, the sway along y, gravity along -z.  In 2D the scene
is the y-z cross-section and positions are (y, z).

A scene is built from the ``[tank]`` table and the dimension
(``SCENES[name](tank, dimension)``, or :func:`make_scene` from a whole case) and
answers everything the solver and the analysis need to know of the tank's
shape: the signed distance to its inner surface and the outward normal, where
the particle lattice is anchored and which sites become fluid, wall and dummy
particles (:func:`solver.geometry.build_particles` runs the lattice and asks
the scene), the rest free surface, the liquid's exact volume, the surface
quadrature of the wall force, the default probes and gauges, its sizes, the
2D force scale, the cross-section for linear theory
(:mod:`analysis.linear`), and the checks of its own ``[tank]`` fields.

Nothing outside this module asks which tank it is: a new tank type is one new
subclass of :class:`Scene` here, decorated with ``@register_scene("name")``;
``tank.shape`` accepts every registered name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Mapping

import numpy as np

from .errors import ConfigError
from .operators import floor_tiny
from .registry import registry

SCENES, _register = registry()


def register_scene(name: str):
    """Class decorator: registers a :class:`Scene` subclass as ``tank.shape = name`` and sets its ``name``
    (and its ``title``, unless the class gives one)."""
    def deco(cls):
        cls.name = name
        if "title" not in cls.__dict__:
            cls.title = name
        return _register(name)(cls)
    return deco


def scene_class(name: str) -> type["Scene"]:
    """The scene class registered as ``name``; ValueError naming the known ones otherwise."""
    try:
        return SCENES[name]
    except KeyError:
        raise ValueError(f"tank.shape: unknown scene {name!r} (known: {', '.join(SCENES)})") from None


def make_scene(cfg: "CaseConfig") -> "Scene":
    """The scene of a case: its ``tank.shape`` built from ``[tank]`` in ``numerics.dimension``."""
    return scene_class(cfg.tank.shape)(cfg.tank, cfg.numerics.dimension)


# ------------------------------------------------------------ cross-sections for linear theory
@dataclass(frozen=True)
class CircularSegment:
    """The rest liquid in a circle of radius R about the origin, below z_f = -R + 2 R fill."""

    radius: float   # [m]
    fill: float     # depth over the diameter [-]
    size: float     # the section's characteristic size [m] (tolerances)


@dataclass(frozen=True)
class RectangularSection:
    """The rest liquid in a rectangle: |y| <= length / 2, 0 <= z <= depth."""

    length: float   # along the sway y [m]
    depth: float    # [m]
    size: float     # the section's characteristic size [m] (tolerances)


# ------------------------------------------------------------------------------- the base
class Scene:
    """A tank's inner surface and its rest liquid; subclasses are the tank types.

    Attributes set by every subclass: ``dimension``, ``half_extent`` and ``centre`` (the bounding box
    of the inner surface [m]), ``z_fill`` (rest free-surface height [m]), ``fill_depth`` (rest liquid
    depth [m]) and ``force_scale`` (2D: the tank's length out of the plane [m], by which the 2D force
    and volume are multiplied; 3D: 1).  ``tank`` is the ``[tank]`` table it was built from.
    """

    name: ClassVar[str] = ""
    title: ClassVar[str] = ""    # how reports name the tank type

    dimension: int
    half_extent: np.ndarray
    centre: np.ndarray
    z_fill: float
    fill_depth: float
    force_scale: float

    def __init__(self, tank, dimension: int):
        self.tank, self.dimension = tank, dimension

    # ------------------------------------------- what a [tank] table says, before any scene is built
    @classmethod
    def out_of_plane_length(cls, tank) -> float:
        """The tank's length out of the y-z plane [m]: the 2D force and volume are per this length."""
        raise NotImplementedError

    @classmethod
    def linear_section(cls, tank):
        """The rest liquid's y-z cross-section for linear sloshing theory (:class:`CircularSegment`,
        :class:`RectangularSection`), or None where linear theory about a rest state does not apply."""
        return None

    @classmethod
    def dimensions_text(cls, tank: Mapping) -> str:
        """The tank's sizes in words, from a ``[tank]`` table as a dict (reports, ``sweepmps theory``)."""
        return f"{tank.get('length')} x {tank.get('width')} x {tank.get('height')} m"

    # ------------------------------------------------------------------------------ the checks
    def check(self) -> None:
        """Checks of the scene's own ``[tank]`` fields against each other (ConfigError naming the key)."""

    @property
    def characteristic_size(self) -> float:
        """The tank's largest inner size [m]: sets the default speed limit 10 sqrt(g size)."""
        raise NotImplementedError

    @property
    def smallest_size(self) -> float:
        """The narrowest inner size [m] of the section, which numerics.spacing must resolve."""
        raise NotImplementedError

    # ------------------------------------------------------------------------------- geometry
    def signed_distance(self, p, xp=np):
        """phi(p) [m]: negative inside the tank, zero on its inner surface (exact)."""
        raise NotImplementedError

    def outward_normal(self, p, h: float, xp=np):
        """Unit gradient of phi at points p, by central differences of step h [m]."""
        d = p.shape[1]
        cols = []
        for k in range(d):
            e = xp.zeros(d, dtype=p.dtype)
            e[k] = h
            cols.append(self.signed_distance(p + e, xp) - self.signed_distance(p - e, xp))
        g = xp.stack(cols, axis=1)
        return g / floor_tiny(xp, xp.sqrt(xp.sum(g * g, axis=1, keepdims=True)))

    def liquid_volume(self) -> float:
        """The rest liquid's exact volume [m^3] (2D: area times force_scale), which sets the particle mass."""
        raise NotImplementedError

    def surface_quadrature(self, h: float):
        """Points on the tank's inner surface and their outward area vectors n dA [m^2], elements of size ~h.

        The wall force integrates the pressure over these (2D: per metre times force_scale).
        """
        raise NotImplementedError

    # ------------------------------------------------------------------------ the particles
    def lattice_anchors(self, l0: float) -> list:
        """Per axis, a coordinate [m] that lies half a spacing from the lattice sites (of spacing ``l0``): a cell
        boundary.

        The last (z) is the rest free surface, so that each fluid particle below it stands for one cell.
        """
        raise NotImplementedError

    def initial_liquid(self, p, slope: float):
        """Mask of the points p that start in the liquid (inside the tank or not): below the rest free
        surface, tilted by ``slope`` = tan(excitation.initial_tilt) about the axis y = 0."""
        d = self.dimension
        return p[:, d - 1] < self.z_fill + slope * p[:, d - 2]

    def place_particles(self, lattice: "Lattice", in_liquid, wall_layout: str):
        """Fluid, wall and dummy positions, and the sites of the tank filled to the top (the reference
        neighbourhood of the wall particles), from the lattice: fluid where phi < 0 in the liquid,
        wall where 0 <= phi < l0, dummy where l0 <= phi < l0 + re_max.  ``wall_layout`` names the
        layout of the wall and dummy layers (numerics.wall_layout); this one is the lattice's."""
        p, phi, l0 = lattice.points, lattice.phi, lattice.spacing
        wall = p[(phi >= 0) & (phi < l0)]
        dummy = p[(phi >= l0) & (phi < lattice.thickness)]
        full = p[phi < 0]
        return p[(phi < 0) & in_liquid], wall, dummy, full

    def walls_off_lattice(self, wall_layout: str) -> bool:
        """Whether the wall particles of ``wall_layout`` leave the lattice, so that a wall particle in a full
        tank does not see the lattice's n0 and its reference density needs the simulation's offset."""
        return False

    # ------------------------------------------------------------------------ what is recorded
    def _section_probes(self) -> list:
        """The default probes as (y, z) points on the wall of the section."""
        raise NotImplementedError

    def default_probes(self) -> np.ndarray:
        """Wall pressure probes [m], (K, D): the scene's section points (y, z), in 3D in the plane x = 0."""
        pts = np.array(self._section_probes())
        if self.dimension == 3:
            pts = np.concatenate([np.zeros((len(pts), 1)), pts], axis=1)
        return pts

    def _gauge_half_width(self) -> float:
        """Half the width of the rest free surface [m], about the middle of the tank."""
        return self.half_extent[self.dimension - 2]

    def default_gauges(self) -> np.ndarray:
        """Free-surface gauge positions y [m]: near both walls (0.85 of the way out) and at the centre."""
        half = self._gauge_half_width()
        return np.array([-0.85 * half, 0.0, 0.85 * half]) + self.centre[self.dimension - 2]


# ------------------------------------------------------------------------------- the tanks
@register_scene("horizontal_cylinder")
class HorizontalCylinder(Scene):
    """A circular cylinder of ``diameter``, its axis along x (``length`` long in 3D, flat end caps),
    filled to ``fill`` times the diameter; the axis is at the origin.

    Its wall and dummy layers can follow the curved surface (numerics.wall_layout = 'conformal'):
    see :meth:`_conformal_walls` and :meth:`_fill_curved_edge`.
    """

    title = "horizontal cylinder"

    def __init__(self, tank, dimension: int):
        super().__init__(tank, dimension)
        d = dimension
        r = 0.5 * tank.diameter
        self.radius = r                  # [m]
        self.length = tank.length        # along x [m]
        self.half_extent = np.array([0.5 * tank.length, r, r])[3 - d:]
        self.centre = np.zeros(d)
        self.z_fill = -r + tank.fill * tank.diameter
        self.fill_depth = tank.fill * tank.diameter
        self.force_scale = self.out_of_plane_length(tank) if d == 2 else 1.0

    @classmethod
    def out_of_plane_length(cls, tank) -> float:
        return tank.length

    @classmethod
    def linear_section(cls, tank):
        return CircularSegment(radius=0.5 * tank.diameter, fill=tank.fill, size=tank.diameter)

    @classmethod
    def dimensions_text(cls, tank: Mapping) -> str:
        return f"D = {tank.get('diameter')} m, L = {tank.get('length')} m"

    @property
    def characteristic_size(self) -> float:
        return 2 * self.radius

    @property
    def smallest_size(self) -> float:
        return self.tank.diameter

    def signed_distance(self, p, xp=np):
        if self.dimension == 2:
            return xp.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2) - self.radius
        d_r = xp.sqrt(p[:, 1] ** 2 + p[:, 2] ** 2) - self.radius
        d_x = xp.abs(p[:, 0]) - 0.5 * self.length
        outside = xp.sqrt(xp.maximum(d_r, 0) ** 2 + xp.maximum(d_x, 0) ** 2)
        return xp.minimum(xp.maximum(d_r, d_x), 0.0) + outside

    def liquid_volume(self) -> float:
        r, c = self.radius, self.z_fill
        area = c * math.sqrt(max(r * r - c * c, 0.0)) + r * r * math.asin(max(min(c / r, 1.0), -1.0)) \
            + 0.5 * math.pi * r * r
        return area * (self.length if self.dimension == 3 else self.force_scale)

    def surface_quadrature(self, h: float):
        d = self.dimension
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

    def lattice_anchors(self, l0: float) -> list:
        # x (3D): cells from the end caps, centred (see axial_planes); y: symmetric about the axis (+-l0/2, ...)
        return ([self._axial_anchor(l0)] if self.dimension == 3 else []) + [0.0] + [self.z_fill]

    def axial_planes(self, l0: float) -> int:
        """The number n of the fluid lattice's planes along the axis (3D): the nearest to L / l0.

        The lattice holds whole planes, so its liquid is n l0 long, not L: where L / l0 is not a whole number
        the planes are centred on the tank, each end cap's wall layer taking half the difference (its distance
        from the last fluid plane stays l0), and the section is filled as in 2D (:meth:`_fill_curved_edge`), so
        that the level is the rest level whatever L / l0 is.  (Anchored at one cap with the volume forced to
        L A, the other cap took the whole difference and the fill crowded that cap: docs/validation.md, the
        twelfth session's correction.)
        """
        return max(1, int(round(self.length / l0)))

    def _axial_anchor(self, l0: float) -> float:
        shift = 0.5 * (self.length - self.axial_planes(l0) * l0)
        # a whole number of planes: the cap itself (bit for bit the lattice before the centring)
        return -0.5 * self.length + (shift if abs(shift) > 1e-9 * l0 else 0.0)

    def place_particles(self, lattice: "Lattice", in_liquid, wall_layout: str):
        if wall_layout != "conformal":
            return super().place_particles(lattice, in_liquid, wall_layout)
        p, phi, l0 = lattice.points, lattice.phi, lattice.spacing
        wall, dummy, full = self._conformal_walls(p, phi, lattice.axes, l0, lattice.thickness)
        return self._fill_curved_edge(p, phi, in_liquid, l0), wall, dummy, full

    def walls_off_lattice(self, wall_layout: str) -> bool:
        return wall_layout != "lattice"

    def _fill_curved_edge(self, p, phi, in_liquid, l0: float):
        """Fluid sites whose count times l0^D is the liquid's exact volume (in 3D: its section times the
        lattice's n l0, :meth:`axial_planes`).

        The sites inside the circle hold about 1 % less than the circle's area at l0 = 0.01 (the staircase
        edge); behind conformal walls that liquid would spread and its level sink (by 2.3 mm at rest).  So
        the lattice sites just outside the surface (0 <= phi < l0/2), nearest first, are taken too until
        there are round(V / l0^D), and every site closer than l0/4 to the surface is moved inward along
        the normal to l0/4.
        """
        if self.dimension == 3:      # the section over the lattice's n l0 long liquid (axial_planes)
            target = int(round(self.liquid_volume() / self.length * self.axial_planes(l0) / l0 ** 2))
        else:
            target = int(round(self.liquid_volume() / (l0 ** 2 * self.force_scale)))
        inside = in_liquid & (phi < 0)
        band = np.flatnonzero(in_liquid & (phi >= 0) & (phi < 0.5 * l0))
        extra = band[np.argsort(phi[band], kind="stable")[:max(target - np.count_nonzero(inside), 0)]]
        q = np.concatenate([p[inside], p[extra]])
        phi_q = self.signed_distance(q)
        near = phi_q > -0.25 * l0
        if near.any():
            normal = self.outward_normal(q[near], 1e-3 * l0)
            q[near] -= (phi_q[near] + 0.25 * l0)[:, None] * normal
        return q

    def _conformal_walls(self, p, phi, axes, l0: float, thickness: float):
        """Wall and dummy layers that follow the cylinder's surface: rings at r = R + (k + 1/2) l0
        (k = 0 the wall layer) with points l0 apart along the circle; in 3D one ring per lattice plane
        x along the axis, and the end caps (|x| > L/2) from the lattice as before.

        On the lattice the wall layer's distance from the curved surface varies between 0 and l0 around
        the circle and with l0, which moves the free-decay frequency by several percent
        (docs/accuracy.md); rings put every wall particle half a spacing outside the surface.
        """
        r0, d = self.radius, self.dimension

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
            xs = axes[0][np.abs(axes[0]) < 0.5 * self.length]
            lift = lambda q: np.column_stack([np.repeat(xs, len(q)), np.tile(q, (len(xs), 1))])  # noqa: E731
            cap = np.abs(p[:, 0]) > 0.5 * self.length
            walls = [lift(q) for k, q in rings if k == 0] + [p[cap & (phi >= 0) & (phi < l0)]]
            dummies = [lift(q) for k, q in rings if k > 0] + [p[cap & (phi >= l0) & (phi < thickness)]]
            deep = (phi < 0) & (np.hypot(p[:, 1], p[:, 2]) < r0 - layers * l0)
            full = np.concatenate([lift(inner), p[deep]])
        return np.concatenate(walls), np.concatenate(dummies), full

    def _section_probes(self) -> list:
        # the bottom, 45 degrees below the axis on both sides, and the axis' height on both sides
        r = self.radius
        return [(0.0, -r), (-r * math.sqrt(0.5), -r * math.sqrt(0.5)), (r * math.sqrt(0.5), -r * math.sqrt(0.5)),
                (-r, 0.0), (r, 0.0)]

    def _gauge_half_width(self) -> float:
        # at the rest waterline of a partly filled circle the wall is at |y| = w
        return math.sqrt(max(self.radius ** 2 - self.z_fill ** 2, 0.0))


@register_scene("box")
class Box(Scene):
    """A rectangular box: ``length`` along the sway y, ``width`` along x (3D), ``height`` along z, its
    bottom at z = 0 and centred on x = y = 0, filled to ``fill`` times the height."""

    def __init__(self, tank, dimension: int):
        super().__init__(tank, dimension)
        d = dimension
        self.half_extent = np.array([0.5 * tank.width, 0.5 * tank.length, 0.5 * tank.height])[3 - d:]
        self.centre = np.array([0.0, 0.0, 0.5 * tank.height])[3 - d:]
        self.z_fill = self.fill_depth = tank.fill * tank.height
        self.force_scale = self.out_of_plane_length(tank) if d == 2 else 1.0

    @classmethod
    def out_of_plane_length(cls, tank) -> float:
        return tank.width

    @classmethod
    def linear_section(cls, tank):
        return RectangularSection(length=tank.length, depth=tank.fill * tank.height,
                                  size=max(tank.length, tank.height))

    @property
    def characteristic_size(self) -> float:
        return float(2 * self.half_extent.max())

    @property
    def smallest_size(self) -> float:
        return min(self.tank.length, self.tank.height)

    def signed_distance(self, p, xp=np):
        q = xp.abs(p - xp.asarray(self.centre)) - xp.asarray(self.half_extent)
        outside = xp.sqrt(xp.sum(xp.maximum(q, 0.0) ** 2, axis=1))
        return xp.minimum(q.max(axis=1), 0.0) + outside

    def liquid_volume(self) -> float:
        return float(np.prod(2 * self.half_extent[:-1])) * self.fill_depth * self.force_scale

    def surface_quadrature(self, h: float):
        d = self.dimension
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

    def lattice_anchors(self, l0: float) -> list:
        # x, y: cells from the walls
        return [self.centre[k] - self.half_extent[k] for k in range(self.dimension - 1)] + [self.z_fill]

    def _section_probes(self) -> list:
        hy = self.half_extent[self.dimension - 2]
        zf = self.z_fill
        return [(0.0, 0.0), (-hy, 0.1 * zf), (hy, 0.1 * zf), (-hy, 0.5 * zf), (hy, 0.5 * zf)]


@register_scene("dam_break")
class DamBreak(Box):
    """A box with a water column of ``column_width`` (along y, against the wall at y = -length/2) and
    ``column_height`` at rest at t = 0, the rest of the box dry; ``fill`` is not used."""

    def __init__(self, tank, dimension: int):
        super().__init__(tank, dimension)
        self.column_width = tank.column_width   # [m]
        self.z_fill = self.fill_depth = tank.column_height

    @classmethod
    def linear_section(cls, tank):
        return None   # the column collapses: there is no rest state to oscillate about

    def check(self) -> None:
        t = self.tank
        if t.column_width >= t.length or t.column_height >= t.height:
            raise ConfigError("tank.column_width: the water column must fit inside the box")

    def liquid_volume(self) -> float:
        """The column's volume: column_width x column_height (x the box's width in 3D, force_scale in 2D)."""
        width = float(np.prod(2 * self.half_extent[:-2])) if self.dimension == 3 else 1.0
        return width * self.column_width * self.fill_depth * self.force_scale

    def initial_liquid(self, p, slope: float):
        d = self.dimension
        y0 = self.centre[d - 2] - self.half_extent[d - 2]
        return (p[:, d - 2] < y0 + self.column_width) & (p[:, d - 1] < self.z_fill)
