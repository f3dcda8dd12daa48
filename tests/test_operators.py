"""The MPS operators against their definitions: kernel, lattice constants, Laplacian, PPE matrix."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from solver import config_from_dict, make_backend
from solver import operators as ops
from solver.kernels import KERNELS
from solver.simulation import Simulation


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_kernel_properties(name):
    re = 0.021
    r = np.linspace(0, 0.03, 301)
    w = KERNELS[name](r, re)
    assert np.all(w[r >= re] == 0)
    inside = w[(r > 1e-4) & (r < re)]
    assert np.all(inside > 0)
    assert np.all(np.diff(inside) < 0), "W must decrease with distance"
    assert abs(KERNELS[name](np.array([re * (1 - 1e-12)]), re)[0]) < 1e-9, "W(re) = 0 (continuous)"


def test_tian_wan_kernel_values():
    re = 2.1
    w = KERNELS["tian_wan"](np.array([0.0, 1.0, 2.0]), re)
    np.testing.assert_allclose(w, [1 / 0.15 - 1, re / (0.85 + 0.15 * re) - 1, re / (1.7 + 0.15 * re) - 1])


@pytest.mark.parametrize("dim", [2, 3])
def test_lattice_constants_by_hand(dim):
    l0, re = 0.01, 0.021
    n0, lam, f0 = ops.lattice_constants("tian_wan", re, l0, dim)
    w = lambda d: KERNELS["tian_wan"](np.array([d * l0]), re)[0]  # noqa: E731
    if dim == 2:   # 4 at l0, 4 at sqrt2 l0, 4 at 2 l0
        shells = [(4, 1.0), (4, np.sqrt(2)), (4, 2.0)]
    else:          # 6, 12, 8 (sqrt3 = 1.73), 6 at 2 l0
        shells = [(6, 1.0), (12, np.sqrt(2)), (8, np.sqrt(3)), (6, 2.0)]
    n_ref = sum(c * w(d) for c, d in shells)
    lam_ref = sum(c * w(d) * (d * l0) ** 2 for c, d in shells) / n_ref
    assert n0 == pytest.approx(n_ref, rel=1e-12)
    assert lam == pytest.approx(lam_ref, rel=1e-12)
    assert f0 > 0.3  # a flat-surface particle has a large F-vector


def _jittered_cloud(dim, l0, rng, n_side=9, jitter=0.15):
    ax = np.arange(n_side) * l0
    p = np.stack([g.ravel() for g in np.meshgrid(*([ax] * dim), indexing="ij")], axis=1)
    return p + rng.uniform(-jitter, jitter, p.shape) * l0


@pytest.mark.parametrize("dim", [2, 3])
def test_laplacian_of_quadratic_field(dim):
    """Eq. 5 with lambda0 of eq. 6 reproduces lap(|x|^2) = 2D on a full lattice neighbourhood."""
    rng = np.random.default_rng()
    l0, re = 0.01, 0.031
    n0, lam, _ = ops.lattice_constants("tian_wan", re, l0, dim)
    p = _jittered_cloud(dim, l0, rng, n_side=11 if dim == 2 else 9, jitter=0.0)
    a = rng.normal(size=dim)
    phi = (p ** 2).sum(axis=1) + p @ a  # lap = 2 D, the linear part must not contribute
    pairs = cKDTree(p).query_pairs(re, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    r = np.linalg.norm(p[j] - p[i], axis=1)
    w = KERNELS["tian_wan"](r, re)
    li, lj = ops.laplacian(np, i, j, w, phi[i], phi[j], n0, lam, dim, len(p), len(p))
    lap = li + lj
    centre = np.all(np.abs(p - p.mean(axis=0)) < 1.5 * l0, axis=1)
    np.testing.assert_allclose(lap[centre], 2 * dim, rtol=1e-10)


def test_gradient_of_linear_field_on_lattice():
    """Eq. 4 is exact for a linear pressure field on the initial lattice (full neighbourhood)."""
    rng = np.random.default_rng()
    l0, re, dim = 0.01, 0.021, 2
    n0, _, _ = ops.lattice_constants("tian_wan", re, l0, dim)
    p = _jittered_cloud(dim, l0, rng, n_side=9, jitter=0.0)
    g = rng.normal(size=dim) * 1e3
    pres = 2000 + p @ g
    pairs = cKDTree(p).query_pairs(re, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    rij = p[j] - p[i]
    r = np.linalg.norm(rij, axis=1)
    w = KERNELS["tian_wan"](r, re)
    t = ops.pressure_gradient_pair(np, rij, r, w, pres[i] + pres[j], n0, dim)
    grad = ops.scatter_add(np, i, t, len(p)) - ops.scatter_add(np, j, t, len(p))
    centre = np.all(np.abs(p - p.mean(axis=0)) < 1.5 * l0, axis=1)
    np.testing.assert_allclose(grad[centre], np.broadcast_to(g, grad[centre].shape), rtol=1e-9)
    assert len(t) > 3 * len(p) and np.abs(t).max() > 0, "the lattice has pairs with non-zero terms"
    # momentum conservation: the pair terms cancel over the whole set
    np.testing.assert_allclose(grad.sum(axis=0), 0, atol=1e-6 * np.abs(grad).max())


@pytest.mark.parametrize("shape", ["horizontal_cylinder", "box"])
def test_ppe_matrix_is_symmetric_positive_definite(shape):
    cfg = config_from_dict({"tank": {"shape": shape, "length": 0.4, "height": 0.3},
                            "excitation": {"amplitude": 0.015, "frequency": 1.2},
                            "numerics": {"dimension": 2, "spacing": 0.025, "dt": 1e-3, "t_end": 0.2}})
    sim = Simulation(cfg, make_backend("numpy"))
    sim.run()  # a disordered state, not the lattice
    be = sim.backend
    nb = be.neighbours(sim.pos)
    keep = sim.last["keep"]
    a, diag = be.ppe_matrix(nb, keep)
    dense = a.toarray()
    assert np.abs(dense - dense.T).max() <= 1e-12 * np.abs(dense).max()
    eig_min = spla.eigsh(a, k=1, which="SA", return_eigenvectors=False)[0]
    assert eig_min > 0
    np.testing.assert_allclose(a.diagonal(), diag)
    # the Dirichlet rows are identity rows
    assert np.all(dense[~keep][:, ~keep] == np.eye(int((~keep).sum())))


def test_pcg_matches_direct_solve():
    rng = np.random.default_rng()
    n = 200
    m = rng.normal(size=(n, n))
    a = m @ m.T + n * np.eye(n)
    import scipy.sparse as sp
    a = sp.csr_matrix(a)
    b = rng.normal(size=n)
    from solver.backend_numpy import jacobi_pcg
    x, it, res = jacobi_pcg(np, lambda v: a @ v, b, np.zeros(n), a.diagonal(), 1e-12, 1000)
    assert res <= 1e-12 and it > 0
    np.testing.assert_allclose(x, spla.spsolve(a.tocsc(), b), rtol=1e-9)


def _lattice_pairs(dim, l0, re, n_side):
    p = _jittered_cloud(dim, l0, np.random.default_rng(), n_side=n_side, jitter=0.0)
    pairs = cKDTree(p).query_pairs(re, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    rij = p[j] - p[i]
    r = np.linalg.norm(rij, axis=1)
    centre = np.all(np.abs(p - p.mean(axis=0)) < 1.5 * l0, axis=1)
    return p, i, j, rij, r, KERNELS["tian_wan"](r, re), centre


@pytest.mark.parametrize("dim", [2, 3])
def test_min_pressure_gradient_of_linear_field(dim):
    """Koshizuka's (P_j - P^_i) gradient is exact for a linear field on the lattice, whatever its offset."""
    rng = np.random.default_rng()
    l0, re = 0.01, 0.021
    n0, _, _ = ops.lattice_constants("tian_wan", re, l0, dim)
    p, i, j, rij, r, w, centre = _lattice_pairs(dim, l0, re, 9 if dim == 2 else 7)
    g = rng.normal(size=dim) * 1e3
    pres = rng.uniform(0, 1e4) + p @ g
    inside = w > 0
    pmin = ops.neighbourhood_min(np, pres, i, j, inside, pres[j], pres[i], np.zeros(0, int), np.zeros(0, bool),
                                 np.zeros(0))
    assert np.all(pmin <= pres)
    t_i = ops.pressure_gradient_pair(np, rij, r, w, pres[j] - pmin[i], n0, dim)
    t_j = ops.pressure_gradient_pair(np, rij, r, w, pres[i] - pmin[j], n0, dim)
    grad = ops.scatter_add(np, i, t_i, len(p)) - ops.scatter_add(np, j, t_j, len(p))
    np.testing.assert_allclose(grad[centre], np.broadcast_to(g, grad[centre].shape), rtol=1e-9)


