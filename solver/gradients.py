"""Pressure-gradient models by name: the pair's pressure term and whether a corrective matrix applies.

Every model is the MPS gradient  <grad P>_i = C_i D/n0 sum_j s_ij (r_j - r_i) / |r_ij|^2 W(r_ij)
(eq. 4's form) with a pressure term s_ij and a matrix C_i:

* ``symmetric`` -- eq. (4) of the reference: s_ij = P_i + P_j, C_i = I.  Momentum-conserving (the
  wall force is the exact reaction), but on an arrangement that is not a perfect lattice it pushes
  particles with a force proportional to the absolute pressure: the liquid gets a spurious shear
  stiffness (docs/validation.md).
* ``min_pressure`` -- Koshizuka & Oka (1996): s_ij = P_j - P^_i with P^_i the least pressure around i,
  C_i = I: exact for a uniform pressure, repulsive, not momentum-conserving.
* ``corrected`` -- first-order consistent: s_ij = P_j - P_i with the corrective matrix
  C_i = [D/n0 sum_j W r_ij (x) r_ij / |r_ij|^2]^-1 (Randles & Libersky 1996; in MPS Khayyer & Gotoh's
  CMPS and Duan et al.'s EMPS): exact for any linear pressure field on any arrangement, a truncated
  free-surface neighbourhood included.  Not repulsive: it needs particle shifting (solver.shifting).
* ``corrected_min_pressure`` -- s_ij = P_j - P_i + eps (P_i - P^_i) with the same C_i
  (eps = ``numerics.gradient_repulsion``; eps = 1 gives P_j - P^_i): the corrected gradient plus a
  repulsion eps (P_i - P^_i) C_i <grad 1>_i that vanishes on a uniform arrangement and keeps
  particles from pairing where shifting alone does not (docs/accuracy.md).

Where C_i cannot be trusted (a particle with too few neighbours: det of the moment matrix below
``CORRECTION_MIN_DET`` of its lattice value, splashes) C_i = I.
"""

from __future__ import annotations

from dataclasses import dataclass

from .registry import registry

GRADIENT_MODELS, register_gradient = registry()

CORRECTION_MIN_DET = 0.1   # det(D/n0 sum W r(x)r/r^2) below which the corrective matrix falls back to I


@dataclass(frozen=True)
class GradientModel:
    name: str
    pressure_term: str      # "sum" (P_i + P_j), "difference" (P_j - P_i) or "min_difference" (P_j - P^_i)
    corrected: bool         # corrective matrix C_i
    code: int               # the model's id in the CUDA kernels (MODEL_* in operators_ker.cu)
    doc: str


for _m in (GradientModel("symmetric", "sum", False, 0, "eq. 4: (P_i + P_j), momentum-conserving"),
           GradientModel("min_pressure", "min_difference", False, 1, "Koshizuka & Oka: (P_j - min P)"),
           GradientModel("corrected", "difference", True, 2, "corrective matrix, (P_j - P_i): exact for linear P"),
           GradientModel("corrected_min_pressure", "min_difference", True, 3,
                         "corrective matrix, (P_j - min P): exact for linear P plus a repulsion")):
    register_gradient(_m.name)(_m)

WALL_REPULSIONS = ("full", "normal")   # numerics.wall_repulsion


def wall_repulsion_along_normal(model: str, wall_repulsion: str, have_normals: bool) -> bool:
    """Whether the gradient ``model`` takes its boundary pairs' repulsion along the walls' normals
    (numerics.wall_repulsion 'normal', which acts on the min-difference models only); every backend's check."""
    if wall_repulsion not in WALL_REPULSIONS:
        raise ValueError(f"wall_repulsion {wall_repulsion!r}: one of {', '.join(WALL_REPULSIONS)}")
    along = wall_repulsion == "normal" and GRADIENT_MODELS[model].pressure_term == "min_difference"
    if along and not have_normals:
        raise ValueError("wall_repulsion 'normal' needs StaticSetup.boundary_normals")
    return along
