"""Particle shifting by name: small displacements that keep the particle distribution uniform.

A projection method moves particles with the flow only; without a repulsive
pressure term (the corrected gradients of solver.gradients) they drift into
streaks and clumps, and a disordered arrangement makes every operator noisy.
Shifting moves each particle a little down the gradient of the particle
concentration, each step, without moving the free surface along its normal.
Applied after the correction (positions only; velocities are not
re-interpolated: the shift is O(A l0^2 |grad 1|), well below l0 per step).

* ``none``    -- no shifting.
* ``fickian`` -- Lind et al. (2012), in the MPS form of Khayyer et al. (2017):
  dr_i = -A l0^2 <grad 1>_i, tangential only where n*_i < f_vector_density_limit n0
  (the free surface and the layer below it), normal F_i/|F_i|.
"""

from __future__ import annotations

from .operators import floor_tiny, shifting_displacement
from .registry import registry

SHIFTERS, register_shifter = registry()


@register_shifter("none")
def no_shifting(backend, nb, vectors, surface, number_density, n0, numerics, l0):
    return None


@register_shifter("fickian")
def fickian(backend, nb, vectors, surface, number_density, n0, numerics, l0):
    """dr (Nf, D) [m] of :func:`solver.operators.shifting_displacement`; ``vectors`` = backend.shifting_vectors(nb)."""
    xp = backend.xp
    grad_one, f = vectors
    normal = f / floor_tiny(xp, xp.sqrt(xp.sum(f * f, axis=1)))[:, None]
    near_surface = (number_density < numerics.f_vector_density_limit * n0).astype(grad_one.dtype)
    return shifting_displacement(xp, grad_one, normal, near_surface, numerics.shifting_coefficient, l0,
                                 numerics.shifting_max * l0)
