"""The backend contract: every operator the physics calls, written once.

:mod:`solver.simulation` is written against :class:`Backend` alone; a backend
(NumPy: :mod:`solver.backend_numpy`; CuPy: :mod:`solver.cuda.backend_cupy`)
implements every member below and registers itself in :data:`BACKENDS`.  The
definitions of the operators are the pure pair-list functions of
:mod:`solver.operators` (each names its equation); both backends are tested
against them.  A third backend (Numba, JAX, ...) is added by implementing this
protocol and registering it; :mod:`solver.backend` chooses among them.

Conventions.  Particles are fluid (Nf, indices 0..Nf-1), wall (Nw) and dummy
(Nd); "rows" of the PPE are fluid + wall (Nf + Nw).  Positions [m], velocities
[m/s], pressures [Pa]; ``xp`` arrays live on the backend's device, and host
copies happen only in :meth:`Backend.asarray` and :meth:`Backend.to_host`.
``nb`` is the backend's own pair geometry at one set of fluid positions (from
:meth:`Backend.neighbours`), opaque to the physics; operators that share work
within a step cache it on ``nb``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

BACKENDS: dict[str, type] = {}


def register_backend(name: str):
    """Class decorator: make a backend available to :func:`solver.backend.make_backend` by ``name``."""
    def deco(cls):
        BACKENDS[name] = cls
        cls.name = name
        return cls
    return deco


@dataclass
class StaticSetup:
    """What a backend is told once per case (host arrays; the backend copies them once).

    ``positions`` holds all particles, fluid first, then wall, then dummy.  ``radii`` maps an
    operator (``number_density``, ``gradient``, ``laplacian``) to its effective radius [m];
    ``n0`` / ``lambda0`` [-, m^2] the lattice constants per operator (eq. 6).
    ``wall_density_offset`` (Nw,) is added to the walls' static number density (a wall layout
    off the lattice, :meth:`solver.simulation.Simulation._wall_density_offset`).  ``wall_normals``
    (Nw, D) are the tank surface's outward unit normals at the wall particles (the divergence's
    ``walls = 'normal'``); None: none given, and that choice is refused.  ``boundary_normals`` (Nw + Nd, D): the
    wall normals, and each dummy's nearest wall particle's (the gradient's ``wall_repulsion = 'normal'``).
    """

    positions: np.ndarray
    n_fluid: int
    n_wall: int
    n_dummy: int
    dimension: int
    kernel: str
    radii: dict
    n0: dict
    lambda0: dict
    skin: float             # [m] Verlet skin
    precision: str          # numerics.precision: float64, float32 or mixed
    wall_density_offset: np.ndarray | None = None
    wall_normals: np.ndarray | None = None   # (Nw, D) outward unit normals of the tank surface at the walls
    boundary_normals: np.ndarray | None = None   # (Nw + Nd, D) the same for walls and dummies (a dummy: its nearest wall's)


@runtime_checkable
class Backend(Protocol):
    """Array module, host/device copies and every particle-interaction operator of the MPS step."""

    name: str
    xp: Any                 # the array module (numpy, cupy)
    device_name: str
    check_every: int        # steps between the simulation's host-side stability checks

    # -- copies: the only host <-> device transfers ---------------------------------------------
    def asarray(self, a, dtype=None):
        """A device array of ``a`` (in the backend's floating dtype unless ``dtype``)."""

    def to_host(self, a) -> np.ndarray:
        """A NumPy copy of a device array (or scalar)."""

    # -- set-up and neighbours -------------------------------------------------------------------
    def setup(self, static: StaticSetup) -> None:
        """Take the case's particles and constants; walls and dummies never move after this."""

    def neighbour_list(self, fluid_positions):
        """The neighbour list, a value: Verlet candidates within the largest radius + skin, built at
        these fluid positions (Nf, D).  It has ``reference`` (the positions it was built at: what a
        checkpoint stores) and ``update(positions)``, which returns the same list while no fluid
        particle has moved more than half the skin, else a fresh one (JAX-MD's nbrs = nbrs.update(r))."""

    def pairs(self, nbrs, fluid_positions):
        """Pair geometry ``nb`` at fluid positions (Nf, D) from a neighbour list valid for them: every
        fluid-fluid and fluid-boundary pair closer than the largest radius."""

    def neighbours(self, fluid_positions):
        """``pairs(neighbour_list(x), x)``: the pair geometry from a fresh build (tests, one-off evaluations)."""

    # -- number density and free surface ---------------------------------------------------------
    def number_density(self, nb):
        """n*_i = sum_j W(r_ij) (number-density radius) of fluid and wall rows, (Nf + Nw,) [-]
        (:func:`solver.operators.particle_number_density`)."""

    def wendland_density(self, nb, support: float):
        """rho_W,i = 1 + sum_j W_C2(r_ij, support) over fluid and boundary neighbours, (Nf,) [-]: the density
        term's smooth estimate (:func:`solver.operators.wendland_density`; support [m] <= the largest radius)."""

    def f_vector_norm(self, nb):
        """|F_i| of eq. 8 for fluid particles over all neighbours, (Nf,) [-] (:func:`solver.operators.f_vector`)."""

    def fluid_wall_contact(self, nb):
        """Whether each wall particle has a fluid particle within the Laplacian radius, (Nw,) bool."""

    def shifting_vectors(self, nb):
        """(<grad 1>_i [1/m] over the gradient radius, F_i [-] of eq. 8), each (Nf, D), over all neighbours
        (:func:`solver.operators.gradient_of_one`, :func:`solver.operators.f_vector`)."""

    # -- explicit part -----------------------------------------------------------------------------
    def viscous_acceleration(self, nb, vel, nu: float, nu_fluid: float = 0.0, near=None):
        """((nu + nu_fluid) <lap u>_i over the fluid pairs plus nu <lap u>_i over the wall pairs (walls at rest) of
        eq. 5 for fluid particles, (Nf, D) [m/s^2]; minus the wall part summed, (D,))
        (:func:`solver.operators.laplacian`; ``nu_fluid``: numerics.velocity_filter's fluid-only term; ``near``,
        (Nf,) bool or None: ``nu_fluid`` only on the pairs with a near-surface end,
        :func:`solver.operators.near_surface_pairs`)."""

    def collision(self, nb, vel, distance: float, restitution: float):
        """(dv (Nf, D) [m/s] of the collision model for pairs closer than ``distance`` [m]; the walls'
        impulse rate (D,))."""

    # -- pressure Poisson equation -------------------------------------------------------------------
    def divergence(self, nb, vel, walls: str = "full"):
        """<div u>_i (eq. 7's velocity term) of fluid and wall rows, walls at rest, (Nf + Nw,) [1/s]
        (:func:`solver.operators.velocity_divergence`); ``walls`` = 'normal' (numerics.wall_divergence): the
        fluid rows' wall pairs take only the relative velocity along the wall normal
        (:func:`solver.operators.wall_normal_velocity`), the wall rows the whole."""

    def laplacian_coefficient(self) -> float:
        """c = 2D / (n0 lambda0) of eq. 5 [1/m^2]."""

    def ppe_matrix(self, nb, keep, compressibility: float = 0.0):
        """(A, diag): A = -<lap> of eq. 5 over fluid + wall rows (wall-wall pairs included), rows not in
        ``keep`` (Nf + Nw,) identity rows with no off-diagonal entries (A symmetric positive definite);
        ``compressibility`` k [1/m^2], a number or one per fluid row (Nf,), is added to the diagonal of the
        kept fluid rows (the artificial sound speed's 1/(c dt)^2, numerics.surface_blend's penalty)."""

    def dirichlet_coupling(self, nb, keep, p_fluid):
        """c sum_j W_ij P_j over the fixed fluid neighbours j (not in ``keep``) of each kept row, (Nf + Nw,)
        [Pa/m^2]: the right-hand side's share of non-zero Dirichlet values ``p_fluid`` (Nf,)."""

    def laplacian_second_moment(self, nb):
        """S_i = sum_j W_ij r_ij^2 of each fluid particle over its fluid, wall and dummy neighbours (Laplacian
        radius), (Nf,) [m^2] (:func:`solver.operators.second_moment`); lambda0 n0 on a full lattice support."""

    def laplacian_first_moment(self, nb):
        """M_i = sum_j W_ij (r_j - r_i) of each fluid particle over its PPE neighbours, fluid and wall (Laplacian
        radius; not the dummies, which eq. 5's rows do not hold), (Nf, D) [m] (:func:`solver.operators.first_moment`);
        0 on a full lattice support."""

    def wall_moment(self, nb):
        """sum_j W_ij (r_w - r_j) over each wall particle's fluid and wall neighbours (Laplacian radius),
        (Nw, D) [m]."""

    def pcg(self, a, b, x0, diag, tol: float, maxiter: int):
        """(x, iterations, relative residual): Jacobi-preconditioned CG on A x = b from x0, stopping at
        ||r|| <= tol ||b|| (:func:`solver.operators.jacobi_pcg` is the algorithm)."""

    # -- correction ----------------------------------------------------------------------------------
    def correction_matrix(self, nb):
        """C_i of the corrected gradients, (Nf, D, D) [-] (:func:`solver.operators.correction_matrix`)."""

    def pressure_gradient(self, nb, p_fw, p_dummy, model: str, repulsion: float = 1.0, wall_repulsion: str = "full"):
        """(<grad P>_i of fluid particles, (Nf, D) [Pa/m]; the eq. 4 pair terms (P_i + P_j) r_ij W / r^2
        between fluid and boundary particles summed, (D,) [Pa/m]) for the gradient model ``model``
        (:data:`solver.gradients.GRADIENT_MODELS`, ``repulsion`` its eps).  ``wall_repulsion`` 'normal' (the
        min-difference models): each fluid-boundary pair's repulsion part, eps (P_i - P^_i) e_ib, along the
        boundary particle's normal (StaticSetup.boundary_normals), its difference part P_b - P_i as it is."""
