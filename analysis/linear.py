r"""Linear potential-flow sloshing of a tank's cross-section, by finite elements (scikit-fem).

Eigenproblem
------------
In the tank's y-z cross-section Omega (liquid at rest, free surface Gamma at
z = z_f, wetted wall W) the linear sloshing modes psi_n and frequencies omega_n
solve

    lap psi = 0 in Omega,   d psi/dn = 0 on W,   d psi/dz = lambda psi on Gamma,
    lambda = omega^2 / g.

Weak form with P2 (isoparametric, curved wall) triangles:  K psi = lambda M_s psi,
K_ij = int_Omega grad v_i . grad v_j,  (M_s)_ij = int_Gamma v_i v_j ds.  M_s only
lives on the free-surface dofs S, so the interior dofs I are condensed out
exactly: S_schur = K_SS - K_SI K_II^-1 K_IS (K_II is regular: Gamma carries the
constant), and the small dense problem S_schur psi_S = lambda M_SS psi_S is solved
with scipy.linalg.eigh.  The lambda = 0 (constant) mode is dropped.  The modes
come out M_s-orthonormal: int_Gamma psi_m psi_n ds = delta_mn.

The circle's segment (fill = depth / D) is meshed by a transfinite (Coons) map
of the unit square whose four sides are the chord and three equal arcs of the
wall; the midpoints of the wall edges are put on the circle (MeshTri2), so the
geometry error is of the order of the P2 error.  A box's section is a tensor
mesh.  Refinement: ``resolution`` cells per side of the square.

Transverse modes of a horizontal cylinder are exact 3D modes of the finite
tank: a potential psi(y, z) independent of x has d psi/dn = d psi/dx = 0 on the
flat end caps, and sway along y excites no x-dependent mode (by symmetry in
linear theory).  The end caps carry no y-force (n_y = 0 there).  The same holds
for a box swayed along its length.  So 3D results = 2D section x tank length
(the cylinder's ``tank.length``, the box's ``tank.width``), as the solver's 2D
force is.

Forced sway, modal superposition
--------------------------------
Tank motion y_t(t) = A sin(omega t).  Total potential Phi = y_t'(t) y + phi with
d phi/dn = 0 on W (the rigid-body part already matches the wall's normal
velocity).  Linearised free surface Phi_tt + g Phi_z = 0 gives on Gamma

    phi_tt + g phi_z = -y_t''' y.

With phi = sum_n q_n(t) psi_n and c_n = int_Gamma y psi_n ds (M_s-orthonormal modes):

    q_n'' + omega_n^2 q_n = -c_n y_t'''.

The y-momentum of the liquid per unit length is P/rho = int_Omega Phi_y dA
= m/rho y_t' + int_Omega phi_y dA, and by Green's identity with the harmonic
function y, int_Omega phi_y dA = oint phi n_y ds = oint y d phi/dn ds
= int_Gamma y phi_z ds = sum_n lambda_n c_n q_n.  The force on the liquid
(equal and opposite to the liquid's force on the tank) is F = dP/dt; in the
steady state, q_n = A omega^3 c_n cos(omega t) / (omega_n^2 - omega^2) and

    F(t) = -omega^2 A sin(omega t) [ m + sum_n m_n omega^2 / (omega_n^2 - omega^2) ],
    m_n  = rho L lambda_n c_n^2 = rho L (omega_n^2 / g) (int_Gamma psi_n y ds)^2 / int_Gamma psi_n^2 ds,

with m = rho L |Omega| the liquid's mass and L the length out of the plane.
Limits: omega -> 0: F -> omega^2 A m (the liquid moves as a rigid body);
omega -> infinity: F -> omega^2 A m_frozen with m_frozen = m - sum_n m_n.
m_frozen is also rho L int_Omega |grad chi|^2 for chi harmonic, chi = 0 on
Gamma, d chi/dn = n_y on W (the free surface held flat, Phi = 0 on it); the
identity m = sum_n m_n + m_frozen is exact for the discrete problem too
(y lies in the P2 space; the harmonic extension and chi are K-orthogonal), and
:func:`solve_modes` checks it.  Symmetric modes have c_n = 0 and m_n = 0.  An
optional modal damping ratio zeta replaces omega_n^2 - omega^2 by
omega_n^2 - omega^2 + 2 i zeta omega_n omega (the amplitude is then |.|).

Forced roll, modal superposition
--------------------------------
Roll theta(t) = theta_0 sin(omega t) about the tank-frame point (y_c, z_c) (positive from y towards
z, the solver's convention).  In the inertial frame the wall moves with u = theta_t (-(z - z_c), y - y_c),
a divergence-free field.  Total potential Phi = theta_t Omega + phi, with Omega the Stokes-Joukowski
potential: lap Omega = 0, d Omega/dn = -(z - z_c) n_y + (y - y_c) n_z on the whole boundary (wall
and mean free surface; compatible since the field is divergence-free), and d phi/dn = 0 on W.
The free-surface condition Phi_tt + g Phi_z = 0 becomes on Gamma

    phi_tt + g phi_z = -theta_ttt Omega - g theta_t (y - y_c),

so with a_n = int_Gamma Omega psi_n ds (psi_n is orthogonal to constants on Gamma, so the constant
left free in Omega drops out, and so does y_c):

    q_n'' + omega_n^2 q_n = -(a_n theta_ttt + g c_n theta_t).

The y-momentum per unit length is P/rho = theta_t I_y + sum_n lambda_n c_n q_n with
I_y = int_Omega Omega_y dA = -|Omega| (z_G - z_c) (Green's identity with y: the rigid liquid's
momentum; tests/test_linear.py checks it).  The force of the liquid on the tank in the inertial
frame is -dP/dt; in the steady state

    F_y(t) = rho L theta_0 omega^2 sin(omega t) [ I_y + sum_n lambda_n c_n (a_n omega^2 - g c_n) / (omega_n^2 - omega^2) ].

Omega is linear in the centre: Omega = Omega_0 + z_c y - y_c z, so a_n = a_n^0 + z_c c_n and
I_y = I_y^0 + z_c |Omega|, with Omega_0 the potential for the centre at the origin.  In the tank's
frame the lateral force adds the weight's component: F'_y = F_y - M g theta (to first order).
Limit omega -> 0: F_y -> 0 (a slowly tilted tank holds its liquid in hydrostatic rest).

Viscous damping of the laminar boundary layers
----------------------------------------------
A mode's potential Phi = psi_n sin(omega_n t) slips along the wall; viscosity brings the slip to rest in a
Stokes layer of thickness sqrt(2 nu / omega_n), where it dissipates, time-averaged, rho/2 sqrt(nu omega_n / 2)
|grad psi_n|^2 per unit wall area (Lamb, Hydrodynamics, art. 345; d psi/dn = 0 there, so |grad psi| is the slip).
The mode's energy is rho/2 int_Omega |grad psi_n|^2 dA = rho/2 lambda_n per unit length, so its damping ratio is

    zeta_n = 1/2 sqrt(nu / (2 omega_n)) [ int_W |grad psi_n|^2 ds / lambda_n + 2 / L ],

the 2 / L from the two flat end walls of a 3D tank of length L out of the plane (there the whole in-plane
velocity slips); a 2D section has no end walls.  The irrotational bulk's dissipation (of order nu k^2 / omega,
1e-5 here) and the contact line are left out.

Checks (tests/test_linear.py): half-full circle lambda_1 R = 1.3557 (f_1 = 1.197 Hz at
R = 0.235 m), a rectangle against omega^2 = g k tanh(k h), k = n pi / L.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

from solver.scenes import SCENES, CircularSegment, RectangularSection

__all__ = ["TankParams", "Modes", "tank_params", "solve_modes", "natural_frequencies", "force_amplitude",
           "roll_force_amplitude", "boundary_layer_damping", "rectangular_frequencies", "HALF_FULL_CIRCLE_LAMBDA_R"]

HALF_FULL_CIRCLE_LAMBDA_R = 1.3557   # omega_1^2 R / g of the half-full circle (literature value)
DEFAULT_RESOLUTION = 24


@dataclass(frozen=True)
class TankParams:
    """What linear theory needs of a tank: shape, sizes [m], fill [-], g [m/s^2], rho [kg/m^3].

    ``length``: the cylinder's axial length (out of plane), or the box's length along the sway y.
    ``width``: the box's width out of plane (unused for the cylinder).  The scene registered as
    ``shape`` (solver.scenes) says what these make of the section and the length out of plane.
    """

    shape: str = "horizontal_cylinder"
    diameter: float = 0.47
    length: float = 0.94
    width: float = 0.2
    height: float = 0.4
    fill: float = 0.5
    gravity: float = 9.81
    density: float = 1000.0

    @property
    def out_of_plane(self) -> float:
        """The tank's length out of the section's plane [m] (the solver's 2D force scale)."""
        return SCENES[self.shape].out_of_plane_length(self)


def _section(p: TankParams):
    """The rest liquid's cross-section, from the scene registered as p.shape (Scene.linear_section);
    ValueError where linear theory does not apply (an unknown shape, or no rest state: a dam break)."""
    scene = SCENES.get(p.shape)
    section = None if scene is None else scene.linear_section(p)
    if section is None:
        covered = [name for name, s in SCENES.items() if s.linear_section(p) is not None]
        names = ", ".join(covered[:-1]) + " and " + covered[-1] if len(covered) > 1 else "".join(covered)
        raise ValueError(f"tank.shape: linear sloshing theory covers {names}, not {p.shape!r}")
    return section


def tank_params(obj) -> TankParams:
    """TankParams from a TankParams, a solver CaseConfig, or a nested config dict ({'tank': {...}, 'fluid': {...}})."""
    if isinstance(obj, TankParams):
        return obj
    if isinstance(obj, dict):
        tank = dict(obj.get("tank", {}))
        fluid = dict(obj.get("fluid", {}))
        if not tank and not fluid:           # a flat dict of TankParams fields
            return TankParams(**obj)
    elif hasattr(obj, "tank") and hasattr(obj, "fluid"):
        tank = {k: getattr(obj.tank, k) for k in ("shape", "diameter", "length", "width", "height", "fill")}
        fluid = {k: getattr(obj.fluid, k) for k in ("gravity", "density")}
    else:
        raise TypeError(f"expected TankParams, a CaseConfig or a config dict, got {type(obj).__name__}")
    kw = {k: tank[k] for k in ("shape", "diameter", "length", "width", "height", "fill") if k in tank}
    kw.update({k: fluid[k] for k in ("gravity", "density") if k in fluid})
    p = TankParams(**kw)
    _section(p)
    if not 0 < p.fill < 1:
        raise ValueError(f"tank.fill: must lie in (0, 1), got {p.fill!r}")
    return p


@dataclass
class Modes:
    """Sloshing modes of one section (all discrete modes, lowest first; the constant mode dropped)."""

    params: TankParams
    omega: np.ndarray            # [rad/s]
    effective_mass: np.ndarray   # m_n [kg] (0 for symmetric modes)
    antisymmetric: np.ndarray    # bool: excited by sway
    liquid_mass: float           # rho L |Omega_h| [kg] (mesh area)
    exact_liquid_mass: float     # rho L |Omega| [kg] (exact area)
    frozen_mass: float           # rho L int |grad chi|^2 [kg]
    resolution: int
    n_dofs: int
    surface_coupling: np.ndarray = None   # c_n = int_Gamma y psi_n ds (M_s-orthonormal psi_n)
    roll_coupling: np.ndarray = None      # a_n^0 = int_Gamma Omega_0 psi_n ds (roll about the origin)
    roll_momentum: float = 0.0            # I_y^0 = int_Omega d Omega_0 / dy dA [m^3] (roll about the origin)
    area: float = 0.0                     # |Omega_h| [m^2] (mesh)
    wall_slip: np.ndarray = None          # int_W |grad psi_n|^2 ds [1/m^2] (M_s-orthonormal psi_n; the wetted wall)
    centroid_z: float = 0.0               # z_G of the rest liquid [m] (mesh)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega / (2 * math.pi)

    @property
    def mass_identity_error(self) -> float:
        """|m - sum m_n - m_frozen| / m (round-off small when the discretisation is consistent)."""
        return abs(self.liquid_mass - self.effective_mass.sum() - self.frozen_mass) / self.liquid_mass


# ---------------------------------------------------------------------- meshes
def _segment_mesh(radius: float, fill: float, n: int):
    """P2 (curved) triangle mesh of the circle's segment below z_f = -R + 2 R fill; coordinates (y, z)."""
    from skfem import MeshTri1, MeshTri2

    R = radius
    zf = -R + 2 * R * fill
    phw = math.acos(max(-1.0, min(1.0, -zf / R)))        # half angle of the wetted arc, from the bottom
    phb = phw / 3.0
    arc = lambda ph: np.stack([R * np.sin(ph), -R * np.cos(ph)])   # noqa: E731
    w = R * math.sin(phw)
    s = np.linspace(0.0, 1.0, n + 1)
    S, T = np.meshgrid(s, s, indexing="ij")          # S along the bottom arc / chord, T upwards
    Sf, Tf = S.ravel(), T.ravel()
    B = arc(-phb + 2 * phb * Sf)
    Tp = np.stack([-w + 2 * w * Sf, np.full_like(Sf, zf)])
    Lf = arc(-phb - (phw - phb) * Tf)
    Rt = arc(phb + (phw - phb) * Tf)
    b0, b1 = arc(np.array(-phb)), arc(np.array(phb))
    t0, t1 = np.array([-w, zf]), np.array([w, zf])
    P = ((1 - Tf) * B + Tf * Tp + (1 - Sf) * Lf + Sf * Rt
         - ((1 - Sf) * (1 - Tf) * b0[:, None] + Sf * (1 - Tf) * b1[:, None]
            + (1 - Sf) * Tf * t0[:, None] + Sf * Tf * t1[:, None]))
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    # split each quad along the diagonal alternating by the side of the axis (symmetric mesh)
    left = (S[:-1, :-1].ravel() + 0.5 / n) < 0.5
    t1_ = np.where(left, np.stack([a, b, d]), np.stack([a, b, c]))
    t2_ = np.where(left, np.stack([b, c, d]), np.stack([a, c, d]))
    tri = np.concatenate([t1_, t2_], axis=1)
    # counter-clockwise orientation (the isoparametric inverse map needs consistent triangles)
    e1, e2 = P[:, tri[1]] - P[:, tri[0]], P[:, tri[2]] - P[:, tri[0]]
    neg = e1[0] * e2[1] - e1[1] * e2[0] < 0
    tri[1, neg], tri[2, neg] = tri[2, neg].copy(), tri[1, neg].copy()
    m1 = MeshTri1(P, tri)
    m2 = MeshTri2.from_mesh(m1)
    doflocs = m2.doflocs.copy()
    bf = m1.boundary_facets()
    fmid = m1.p[:, m1.facets[:, bf]].mean(axis=1)
    wall = bf[np.abs(fmid[1] - zf) > 1e-9 * R]
    dofs = m2.dofs.facet_dofs[:, wall].ravel()
    doflocs[:, dofs] *= R / np.linalg.norm(doflocs[:, dofs], axis=0)
    mesh = MeshTri2(doflocs, m1.t)
    area = R * R * (2 * phw - math.sin(2 * phw)) / 2
    return mesh, zf, area


def _box_mesh(length: float, depth: float, n: int):
    from skfem import MeshTri1, MeshTri2

    ny = max(2, int(round(n * max(1.0, length / depth))))
    nz = max(2, int(round(n * max(1.0, depth / length))))
    m1 = MeshTri1.init_tensor(np.linspace(-0.5 * length, 0.5 * length, ny + 1), np.linspace(0.0, depth, nz + 1))
    return MeshTri2.from_mesh(m1), depth, length * depth


# the mesh of each kind of cross-section a scene can give (Scene.linear_section)
_SECTION_MESHES = {
    CircularSegment: lambda s, n: _segment_mesh(s.radius, s.fill, n),
    RectangularSection: lambda s, n: _box_mesh(s.length, s.depth, n),
}


# ------------------------------------------------------------------- the solve
@functools.lru_cache(maxsize=64)
def _solve_cached(p: TankParams, resolution: int) -> Modes:
    from skfem import Basis, ElementTriP2, FacetBasis, LinearForm, asm
    from skfem.models.poisson import laplace, mass

    section = _section(p)
    mesh, zf, area = _SECTION_MESHES[type(section)](section, resolution)
    scale = section.size
    e = ElementTriP2()
    basis = Basis(mesh, e)
    bf = mesh.boundary_facets()
    fz = mesh.p[1, mesh.facets[:, bf]]
    on_surface = np.all(np.abs(fz - zf) < 1e-9 * scale, axis=0)
    surf_f = bf[on_surface]
    K = asm(laplace, basis).tocsr()
    fb_s = FacetBasis(mesh, e, facets=surf_f)
    Ms = asm(mass, fb_s).tocsr()
    # int_W n_y v ds = int_Omega dv/dy dA (divergence theorem; n_y = 0 on the flat free surface):
    # a domain integral, so no facet basis on the curved wall is needed

    @LinearForm
    def normal_y(v, w):
        return v.grad[0]

    bw = asm(normal_y, basis)
    S = np.unique(basis.get_dofs(surf_f).flatten())
    I = np.setdiff1d(np.arange(basis.N), S)
    KII = K[I][:, I].tocsc()
    KIS = K[I][:, S].toarray()
    lu = scipy.sparse.linalg.splu(KII)
    X = lu.solve(KIS)
    Sch = K[S][:, S].toarray() - KIS.T @ X
    Sch = 0.5 * (Sch + Sch.T)
    MSS = Ms[S][:, S].toarray()
    lam, vec = scipy.linalg.eigh(Sch, MSS)
    keep = lam > 1e-8 * lam.max()
    lam, vec = lam[keep], vec[:, keep]
    y_s = basis.doflocs[0, S]
    c = vec.T @ (MSS @ y_s)
    L = p.out_of_plane
    m_n = p.density * L * lam * c * c
    # symmetric modes: psi even in y -> c = 0 (up to round-off)
    anti = np.abs(c) * math.sqrt(np.abs(lam).max()) > 1e-8 * math.sqrt(area)
    m_n = np.where(anti, m_n, 0.0)
    chi = lu.solve(np.asarray(bw)[I])
    frozen = p.density * L * float(np.asarray(bw)[I] @ chi)

    mesh_area = float(asm(LinearForm(lambda v, w: v), basis).sum())
    centroid_z = float(asm(LinearForm(lambda v, w: v * w.x[1]), basis).sum()) / mesh_area

    # Stokes-Joukowski potential of roll about the origin: int_boundary v (u . n) ds = int_Omega grad v . u dA
    # for the divergence-free u = (-z, y); a pure Neumann problem, consistent, so one dof is pinned to 0
    @LinearForm
    def roll_flux(v, w):
        return -w.x[1] * v.grad[0] + w.x[0] * v.grad[1]

    br = np.asarray(asm(roll_flux, basis))
    omega0 = np.zeros(basis.N)
    omega0[1:] = scipy.sparse.linalg.splu(K[1:, 1:].tocsc()).solve(br[1:])
    a0 = vec.T @ (MSS @ omega0[S])
    i0 = float(np.asarray(bw) @ omega0)
    # the modes on every dof (the condensed interior: psi_I = -K_II^-1 K_IS psi_S), and their slip on the wetted wall
    psi = np.zeros((basis.N, vec.shape[1]))
    psi[S], psi[I] = vec, -X @ vec
    slip = _wall_slip(basis, mesh, bf[~on_surface], psi)
    omega = np.sqrt(lam * p.gravity)
    return Modes(p, omega, m_n, anti, p.density * L * mesh_area, p.density * L * area, frozen, resolution, basis.N,
                 surface_coupling=c, roll_coupling=a0, roll_momentum=i0, area=mesh_area, centroid_z=centroid_z,
                 wall_slip=slip)


def _wall_slip(basis, mesh, facets, psi) -> np.ndarray:
    """int_W (d psi / ds)^2 ds over the wall facets, per column of ``psi`` (P2 dof values): on each curved facet psi and
    the position are quadratic in the facet's parameter t (its two vertices and the midpoint dof), so
    int (d psi/dt)^2 / |dx/dt| dt by Gauss quadrature.  The tangential derivative is the slip (d psi/dn = 0 on W).
    (Written out rather than through a FacetBasis: its inverse isoparametric map fails to converge at corners.)"""
    v0, v1 = mesh.facets[:, facets]
    d0, d1 = basis.nodal_dofs[0, v0], basis.nodal_dofs[0, v1]
    dm = basis.facet_dofs[0, facets]
    t, w = np.polynomial.legendre.leggauss(5)
    t, w = 0.5 * (t + 1.0), 0.5 * w
    l0, lm, l1 = 4 * t - 3, 4 - 8 * t, 4 * t - 1            # d/dt of the quadratic Lagrange basis at t = 0, 1/2, 1
    x = basis.doflocs
    dxdt = x[:, d0, None] * l0 + x[:, dm, None] * lm + x[:, d1, None] * l1          # (2, facets, points)
    speed = np.sqrt((dxdt ** 2).sum(axis=0))
    dpdt = psi[d0][:, None, :] * l0[None, :, None] + psi[dm][:, None, :] * lm[None, :, None] + psi[d1][:, None, :] * l1[None, :, None]
    return np.einsum("fpm,fp,p->m", dpdt ** 2, 1.0 / speed, w)


def solve_modes(cfg_or_params, resolution: int = DEFAULT_RESOLUTION) -> Modes:
    """All discrete sloshing modes of the tank's section (cached per parameters and resolution)."""
    return _solve_cached(tank_params(cfg_or_params), int(resolution))


def natural_frequencies(cfg_or_params, n_modes: int = 4, *, antisymmetric_only: bool = False,
                        resolution: int = DEFAULT_RESOLUTION) -> np.ndarray:
    """The lowest ``n_modes`` transverse natural frequencies [Hz] of a horizontal cylinder or box.

    Includes the symmetric modes (not excited by sway) unless ``antisymmetric_only``.
    """
    m = solve_modes(cfg_or_params, resolution)
    f = m.frequency_hz[m.antisymmetric] if antisymmetric_only else m.frequency_hz
    return np.asarray(f[:n_modes], float)


def boundary_layer_damping(cfg_or_params, viscosity: float = 1.0e-6, *, n_modes: int = 1, end_walls: bool = False,
                           resolution: int = DEFAULT_RESOLUTION) -> np.ndarray:
    """Damping ratios [-] of the lowest ``n_modes`` antisymmetric (sway) modes from the laminar Stokes layers on the
    wetted wall (see the module docstring): what the liquid's ``viscosity`` [m^2/s] alone gives.  ``end_walls``: add the
    two flat end walls of a 3D tank (its length out of the plane); False for a 2D section."""
    if not viscosity >= 0:
        raise ValueError(f"viscosity: must be >= 0, got {viscosity!r}")
    m = solve_modes(cfg_or_params, resolution)
    lam = (m.omega ** 2 / m.params.gravity)[m.antisymmetric][:n_modes]
    slip = m.wall_slip[m.antisymmetric][:n_modes]
    w = m.omega[m.antisymmetric][:n_modes]
    ends = 2.0 / m.params.out_of_plane if end_walls else 0.0
    return 0.5 * np.sqrt(viscosity / (2.0 * w)) * (slip / lam + ends)


def force_amplitude(params, frequency, amplitude, *, damping_ratio: float = 0.0,
                    resolution: int = DEFAULT_RESOLUTION):
    """Linear steady amplitude [N] of the horizontal force for sway y = A sin(2 pi f t).

    |F| = omega^2 A | m + sum_n m_n omega^2 / (omega_n^2 - omega^2 + 2 i zeta omega_n omega) |
    (see the module docstring).  ``frequency`` [Hz] may be an array; ``amplitude`` [m].
    The rigid mass is the exact section area times rho L.
    """
    m = solve_modes(params, resolution)
    f = np.asarray(frequency, float)
    w = 2 * math.pi * f
    wn = m.omega[m.antisymmetric][:, None]
    mn = m.effective_mass[m.antisymmetric][:, None]
    ww = w.reshape(1, -1)
    denom = wn ** 2 - ww ** 2 + 2j * damping_ratio * wn * ww
    with np.errstate(divide="ignore", invalid="ignore"):
        total = m.exact_liquid_mass + (mn * ww ** 2 / denom).sum(axis=0)
        out = ww.ravel() ** 2 * float(amplitude) * np.abs(total)
    out = np.where(np.isfinite(out), out, np.inf)
    return float(out[0]) if f.ndim == 0 else out.reshape(f.shape)


def force_frequency_sensitivity(params, frequency, *, resolution: int = DEFAULT_RESOLUTION):
    r"""d ln|F| / d ln omega_1: how the sway force amplitude answers an error in the first mode's frequency.

    From |F| = omega^2 A | m + sum_n m_n omega^2 / (omega_n^2 - omega^2) | (undamped):
    kappa = -2 m_1 omega^2 omega_1^2 / (omega_1^2 - omega^2)^2 / (m + sum_n ...).  A solver whose f1 is
    off by e gives a force off by about kappa e on top of its other errors.  Above resonance the
    rigid-body and sloshing parts nearly cancel and kappa is large (about 10 at 1.5 Hz in the half-full
    D = 0.47 m cylinder), so a force bound there is a bound on f1 that is kappa times tighter.
    ``frequency`` [Hz] may be an array.
    """
    m = solve_modes(params, resolution)
    f = np.asarray(frequency, float)
    w2 = (2 * math.pi * f.reshape(1, -1)) ** 2
    wn2 = m.omega[m.antisymmetric][:, None] ** 2
    mn = m.effective_mass[m.antisymmetric][:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        total = m.exact_liquid_mass + (mn * w2 / (wn2 - w2)).sum(axis=0)
        kappa = (-2 * mn[0] * w2[0] * wn2[0] / (wn2[0] - w2[0]) ** 2 / total)
    return float(kappa[0]) if f.ndim == 0 else kappa.reshape(f.shape)


def roll_force_amplitude(params, frequency, amplitude, *, centre=None, frame: str = "inertial",
                         damping_ratio: float = 0.0, resolution: int = DEFAULT_RESOLUTION, signed: bool = False):
    """Linear steady amplitude [N] of the lateral (y) force of the liquid on the tank for the roll
    theta = amplitude sin(2 pi f t) [rad] about ``centre`` = (y_c, z_c) in the tank frame [m]
    (default: the scene's centre, as the solver's ``excitation.rotation_centre``).

    F_y = rho L theta_0 omega^2 [I_y + sum_n lambda_n c_n (a_n omega^2 - g c_n) / (omega_n^2 - omega^2 + 2 i zeta omega_n omega)]
    in the inertial frame (``frame="inertial"``: the solver's ``force_inertial``), minus M g theta_0 in
    the tank's frame (``frame="tank"``: the solver's ``force``); see the module docstring.
    ``signed=True`` (undamped only) returns the coefficient of sin(omega t), with its sign.
    """
    if frame not in ("inertial", "tank"):
        raise ValueError(f"frame: 'inertial' or 'tank', got {frame!r}")
    if signed and damping_ratio:
        raise ValueError("signed=True needs damping_ratio = 0 (a damped response has a phase)")
    p = tank_params(params)
    m = solve_modes(p, resolution)
    if centre is None:
        centre = SCENES[p.shape](p, 2).centre
    yc, zc = (float(x) for x in centre)
    del yc   # drops out (see the module docstring)
    lam = m.omega ** 2 / p.gravity
    c = m.surface_coupling
    a = m.roll_coupling + zc * c
    i_y = m.roll_momentum + zc * m.area
    f = np.asarray(frequency, float)
    w = (2 * math.pi * f).reshape(1, -1)
    wn = m.omega[:, None]
    denom = wn ** 2 - w ** 2 + 2j * damping_ratio * wn * w
    with np.errstate(divide="ignore", invalid="ignore"):
        modal = ((lam * c)[:, None] * (a[:, None] * w ** 2 - p.gravity * c[:, None]) / denom).sum(axis=0)
        coef = p.density * p.out_of_plane * float(amplitude) * w.ravel() ** 2 * (i_y + modal)
    if frame == "tank":
        coef = coef - m.exact_liquid_mass * p.gravity * float(amplitude)
    out = coef.real if signed else np.abs(coef)
    out = np.where(np.isfinite(out), out, np.inf)
    return float(out[0]) if f.ndim == 0 else out.reshape(f.shape)


def rectangular_frequencies(length: float, depth: float, gravity: float = 9.81, n_modes: int = 4) -> np.ndarray:
    """Analytic omega_n^2 = g k tanh(k h), k = n pi / L, n = 1..n_modes, in Hz."""
    k = np.arange(1, n_modes + 1) * math.pi / length
    return np.sqrt(gravity * k * np.tanh(k * depth)) / (2 * math.pi)
