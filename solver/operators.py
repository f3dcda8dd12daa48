"""The MPS operators as pure functions over pair lists: the definition of every operator.

Every backend (:class:`solver.protocol.Backend`) is tested against these on disordered,
seeded particle sets (tests/test_operators.py, tests/test_gpu_backend.py).

A pair list is three arrays: ``i``, ``j`` (particle indices, each unordered
pair once) and the geometry of the pair at the current positions: ``rij``
(r_j - r_i, shape (P, D), m), ``r`` (|r_ij|, m) and one weight array ``w``
(W(r_ij), eq. 3) per effective radius.  Every function returns fresh arrays
and takes an array module ``xp``.  Equation numbers are those of Tian & Wan
(the reference study); symbols follow docs/glossary.md.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .kernels import KERNELS, wendland_c2

# the floor of |r|, |r|^2 and vector sizes in denominators, by dtype: a literal 1e-300 is 0 in float32 (and
# 0 / 0 then NaN); the kernels' REAL_TINY (solver/cuda/mps_common.cuh) has the same two values
_TINY = {np.dtype("float64"): 1e-300, np.dtype("float32"): float(np.finfo(np.float32).tiny)}


def floor_tiny(xp, a):
    """``a`` floored at 1e-300 (float64) or float32's smallest normal number: a denominator that a zero
    vector or a coincident pair cannot make 0 in either precision."""
    return xp.maximum(a, _TINY.get(np.dtype(a.dtype), 1e-300))


def scatter_add(xp, index, values, size):
    """out[k] = sum of values where index == k; values of shape (P,) or (P, D)."""
    if values.ndim == 1:
        if xp is np:
            return np.bincount(index, weights=values, minlength=size)
        out = xp.zeros(size, dtype=values.dtype)
        xp.add.at(out, index, values)
        return out
    return xp.stack([scatter_add(xp, index, values[:, k], size) for k in range(values.shape[1])], axis=1)


def particle_number_density(xp, i, j, w, size):
    """n_i = sum_{j != i} W(|r_j - r_i|)  [-]  (the MPS number density, used in eq. 7-8).

    Each unordered pair (i, j) contributes W to both particles.
    """
    return scatter_add(xp, i, w, size) + scatter_add(xp, j, w, size)


def wendland_density(xp, i, j, r, bi, rb, support, size):
    """rho_W,i = 1 + sum_{j != i} W_C2(|r_ij|, h)  [-] over fluid pairs (i, j, r) and fluid-boundary pairs
    (bi, rb), h = ``support`` [m]: a smooth density estimate, the particle itself included
    (:func:`solver.kernels.wendland_c2`; numerics.density_term_estimate = 'wendland').

    On any arrangement that is uniform on the scale of h it reads rho l0^D times the lattice's sum; the
    arrangement's order moves it far less than eq. 6's n (docs/accuracy.md).
    """
    return 1.0 + particle_number_density(xp, i, j, wendland_c2(r, support), size) + scatter_add(
        xp, bi, wendland_c2(rb, support), size)


def wendland_lattice_sum(support_over_l0: float, dim: int) -> float:
    """The Wendland sum of :func:`wendland_density` of a fully surrounded particle of the cubic lattice, l0 = 1."""
    k = math.ceil(support_over_l0) + 1
    ax = np.arange(-k, k + 1, dtype=float)
    grid = np.stack([g.ravel() for g in np.meshgrid(*([ax] * dim), indexing="ij")], axis=1)
    r = np.linalg.norm(grid, axis=1)
    return float(wendland_c2(r, float(support_over_l0)).sum())


def f_vector(xp, i, j, rij, r, w, n0, dim, size):
    """Eq. (8): F_i = D/n0 sum_j (r_i - r_j) / |r_ij| W(r_ij)  [-], the free-surface indicator vector.

    ``rij`` is r_j - r_i, so particle i receives -rij/r W and j receives +rij/r W.
    """
    e = rij * (w / floor_tiny(xp, r))[:, None]
    return (dim / n0) * (scatter_add(xp, j, e, size) - scatter_add(xp, i, e, size))


def laplacian(xp, i, j, w, phi_i, phi_j, n0, lambda0, dim, size_i, size_j=None, j_index=None):
    """Eq. (5): <lap phi>_i = 2D / (n0 lambda0) sum_j (phi_j - phi_i) W(r_ij)  [phi / m^2].

    ``phi_i``/``phi_j`` are the field values at the pair's two ends (shape (P,) or
    (P, D)).  Returns the contribution to the ``i`` ends (size ``size_i``) and,
    when ``size_j`` is given, to the ``j`` ends (indexed by ``j_index`` or ``j``).
    """
    c = 2.0 * dim / (n0 * lambda0)
    diff = (phi_j - phi_i) * (w if (phi_i.ndim == 1) else w[:, None])
    out_i = c * scatter_add(xp, i, diff, size_i)
    if size_j is None:
        return out_i
    return out_i, -c * scatter_add(xp, j if j_index is None else j_index, diff, size_j)


def near_surface_pairs(xp, near, i, j):
    """1.0 for a fluid pair (i, j) with a near-surface end (``near[i] or near[j]``), else 0.0  [-].

    The pair weight of numerics.velocity_filter_scope = 'near_surface': eq. 5's Laplacian with W_ij times
    this weight filters the surface rows' particle-scale motion and leaves pairs deep in the liquid alone.
    Symmetric in i and j, so the filtered pair terms stay antisymmetric and the liquid's momentum is kept.
    """
    return (near[i] | near[j]).astype(float)


def second_moment(xp, i, r, w, size):
    """S_i = sum_j W(r_ij) r_ij^2 over the pairs (i, j) listed with i as their first end  [m^2].

    On a full lattice support it is lambda0 n0 (eq. 6); ``numerics.laplacian_normalisation = 'local'``
    takes 2D / S_i instead of eq. 5's 2D / (lambda0 n0), so that sum_j (phi_j - phi_i) W_ij 2D / S_i is
    exact for phi = |r - r_i|^2 on any arrangement.
    """
    return scatter_add(xp, i, w * r * r, size)


def first_moment(xp, i, rij, w, size, dim):
    """M_i = sum_j W(r_ij) (r_j - r_i) over the pairs (i, j) listed with i as their first end, (size, D)  [m].

    Zero on a full lattice support.  Where a support is cut short (the free surface) M_i points into the liquid,
    and eq. 5's sum_j W_ij (phi_j - phi_i) of a linear field phi reads grad phi . M_i instead of 0
    (``numerics.hydrostatic_laplacian_limit`` takes the hydrostatic field's share of it out of the PPE's rows).
    ``rij`` is r_j - r_i; pass -rij for pairs whose first end is j.
    """
    return xp.stack([scatter_add(xp, i, w * rij[:, k], size) for k in range(dim)], axis=1)


def velocity_divergence(xp, i, j, rij, r, w, du, n0, dim):
    """<div u> pair term: D/n0 (u_j - u_i) . (r_j - r_i) / |r_ij|^2 W(r_ij)  [1/s].

    The MPS divergence model (the velocity part of eq. 7's source); it is
    symmetric, so each pair adds the same value to both of its particles.
    ``du`` is u_j - u_i.  Returns the per-pair value (scatter it to both ends).
    """
    return (dim / n0) * xp.sum(du * rij, axis=1) / floor_tiny(xp, r * r) * w


def wall_normal_velocity(xp, du, normal):
    """(du . n) n  [m/s], shape (P, D): the part of a fluid-wall pair's relative velocity along the wall's unit normal.

    The fluid rows' divergence takes this in place of u_w - u_i (``numerics.wall_divergence = 'normal'``):
    a wall of particles at rest spaced l0 apart gives a liquid sliding past it at U a divergence of zero
    mean that oscillates at U / l0 with the particle's place between wall particles; the continuum wall
    only bars the normal velocity.  The wall rows keep the whole relative velocity: the spreading of the
    liquid along the wall (du_t/dt in an impact) is theirs to see.
    """
    return xp.sum(du * normal, axis=1)[:, None] * normal


def pressure_gradient_pair(xp, rij, r, w, p_sum, n0, dim):
    """Eq. (4) pair term: D/n0 (P_i + P_j) / |r_ij|^2 (r_j - r_i) W(r_ij)  [Pa/m].

    With ``p_sum`` = P_i + P_j this is the momentum-conserving gradient:
    particle i receives +term, particle j receives -term (antisymmetric), so
    the sum over any closed set of pairs is zero and the force that the liquid
    puts on the wall is the exact reaction.  With ``p_sum`` = P_j - P^_i it is
    the pair term of Koshizuka & Oka's gradient for particle i.
    """
    return rij * ((dim / n0) * p_sum / floor_tiny(xp, r * r) * w)[:, None]


def neighbourhood_min(xp, p_self, i, j, in_ff, p_at_j, p_at_i, bi, in_fb, p_at_b):
    """P^_i = min(P_i, min_j P_j) over the neighbours within the radius  [Pa] (Koshizuka & Oka 1996).

    ``in_ff``/``in_fb`` mask the pairs inside the gradient's radius; ``p_at_j``
    is P at the j end of each fluid pair, ``p_at_i`` at its i end, ``p_at_b``
    at the boundary end of each fluid-boundary pair.
    """
    out = p_self.copy()
    xp.minimum.at(out, i[in_ff], p_at_j[in_ff])
    xp.minimum.at(out, j[in_ff], p_at_i[in_ff])
    xp.minimum.at(out, bi[in_fb], p_at_b[in_fb])
    return out


def lattice_constants(kernel: str, re: float, l0: float, dim: int):
    """n0, lambda0 (eq. 6) and |F|0 (eq. 8) from a lattice particle.

    n0 and lambda0 [m^2] are those of a fully surrounded particle of the
    initial cubic lattice; |F|0 is |F| of a particle on a flat free surface of
    that lattice (its half-space neighbours only), in the same units as eq. 8.
    """
    k = math.ceil(re / l0) + 1
    ax = np.arange(-k, k + 1) * l0
    grid = np.stack([g.ravel() for g in np.meshgrid(*([ax] * dim), indexing="ij")], axis=1)
    r = np.linalg.norm(grid, axis=1)
    keep = r > 0
    grid, r = grid[keep], r[keep]
    w = KERNELS[kernel](r, re)
    n0 = float(w.sum())
    lambda0 = float((w * r * r).sum() / w.sum())
    half = grid[:, -1] <= 1e-12 * l0
    f = (dim / n0) * (-(grid[half] / r[half, None]) * w[half, None]).sum(axis=0)
    return n0, lambda0, float(np.linalg.norm(f))


# the relaxed arrangement's n / n0 of the defaults' weight function and radius, as relaxed_density_ratio computes
# them (tests/test_operators.py recomputes these): a table, so that no simulation pays the relaxation at setup
RELAXED_DENSITY_RATIO = {("tian_wan", 2.1, 2): 1.00509, ("tian_wan", 2.1, 3): 0.98615}
# the same arrangement's Wendland sum (wendland_density, support h in l0) over the lattice's: (kernel, re, h, dim)
RELAXED_WENDLAND_RATIO = {("tian_wan", 2.1, 2.1, 2): 1.00044, ("tian_wan", 2.1, 2.1, 3): 1.00347}

RELAXATION_BOX = {2: 24, 3: 10}      # lattice sites along each side of the periodic box
RELAXATION_ITERATIONS = 500          # shifting iterations (it goes on falling past them: relaxation_history)
RELAXATION_SHIFTING = (0.1, 0.1)     # numerics.shifting_coefficient A and shifting_max [l0]: the defaults'


def relaxed_density_ratio(kernel: str, re_over_l0: float, dim: int, *, use_table: bool = True) -> float:
    """n_relaxed / n0  [-]: the mean number density of the arrangement that particle shifting relaxes a jittered
    lattice to, at the lattice's own density, over the lattice's n0 (:func:`lattice_constants`).

    A liquid's particles do not stay on the initial cubic lattice: shifting and the pressure rearrange them, and
    the rearranged arrangement's kernel sum at the same density is not the lattice's.  A PPE whose density term
    holds n* at the lattice's n0 then compresses (or expands) the liquid until the rearranged n* reaches it.
    The box is periodic (RELAXATION_BOX sites a side, l0 = 1), the start the lattice jittered by 0.25 l0 in each
    direction (seed 0), and each of RELAXATION_ITERATIONS steps moves every particle by Lind et al.'s
    dr = -A l0^2 <grad 1> with the defaults' A = 0.1, at most 0.1 l0: the shifting the solver applies every step.
    """
    key = (kernel, round(float(re_over_l0), 6), int(dim))
    if use_table and RELAXED_DENSITY_RATIO.get(key) is not None:
        return RELAXED_DENSITY_RATIO[key]
    return _relaxed_density_ratio(*key)


@functools.lru_cache(maxsize=None)
def _relaxed_density_ratio(kernel: str, re_over_l0: float, dim: int) -> float:
    return relaxation_history(kernel, re_over_l0, dim, (RELAXATION_ITERATIONS,))[RELAXATION_ITERATIONS]


def relaxed_wendland_ratio(kernel: str, re_over_l0: float, support_over_l0: float, dim: int, *,
                           use_table: bool = True) -> float:
    """rho_W,relaxed / rho_W,lattice  [-]: :func:`wendland_density` (support in l0) over the arrangement of
    :func:`relaxed_density_ratio`, over its sum on the lattice: the reference of the density term's Wendland
    estimate where the density reference is 'relaxed'."""
    key = (kernel, round(float(re_over_l0), 6), round(float(support_over_l0), 6), int(dim))
    if use_table and RELAXED_WENDLAND_RATIO.get(key) is not None:
        return RELAXED_WENDLAND_RATIO[key]
    return _relaxed_wendland_ratio(*key)


@functools.lru_cache(maxsize=None)
def _relaxed_wendland_ratio(kernel: str, re_over_l0: float, support_over_l0: float, dim: int) -> float:
    return relaxation_history(kernel, re_over_l0, dim, (RELAXATION_ITERATIONS,),
                              wendland_support=support_over_l0)[RELAXATION_ITERATIONS]


def relaxation_history(kernel: str, re_over_l0: float, dim: int, marks, *,
                       wendland_support: float | None = None) -> dict[int, float]:
    """{iterations: n / n0}  [-]: :func:`relaxed_density_ratio`'s periodic relaxation, its mean kernel sum over
    the lattice's n0 after each number of shifting iterations in ``marks`` (0: the jittered lattice), to see how
    far the arrangement goes on relaxing past RELAXATION_ITERATIONS.  With ``wendland_support`` (in l0) the
    value recorded is instead the mean :func:`wendland_density` over its lattice sum."""
    from scipy.spatial import cKDTree

    m = RELAXATION_BOX[dim]
    side = float(m)
    ax = np.arange(m) + 0.5
    lattice = np.stack([g.ravel() for g in np.meshgrid(*([ax] * dim), indexing="ij")], axis=1)
    kern, re = KERNELS[kernel], float(re_over_l0)
    n0 = lattice_constants(kernel, re, 1.0, dim)[0]

    def wendland_mean(x):
        h = float(wendland_support)
        pairs = cKDTree(x, boxsize=side).query_pairs(h, output_type="ndarray")
        rij = x[pairs[:, 1]] - x[pairs[:, 0]]
        rij -= side * np.round(rij / side)
        none = np.zeros(0, dtype=np.int64)
        rho = wendland_density(np, pairs[:, 0], pairs[:, 1], np.linalg.norm(rij, axis=1), none, np.zeros(0), h,
                               len(x))
        return float(rho.mean() / wendland_lattice_sum(h, dim))

    def density_and_gradient_of_one(x):
        pairs = cKDTree(x, boxsize=side).query_pairs(re, output_type="ndarray")
        i, j = pairs[:, 0], pairs[:, 1]
        rij = x[j] - x[i]
        rij -= side * np.round(rij / side)
        r = np.linalg.norm(rij, axis=1)
        w = kern(r, re)
        return (particle_number_density(np, i, j, w, len(x)), gradient_of_one(np, i, j, rij, r, w, n0, dim, len(x)))

    x = (lattice + np.random.default_rng(0).uniform(-0.25, 0.25, lattice.shape)) % side
    coefficient, max_shift = RELAXATION_SHIFTING
    interior_normal, interior = np.zeros_like(x), np.zeros(len(x))     # no free surface in a periodic box
    marks = sorted(set(int(k) for k in marks))
    out = {}
    for it in range(marks[-1] + 1):
        if it in marks:
            out[it] = (wendland_mean(x) if wendland_support is not None
                       else float(density_and_gradient_of_one(x)[0].mean() / n0))
        if it == marks[-1]:
            break
        _, grad_one = density_and_gradient_of_one(x)
        x = (x + shifting_displacement(np, grad_one, interior_normal, interior, coefficient, 1.0, max_shift)) % side
    return out


def moment_matrix(xp, targets, rij, r, w, n0, dim, size):
    """M_i = D/n0 sum_j W(r_ij) r_ij (x) r_ij / |r_ij|^2  [-], shape (size, D, D): the identity on a full lattice.

    ``targets`` is the particle each (directed) pair term goes to; an unordered pair that counts
    for both of its particles appears twice (the outer product is the same at both ends).
    """
    e = rij / floor_tiny(xp, r)[:, None]
    out = xp.zeros((size, dim, dim))
    for k in range(dim):
        for m in range(dim):
            out[:, k, m] = scatter_add(xp, targets, w * e[:, k] * e[:, m], size)
    return (dim / n0) * out


def correction_matrix(xp, moment, min_det):
    """C_i = M_i^-1 where det M_i >= min_det (M of :func:`moment_matrix`), else the identity  [-].

    The corrective matrix of the first-order consistent gradient (solver.gradients): with it the
    gradient of any linear field is exact on any arrangement whose M_i is invertible.  For D = 2 and 3
    the inverse is the adjugate over the determinant, written out (as the CUDA kernel's
    invert_or_identity, term for term): a batched LU of many tiny matrices costs far more.
    """
    dim = moment.shape[-1]
    m = moment
    if dim == 2:
        det = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
        adj = xp.stack([xp.stack([m[:, 1, 1], -m[:, 0, 1]], axis=-1),
                        xp.stack([-m[:, 1, 0], m[:, 0, 0]], axis=-1)], axis=-2)
    elif dim == 3:
        c00 = m[:, 1, 1] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 1]
        c01 = m[:, 1, 2] * m[:, 2, 0] - m[:, 1, 0] * m[:, 2, 2]
        c02 = m[:, 1, 0] * m[:, 2, 1] - m[:, 1, 1] * m[:, 2, 0]
        det = m[:, 0, 0] * c00 + m[:, 0, 1] * c01 + m[:, 0, 2] * c02
        adj = xp.stack([
            xp.stack([c00, m[:, 0, 2] * m[:, 2, 1] - m[:, 0, 1] * m[:, 2, 2],
                      m[:, 0, 1] * m[:, 1, 2] - m[:, 0, 2] * m[:, 1, 1]], axis=-1),
            xp.stack([c01, m[:, 0, 0] * m[:, 2, 2] - m[:, 0, 2] * m[:, 2, 0],
                      m[:, 0, 2] * m[:, 1, 0] - m[:, 0, 0] * m[:, 1, 2]], axis=-1),
            xp.stack([c02, m[:, 0, 1] * m[:, 2, 0] - m[:, 0, 0] * m[:, 2, 1],
                      m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]], axis=-1)], axis=-2)
    else:
        det = xp.linalg.det(moment)
        ok = det >= min_det
        eye = xp.broadcast_to(xp.eye(dim), moment.shape)
        return xp.where(ok[:, None, None], xp.linalg.inv(xp.where(ok[:, None, None], moment, eye)), eye)
    ok = det >= min_det
    inv = adj / xp.where(ok, det, 1.0)[:, None, None]
    return xp.where(ok[:, None, None], inv, xp.eye(dim))


def gradient_of_one(xp, i, j, rij, r, w, n0, dim, size):
    """<grad 1>_i = D/n0 sum_j (r_j - r_i) / |r_ij|^2 W(r_ij)  [1/m]: the MPS gradient of a constant.

    Zero on a uniform arrangement; it points towards where particles crowd (the concentration
    gradient of particle shifting).  Unordered pairs: i receives +term, j receives -term.
    """
    e = rij * (w / floor_tiny(xp, r * r))[:, None]
    return (dim / n0) * (scatter_add(xp, i, e, size) - scatter_add(xp, j, e, size))


def shifting_displacement(xp, grad_one, normal, near_surface, coefficient, l0, max_shift):
    """Fickian particle shifting (Lind et al. 2012; Khayyer et al. 2017)  [m], shape (N, D).

    dr_i = -A l0^2 <grad 1>_i in the interior; near the free surface only the part tangent to it,
    dr_i = -A l0^2 (I - n_i n_i) <grad 1>_i, so that the surface does not move along its normal.
    Each shift is capped at ``max_shift`` [m].
    """
    dr = -(coefficient * l0 * l0) * grad_one
    dn = xp.sum(dr * normal, axis=1)
    dr = dr - (near_surface * dn)[:, None] * normal
    size = xp.sqrt(xp.sum(dr * dr, axis=1))
    return dr * xp.minimum(1.0, max_shift / floor_tiny(xp, size))[:, None]


def jacobi_pcg(xp, matvec, b, x0, diag, tol, maxiter):
    """The PPE solver: preconditioned CG (preconditioner diag^-1) for an SPD operator; stops at ||r|| <= tol ||b||.

    Every backend's ``pcg`` runs this algorithm (NumpyBackend's with in-place BLAS updates).

    Returns (x, iterations, ||r|| / ||b||).  A zero right-hand side returns x = 0.
    """
    bnorm = float(xp.sqrt(xp.dot(b, b)))
    if bnorm == 0.0:
        return xp.zeros_like(b), 0, 0.0
    inv = 1.0 / diag
    x = x0.copy()
    r = b - matvec(x)
    z = inv * r
    p = z.copy()
    rz = float(xp.dot(r, z))
    res = float(xp.sqrt(xp.dot(r, r))) / bnorm
    k = 0
    while res > tol and k < maxiter:
        ap = matvec(p)
        alpha = rz / float(xp.dot(p, ap))
        x += alpha * p
        r -= alpha * ap
        res = float(xp.sqrt(xp.dot(r, r))) / bnorm
        k += 1
        if res <= tol:
            break
        z = inv * r
        rz_new = float(xp.dot(r, z))
        p *= rz_new / rz
        p += z
        rz = rz_new
    return x, k, res
