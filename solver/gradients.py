"""Pressure-gradient models by name (the backends implement each; see NumpyBackend.pressure_gradient).

* ``symmetric`` -- eq. (4) of the reference, D/n0 sum (P_i + P_j)/r^2 r_ij W:
  momentum-conserving, so the wall force is the exact reaction of the liquid's
  momentum change.  On a particle arrangement that is not a perfect lattice it
  also pushes particles with a force proportional to the absolute pressure,
  which gives the liquid a spurious shear stiffness (measured: the free-decay
  sloshing frequency of the half-full cylinder comes out 20-30 % high,
  tests/test_physics.py and docs/validation.md).
* ``min_pressure`` -- Koshizuka & Oka (1996), D/n0 sum (P_j - P^_i)/r^2 r_ij W
  with P^_i the least pressure around i: exact for a uniform pressure on any
  arrangement (no spurious stiffness), repulsive, but not momentum-conserving:
  the wall force then differs from the momentum balance by what it adds.
"""

GRADIENT_MODELS = {
    "symmetric": "eq. 4: (P_i + P_j), momentum-conserving",
    "min_pressure": "Koshizuka & Oka: (P_j - min P), consistent for uniform pressure",
}