@pytest.mark.parametrize("dim", [2, 3])
def test_divergence_of_linear_velocity_field(dim):
    """The MPS divergence D/n0 sum (u_j - u_i).r_ij/r^2 W gives trace(grad u) on the lattice."""
    rng = np.random.default_rng()
    l0, re = 0.01, 0.021
    n0, _, _ = ops.lattice_constants("tian_wan", re, l0, dim)
    p, i, j, rij, r, w, centre = _lattice_pairs(dim, l0, re, 9 if dim == 2 else 7)
    grad_u = rng.normal(size=(dim, dim))
    u = p @ grad_u.T + rng.normal(size=dim)
    t = ops.velocity_divergence(np, i, j, rij, r, w, u[j] - u[i], n0, dim)
    div = ops.scatter_add(np, i, t, len(p)) + ops.scatter_add(np, j, t, len(p))
    np.testing.assert_allclose(div[centre], np.trace(grad_u), rtol=1e-9)


def test_f_vector_vanishes_inside_and_matches_f0_on_a_flat_surface():
    l0, re, dim = 0.01, 0.021, 2
    n0, _, f0 = ops.lattice_constants("tian_wan", re, l0, dim)
    p, i, j, rij, r, w, centre = _lattice_pairs(dim, l0, re, 9)
    f = ops.f_vector(np, i, j, rij, r, w, n0, dim, len(p))
    np.testing.assert_allclose(f[centre], 0, atol=1e-12)
    top = np.isclose(p[:, 1], p[:, 1].max()) & (np.abs(p[:, 0] - p[:, 0].mean()) < 1.5 * l0)
    np.testing.assert_allclose(np.linalg.norm(f[top], axis=1), f0, rtol=1e-12)
    assert np.all(f[top][:, 1] > 0), "F points out of the liquid"
