"""Boundary models by name: how dummy particles get their pressure.

Wall particles (one layer) are unknowns of the PPE; dummy particles behind
them only complete the number density of the particles near the wall.  What
pressure a dummy particle carries in the gradient (eq. 4) decides whether the
wall holds the liquid:

* ``density_only``      -- P = 0 (number density only): the wall layer in the PPE and the hard wall
  still hold the liquid, but it is less robust at large time steps (docs/validation.md).
* ``nearest_wall``      -- P of its nearest wall particle.
* ``hydrostatic_dummy`` -- P of its nearest wall particle plus the hydrostatic
  difference rho (g - a_tank) . (r_dummy - r_wall) (the default), clamped at 0.
"""

from __future__ import annotations

from .registry import registry

BOUNDARY_MODELS, register_boundary = registry()


@register_boundary("density_only")
def density_only(xp, wall_pressure, nearest_wall, offset, density, body_acceleration):
    return xp.zeros(nearest_wall.shape[0], dtype=wall_pressure.dtype)


@register_boundary("nearest_wall")
def nearest_wall(xp, wall_pressure, nearest_wall, offset, density, body_acceleration):
    return wall_pressure[nearest_wall]


@register_boundary("hydrostatic_dummy")
def hydrostatic_dummy(xp, wall_pressure, nearest_wall, offset, density, body_acceleration):
    """P_d = P_w + rho b . (r_d - r_w)  [Pa], never below 0 (b: one body vector, or each dummy's)."""
    from .motion import project
    return xp.maximum(wall_pressure[nearest_wall] + density * project(xp, offset, body_acceleration), 0.0)
