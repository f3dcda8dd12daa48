"""Stabilisers against too-close particle pairs, by name.

The pressure gradient of eq. 4 grows as 1/r for a close pair, so a pair
squeezed together (common at a splashing surface) can shoot a particle across
the tank.  A stabiliser acts on the predicted velocities u* after the explicit
step.  ``none`` does nothing; ``collision`` is the collision model of Lee et
al. (2011).
"""

from __future__ import annotations

from .registry import registry

STABILISERS, register_stabiliser = registry()


@register_stabiliser("none")
def no_stabiliser(backend, nb, vel, numerics, l0):
    return None, None


@register_stabiliser("collision")
def collision(backend, nb, vel, numerics, l0):
    """Pairs closer than collision_distance l0 that approach lose (1 + e) of their normal relative speed."""
    return backend.collision(nb, vel, numerics.collision_distance * l0, numerics.restitution)
