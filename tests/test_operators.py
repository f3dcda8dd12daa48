"""The MPS operators against their definitions: kernel, lattice constants, Laplacian, PPE matrix."""

from types import SimpleNamespace

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from solver import ConfigError, config_from_dict, make_backend, run
from solver import operators as ops
from solver.kernels import KERNELS
from solver.simulation import Simulation
from solver.gradients import CORRECTION_MIN_DET, GRADIENT_MODELS
from solver.surface import SURFACE_PRESSURES

SEED = 20261215   # every random generator of these tests is seeded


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


def test_tian_wan_smooth_kernel_values_and_zero_slope_at_re():
    """re/s + s/re - 2 with s = 0.85 r + 0.15 re, by hand, and W ~ 0.85^2 (1 - r/re)^2 at the edge: its slope
    vanishes at r = re, where eq. 3's is -0.85 / re."""
    re = 2.1
    s = lambda r: 0.85 * r + 0.15 * re  # noqa: E731
    r = np.array([0.0, 1.0, 2.0])
    np.testing.assert_allclose(KERNELS["tian_wan_smooth"](r, re), re / s(r) + s(r) / re - 2, rtol=1e-12)
    for delta in (1e-2, 1e-3):
        w = KERNELS["tian_wan_smooth"](np.array([re * (1 - delta)]), re)[0]
        assert w / delta ** 2 == pytest.approx(0.85 ** 2, rel=2 * delta), "W must fall to zero quadratically at re"
        slope_eq3 = (KERNELS["tian_wan"](np.array([re * (1 - delta)]), re)[0]) / (re * delta)
        assert slope_eq3 == pytest.approx(0.85 / re, rel=2 * delta)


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
    rng = np.random.default_rng(SEED)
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
    rng = np.random.default_rng(SEED)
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
    run(sim)  # a disordered state, not the lattice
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
    rng = np.random.default_rng(SEED)
    n = 200
    m = rng.normal(size=(n, n))
    a = m @ m.T + n * np.eye(n)
    import scipy.sparse as sp
    a = sp.csr_matrix(a)
    b = rng.normal(size=n)
    from solver.operators import jacobi_pcg
    x, it, res = jacobi_pcg(np, lambda v: a @ v, b, np.zeros(n), a.diagonal(), 1e-12, 1000)
    assert res <= 1e-12 and it > 0
    np.testing.assert_allclose(x, spla.spsolve(a.tocsc(), b), rtol=1e-9)


def _lattice(dim, n_side=None, l0=0.01, re=0.021):
    """Pairs of a perfect lattice block (tian_wan kernel), its lattice constants, and its central particles."""
    p = _jittered_cloud(dim, l0, np.random.default_rng(SEED), n_side=n_side or (9 if dim == 2 else 7), jitter=0.0)
    pairs = cKDTree(p).query_pairs(re, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    rij = p[j] - p[i]
    r = np.linalg.norm(rij, axis=1)
    n0, _, f0 = ops.lattice_constants("tian_wan", re, l0, dim)
    centre = np.all(np.abs(p - p.mean(axis=0)) < 1.5 * l0, axis=1)
    return SimpleNamespace(p=p, i=i, j=j, rij=rij, r=r, w=KERNELS["tian_wan"](r, re), centre=centre, n0=n0, f0=f0, l0=l0)


@pytest.mark.parametrize("dim", [2, 3])
def test_min_pressure_gradient_of_linear_field(dim):
    """Koshizuka's (P_j - P^_i) gradient is exact for a linear field on the lattice, whatever its offset."""
    rng = np.random.default_rng(SEED)
    lat = _lattice(dim)
    p, i, j, rij, r, w, centre, n0 = lat.p, lat.i, lat.j, lat.rij, lat.r, lat.w, lat.centre, lat.n0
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
    rng = np.random.default_rng(SEED)
    lat = _lattice(dim)
    p, i, j, rij, r, w, centre, n0 = lat.p, lat.i, lat.j, lat.rij, lat.r, lat.w, lat.centre, lat.n0
    grad_u = rng.normal(size=(dim, dim))
    u = p @ grad_u.T + rng.normal(size=dim)
    t = ops.velocity_divergence(np, i, j, rij, r, w, u[j] - u[i], n0, dim)
    div = ops.scatter_add(np, i, t, len(p)) + ops.scatter_add(np, j, t, len(p))
    np.testing.assert_allclose(div[centre], np.trace(grad_u), rtol=1e-9)


def test_f_vector_vanishes_inside_and_matches_f0_on_a_flat_surface():
    dim = 2
    lat = _lattice(dim)
    p, i, j, rij, r, w, centre, n0, f0, l0 = lat.p, lat.i, lat.j, lat.rij, lat.r, lat.w, lat.centre, lat.n0, lat.f0, lat.l0
    f = ops.f_vector(np, i, j, rij, r, w, n0, dim, len(p))
    np.testing.assert_allclose(f[centre], 0, atol=1e-12)
    top = np.isclose(p[:, 1], p[:, 1].max()) & (np.abs(p[:, 0] - p[:, 0].mean()) < 1.5 * l0)
    np.testing.assert_allclose(np.linalg.norm(f[top], axis=1), f0, rtol=1e-12)
    assert np.all(f[top][:, 1] > 0), "F points out of the liquid"


def _disordered_scene(dim, rng):
    """A small tank after a short forced run (disordered particles), fresh random velocities and pressures."""
    tank = {"shape": "box", "length": 0.16, "width": 0.1, "height": 0.12, "fill": 0.6}
    cfg = config_from_dict({"tank": tank, "excitation": {"amplitude": 0.01, "frequency": 2.0},
                            "numerics": {"dimension": dim, "spacing": 0.02 if dim == 3 else 0.01, "dt": 1e-3,
                                         "t_end": 0.05}})
    sim = Simulation(cfg, make_backend("numpy"))
    run(sim)
    be = sim.backend
    vel = rng.normal(size=sim.pos.shape)
    p_fw = rng.uniform(0, 2000, sim.nf + sim.nw)
    p_dummy = rng.uniform(0, 2000, sim.nd)
    return sim, be, np.array(sim.pos), vel, p_fw, p_dummy


def _reference_pairs(be, pos):
    """Every fluid-fluid and fluid-boundary pair within the largest radius, by a fresh k-d tree search."""
    ff = cKDTree(pos).query_pairs(be.r_max, output_type="ndarray")
    i, j = ff[:, 0], ff[:, 1]
    fb = cKDTree(pos).sparse_distance_matrix(cKDTree(be.boundary_positions), be.r_max, output_type="ndarray")
    bi, bj = fb["i"].astype(int), fb["j"].astype(int)
    rij, rib = pos[j] - pos[i], be.boundary_positions[bj] - pos[bi]
    return i, j, rij, np.linalg.norm(rij, axis=1), bi, bj, rib, np.linalg.norm(rib, axis=1)


def _lattice_neighbours(dim, l0):
    """r_j - r_i [m] of every other site of a cubic lattice of spacing l0 within 4 l0 along each axis of site i."""
    axes = [np.arange(-4, 5) * l0] * dim
    lattice = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    return lattice[np.any(lattice != 0.0, axis=1)]


def _close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(b).max())


@pytest.mark.parametrize("dim", [2, 3])
def test_numpy_backend_operators_match_the_pair_functions(dim):
    """NumpyBackend (per-coordinate sums over its Verlet lists) against solver.operators over fresh pair lists."""
    rng = np.random.default_rng(SEED)
    sim, be, pos, vel, p_fw, p_dummy = _disordered_scene(dim, rng)
    nf, nw, d = sim.nf, sim.nw, dim
    nb = be.neighbours(pos)
    i, j, rij, r, bi, bj, rib, rb = _reference_pairs(be, pos)
    assert len(nb.ff.i) == len(i) and len(nb.fb.i) == len(bi), "the backend keeps exactly the pairs within r_max"
    kern, s = be.kernel, be.s
    wall = bj < nw
    # number density (fluid and wall rows)
    re = s.radii["number_density"]
    w, wb = kern(r, re), kern(rb, re)
    n_ref = np.concatenate([ops.particle_number_density(np, i, j, w, nf) + ops.scatter_add(np, bi, wb, nf),
                            be.wall_static_density + ops.scatter_add(np, bj[wall], wb[wall], nw)])
    _close(be.number_density(nb), n_ref)
    # F-vector (eq. 8): fluid pairs and the boundary neighbours
    n0 = s.n0["number_density"]
    f = ops.f_vector(np, i, j, rij, r, w, n0, d, nf)
    f -= (d / n0) * ops.scatter_add(np, bi, rib * (wb / rb)[:, None], nf)
    _close(be.f_vector_norm(nb), np.linalg.norm(f, axis=1))
    # viscosity (eq. 5), walls at rest, and its wall part
    re = s.radii["laplacian"]
    w, wb = kern(r, re), kern(rb, re)
    nu = 1e-6
    a_i, a_j = ops.laplacian(np, i, j, w, vel[i], vel[j], s.n0["laplacian"], s.lambda0["laplacian"], d, nf, nf)
    a_b = ops.laplacian(np, bi, bj, wb, vel[bi], np.zeros((len(bi), d)), s.n0["laplacian"], s.lambda0["laplacian"], d,
                        nf)
    acc, acc_wall = be.viscous_acceleration(nb, vel, nu)
    _close(acc, nu * (a_i + a_j + a_b))
    _close(acc_wall, -nu * a_b.sum(axis=0))
    # numerics.velocity_filter: an extra viscosity on the fluid pairs only; the wall part is nu's alone
    nu_f = 3e-4
    acc, acc_wall = be.viscous_acceleration(nb, vel, nu, nu_f)
    _close(acc, (nu + nu_f) * (a_i + a_j) + nu * a_b)
    _close(acc_wall, -nu * a_b.sum(axis=0))
    # the filter alone: no force on the tank, and the liquid's momentum kept (pairwise opposite terms)
    acc, acc_wall = be.viscous_acceleration(nb, vel, 0.0, nu_f)
    assert np.all(acc_wall == 0)
    assert np.abs(acc.sum(axis=0)).max() <= 1e-12 * np.abs(acc).sum()
    assert np.abs(acc).max() > 0
    # numerics.velocity_filter_scope = 'near_surface': the filter on the pairs with a flagged end only
    near = pos[:nf, -1] > np.quantile(pos[:nf, -1], 0.7)   # the top 30 %, as the surface rows would be
    m = ops.near_surface_pairs(np, near, i, j)
    assert 0 < m.mean() < 1, "the mask must take some pairs and leave others"
    f_i, f_j = ops.laplacian(np, i, j, w * m, vel[i], vel[j], s.n0["laplacian"], s.lambda0["laplacian"], d, nf, nf)
    acc, acc_wall = be.viscous_acceleration(nb, vel, nu, nu_f, near)
    _close(acc, nu * (a_i + a_j + a_b) + nu_f * (f_i + f_j))
    _close(acc_wall, -nu * a_b.sum(axis=0))
    acc, acc_wall = be.viscous_acceleration(nb, vel, 0.0, nu_f, near)
    assert np.all(acc_wall == 0) and np.abs(acc.sum(axis=0)).max() <= 1e-12 * np.abs(acc).sum()
    far = ~near & ~np.isin(np.arange(nf), np.concatenate([i[near[j]], j[near[i]]]))
    assert far.any() and np.all(acc[far] == 0), "a particle with no flagged neighbour sees no filter"
    _close(be.viscous_acceleration(nb, vel, nu, nu_f, np.ones(nf, bool))[0], (nu + nu_f) * (a_i + a_j) + nu * a_b)
    # divergence of fluid and wall rows
    re, n0 = s.radii["gradient"], s.n0["gradient"]
    w, wb = kern(r, re), kern(rb, re)
    t = ops.velocity_divergence(np, i, j, rij, r, w, vel[j] - vel[i], n0, d)
    t_f = ops.scatter_add(np, i, t, nf) + ops.scatter_add(np, j, t, nf)
    fi, fj, normals = bi[wall], bj[wall], s.wall_normals
    for walls, du_fluid_rows, du_wall_rows in (
            ("full", -vel[fi], -vel[fi]),
            ("normal", ops.wall_normal_velocity(np, -vel[fi], normals[fj]), -vel[fi])):
        tf = ops.velocity_divergence(np, fi, fj, rib[wall], rb[wall], wb[wall], du_fluid_rows, n0, d)
        tw = ops.velocity_divergence(np, fi, fj, rib[wall], rb[wall], wb[wall], du_wall_rows, n0, d)
        div_ref = np.concatenate([t_f + ops.scatter_add(np, fi, tf, nf), ops.scatter_add(np, fj, tw, nw)])
        _close(be.divergence(nb, vel, walls), div_ref)
    # pressure gradient, both models, and the eq. 4 wall reaction that is the force on the tank
    p_b = np.concatenate([p_fw[nf:], p_dummy])
    wall_ref = ops.pressure_gradient_pair(np, rib, rb, wb, p_fw[bi] + p_b[bj], n0, d).sum(axis=0)
    t = ops.pressure_gradient_pair(np, rij, r, w, p_fw[i] + p_fw[j], n0, d)
    g_ref = (ops.scatter_add(np, i, t, nf) - ops.scatter_add(np, j, t, nf)
             + ops.scatter_add(np, bi, ops.pressure_gradient_pair(np, rib, rb, wb, p_fw[bi] + p_b[bj], n0, d), nf))
    g, g_wall = be.pressure_gradient(nb, p_fw, p_dummy, "symmetric")
    _close(g, g_ref)
    _close(g_wall, wall_ref)
    p_min = ops.neighbourhood_min(np, p_fw[:nf], i, j, w > 0, p_fw[j], p_fw[i], bi, wb > 0, p_b[bj])
    t_i = ops.pressure_gradient_pair(np, rij, r, w, p_fw[j] - p_min[i], n0, d)
    t_j = ops.pressure_gradient_pair(np, rij, r, w, p_fw[i] - p_min[j], n0, d)
    g_ref = (ops.scatter_add(np, i, t_i, nf) - ops.scatter_add(np, j, t_j, nf)
             + ops.scatter_add(np, bi, ops.pressure_gradient_pair(np, rib, rb, wb, p_b[bj] - p_min[bi], n0, d), nf))
    g, g_wall = be.pressure_gradient(nb, p_fw, p_dummy, "min_pressure")
    _close(g, g_ref)
    _close(g_wall, wall_ref)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("walls", ["full", "normal"])
def test_source_divergence_with_the_walls_moving_by_the_body_force(dim, walls):
    """numerics.divergence_wall_velocity = 'body' against the pair functions with u_w = dt b: the fluid rows'
    wall pairs take dt b_i - u_i, the wall rows dt b_w - u_i; a liquid at rest (u* = dt b) has no divergence."""
    from solver.simulation import source_divergence
    rng = np.random.default_rng(SEED + 1)
    sim, be, pos, vel, _, _ = _disordered_scene(dim, rng)
    nf, nw, d, dt = sim.nf, sim.nw, dim, 1e-3
    nb = be.neighbours(pos)
    i, j, rij, r, bi, bj, rib, rb = _reference_pairs(be, pos)
    wall = bj < nw
    fi, fj = bi[wall], bj[wall]
    re, n0, normals = be.s.radii["gradient"], be.s.n0["gradient"], be.s.wall_normals
    w, wb = be.kernel(r, re), be.kernel(rb[wall], re)
    # a rotating tank's body fields: one per fluid and wall particle
    body_f, body_w = rng.normal(size=(nf, d)) * 10.0, rng.normal(size=(nw, d)) * 10.0
    t = ops.velocity_divergence(np, i, j, rij, r, w, vel[j] - vel[i], n0, d)
    du_f = dt * body_f[fi] - vel[fi]
    if walls == "normal":
        du_f = ops.wall_normal_velocity(np, du_f, normals[fj])
    tf = ops.velocity_divergence(np, fi, fj, rib[wall], rb[wall], wb, du_f, n0, d)
    tw = ops.velocity_divergence(np, fi, fj, rib[wall], rb[wall], wb, dt * body_w[fj] - vel[fi], n0, d)
    div_ref = np.concatenate([ops.scatter_add(np, i, t, nf) + ops.scatter_add(np, j, t, nf)
                              + ops.scatter_add(np, fi, tf, nf), ops.scatter_add(np, fj, tw, nw)])
    _close(source_divergence(be, nb, vel, body_f, body_w, dt, walls, "body"), div_ref)
    _close(source_divergence(be, nb, vel, body_f, body_w, dt, walls, "rest"), be.divergence(nb, vel, walls))
    # a tank that does not rotate: one body vector; the liquid at rest, u* = dt b, has no divergence anywhere
    b = np.array([0.0] * (d - 1) + [-9.81])
    assert np.abs(be.divergence(nb, np.tile(dt * b, (nf, 1)), walls)).max() > 1e-3, "the walls at rest do see it"
    np.testing.assert_allclose(source_divergence(be, nb, np.tile(dt * b, (nf, 1)), b, b, dt, walls, "body"), 0.0,
                               atol=1e-12)
    # the uniform case is the per-particle one with every b_i = b_w = b
    _close(source_divergence(be, nb, vel, b, b, dt, walls, "body"),
           source_divergence(be, nb, vel, np.tile(b, (nf, 1)), np.tile(b, (nw, 1)), dt, walls, "body"))


@pytest.mark.parametrize("dim", [2, 3])
def test_numpy_ppe_matrix_matches_its_definition(dim):
    """The CSR matrix of non-zeros against a dense A built entry by entry from eq. 5 (with wall-wall pairs)."""
    rng = np.random.default_rng(SEED)
    sim, be, pos, _, _, _ = _disordered_scene(dim, rng)
    nf, nw = sim.nf, sim.nw
    size = nf + nw
    keep = rng.random(size) < 0.8
    a, diag = be.ppe_matrix(be.neighbours(pos), keep)
    everything = np.concatenate([pos, be.boundary_positions[:nw]])   # fluid and wall unknowns
    pairs = cKDTree(everything).query_pairs(be.s.radii["laplacian"], output_type="ndarray")
    r = np.linalg.norm(everything[pairs[:, 1]] - everything[pairs[:, 0]], axis=1)
    w = be.kernel(r, be.s.radii["laplacian"])
    c = 2.0 * dim / (be.s.n0["laplacian"] * be.s.lambda0["laplacian"])
    dense = np.zeros((size, size))
    for (p, q), wpq in zip(pairs, w):
        dense[p, p] += c * wpq
        dense[q, q] += c * wpq
        if keep[p] and keep[q]:
            dense[p, q] = dense[q, p] = -c * wpq
    dense[~keep, :] = 0.0
    dense[:, ~keep] = 0.0
    dense[~keep, ~keep] = 1.0
    _close(a.toarray(), dense)
    # the artificial sound speed's k = 1/(c dt)^2 on the kept fluid rows' diagonal only
    k = 3.7e4
    a_k, diag_k = be.ppe_matrix(be.neighbours(pos), keep, k)
    shift = np.zeros(size)
    shift[:nf] = k * keep[:nf]
    _close(a_k.toarray(), dense + np.diag(shift))
    _close(diag_k, np.diag(dense) + shift)
    _close(diag, np.diag(dense))
    assert np.all(a.data != 0), "only non-zero entries are stored"


@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_gradient_is_exact_for_linear_fields_on_disordered_particles(dim):
    """C_i D/n0 sum (P_j - P_i) r_ij W / r^2 gives grad P exactly on a jittered cloud, its truncated
    (free-surface-like) edges included; the uncorrected gradient does not."""
    rng = np.random.default_rng(SEED + dim)
    l0, re = 0.01, 0.021
    n0, _, _ = ops.lattice_constants("tian_wan", re, l0, dim)
    p = _jittered_cloud(dim, l0, rng, n_side=10 if dim == 2 else 8, jitter=0.3)
    pairs = cKDTree(p).query_pairs(re, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    rij = p[j] - p[i]
    r = np.linalg.norm(rij, axis=1)
    w = KERNELS["tian_wan"](r, re)
    m = ops.moment_matrix(np, np.concatenate([i, j]), np.concatenate([rij, rij]), np.concatenate([r, r]),
                          np.concatenate([w, w]), n0, dim, len(p))
    c = ops.correction_matrix(np, m, CORRECTION_MIN_DET)
    ok = np.linalg.det(m) >= CORRECTION_MIN_DET
    edge = ~np.all(np.abs(p - p.mean(axis=0)) < (p.max(axis=0) - p.mean(axis=0)) - 2.5 * l0, axis=1)
    assert ok.mean() > 0.85 and (ok & edge).sum() > 0.5 * edge.sum(), "the block's edges keep their matrix"
    g = rng.normal(size=dim) * 1e3
    pres = rng.uniform(0, 1e4) + p @ g
    t = ops.pressure_gradient_pair(np, rij, r, w, pres[j] - pres[i], n0, dim)
    plain = ops.scatter_add(np, i, t, len(p)) + ops.scatter_add(np, j, t, len(p))   # (P_i - P_j)(-r_ij) = same term
    corrected = np.einsum("nkl,nl->nk", c, plain)
    np.testing.assert_allclose(corrected[ok], np.broadcast_to(g, corrected[ok].shape), rtol=1e-9,
                               atol=1e-9 * np.abs(g).max())
    assert np.abs(plain[ok] - g).max() > 0.05 * np.abs(g).max(), "the uncorrected gradient is not exact here"


def test_correction_matrix_falls_back_to_identity_for_a_lonely_particle():
    m = np.zeros((2, 2, 2))
    m[0] = np.eye(2) * 2.0
    m[1] = [[1.0, 0.0], [0.0, 1e-3]]   # one neighbour in line: singular direction
    c = ops.correction_matrix(np, m, CORRECTION_MIN_DET)
    np.testing.assert_allclose(c[0], np.eye(2) / 2.0)
    np.testing.assert_allclose(c[1], np.eye(2))


@pytest.mark.parametrize("dim", [2, 3])
def test_correction_matrix_is_the_inverse_where_invertible(dim):
    """The written-out adjugate inverse against LAPACK's on random matrices, some below min_det
    (those get the identity), poisoned output shape and dtype checked."""
    rng = np.random.default_rng(SEED + 10 * dim)
    a = rng.normal(size=(200, dim, dim))
    m = a @ np.swapaxes(a, 1, 2) + 0.1 * rng.normal(size=(200, dim, dim))   # mostly well conditioned, not symmetric
    m[:20] *= 1e-3                                                             # determinants below min_det
    c = ops.correction_matrix(np, m, CORRECTION_MIN_DET)
    ok = np.linalg.det(m) >= CORRECTION_MIN_DET
    assert c.shape == m.shape and c.dtype == m.dtype and 0 < ok.sum() < len(m) and not ok[:20].any()
    np.testing.assert_allclose(c[ok], np.linalg.inv(m[ok]), rtol=1e-10, atol=1e-12 * np.abs(np.linalg.inv(m[ok])).max())
    np.testing.assert_array_equal(c[~ok], np.broadcast_to(np.eye(dim), c[~ok].shape))


def test_shifting_moves_surface_particles_only_along_the_surface():
    rng = np.random.default_rng(SEED)
    grad_one = rng.normal(size=(50, 3))
    normal = rng.normal(size=(50, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    near = (rng.random(50) < 0.5).astype(float)
    dr = ops.shifting_displacement(np, grad_one, normal, near, 0.1, 0.01, 1.0)
    np.testing.assert_allclose(np.sum(dr * normal, axis=1)[near > 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(dr[near == 0], -0.1 * 0.01 ** 2 * grad_one[near == 0])
    capped = ops.shifting_displacement(np, grad_one * 1e6, normal, near, 0.1, 0.01, 1e-4)
    assert np.linalg.norm(capped, axis=1).max() <= 1e-4 * (1 + 1e-12)


def test_gradient_of_one_vanishes_on_a_lattice_and_points_to_crowding():
    lat = _lattice(2)
    g1 = ops.gradient_of_one(np, lat.i, lat.j, lat.rij, lat.r, lat.w, lat.n0, 2, len(lat.p))
    np.testing.assert_allclose(g1[lat.centre], 0.0, atol=1e-9 / lat.l0)
    # a particle with an extra neighbour close on its +y side is pushed to -y by -grad 1
    p = np.concatenate([lat.p, lat.p[lat.centre][:1] + [0.0, 0.4 * lat.l0]])
    pairs = cKDTree(p).query_pairs(0.021, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    r = np.linalg.norm(p[j] - p[i], axis=1)
    g1 = ops.gradient_of_one(np, i, j, p[j] - p[i], r, KERNELS["tian_wan"](r, 0.021), lat.n0, 2, len(p))
    k = np.flatnonzero(lat.centre)[0]
    assert g1[k, 1] > 0 and abs(g1[k, 0]) < 1e-6 * abs(g1[k, 1])


def test_half_cell_surface_pressure():
    f = np.array([[0.0, 0.7], [0.5, 0.0], [0.0, -0.7]])      # up, sideways, down (a roof)
    body = np.array([0.0, -9.81])
    pres = SURFACE_PRESSURES["half_cell"](np, f, body, 1000.0, 0.01)
    np.testing.assert_allclose(pres, [1000 * 9.81 * 0.005, 0.0, 0.0], atol=1e-12)
    assert SURFACE_PRESSURES["zero"](np, f, body, 1000.0, 0.01) is None


@pytest.mark.parametrize("dim", [2, 3])
def test_numpy_backend_new_operators_match_the_pair_functions(dim):
    """Corrective matrix, corrected gradients, shifting vectors and the Dirichlet coupling of NumpyBackend
    against solver.operators over fresh pair lists of a disordered scene."""
    rng = np.random.default_rng(SEED + 10 * dim)
    sim, be, pos, vel, p_fw, p_dummy = _disordered_scene(dim, rng)
    nf, nw, d = sim.nf, sim.nw, dim
    nb = be.neighbours(pos)
    i, j, rij, r, bi, bj, rib, rb = _reference_pairs(be, pos)
    kern, s = be.kernel, be.s
    re, n0 = s.radii["gradient"], s.n0["gradient"]
    w, wb = kern(r, re), kern(rb, re)
    m = ops.moment_matrix(np, np.concatenate([i, j, bi]), np.concatenate([rij, rij, rib]), np.concatenate([r, r, rb]),
                          np.concatenate([w, w, wb]), n0, d, nf)
    c = ops.correction_matrix(np, m, CORRECTION_MIN_DET)
    _close(be.correction_matrix(nb), c)
    p_b = np.concatenate([p_fw[nf:], p_dummy])
    t = ops.pressure_gradient_pair(np, rij, r, w, p_fw[j] - p_fw[i], n0, d)
    plain = (ops.scatter_add(np, i, t, nf) + ops.scatter_add(np, j, t, nf)
             + ops.scatter_add(np, bi, ops.pressure_gradient_pair(np, rib, rb, wb, p_b[bj] - p_fw[bi], n0, d), nf))
    g, _ = be.pressure_gradient(nb, p_fw, p_dummy, "corrected")
    _close(g, np.einsum("nkl,nl->nk", c, plain))
    p_min = ops.neighbourhood_min(np, p_fw[:nf], i, j, w > 0, p_fw[j], p_fw[i], bi, wb > 0, p_b[bj])
    t_i = ops.pressure_gradient_pair(np, rij, r, w, p_fw[j] - p_min[i], n0, d)
    t_j = ops.pressure_gradient_pair(np, rij, r, w, p_fw[i] - p_min[j], n0, d)
    plain = (ops.scatter_add(np, i, t_i, nf) - ops.scatter_add(np, j, t_j, nf)
             + ops.scatter_add(np, bi, ops.pressure_gradient_pair(np, rib, rb, wb, p_b[bj] - p_min[bi], n0, d), nf))
    g, _ = be.pressure_gradient(nb, p_fw, p_dummy, "corrected_min_pressure")
    _close(g, np.einsum("nkl,nl->nk", c, plain))
    # shifting vectors: <grad 1> (gradient radius) and the F-vector (number-density radius)
    g1 = ops.gradient_of_one(np, i, j, rij, r, w, n0, d, nf) + (d / n0) * ops.scatter_add(
        np, bi, rib * (wb / rb ** 2)[:, None], nf)
    re_n, n0_n = s.radii["number_density"], s.n0["number_density"]
    w_n, wb_n = kern(r, re_n), kern(rb, re_n)
    f = ops.f_vector(np, i, j, rij, r, w_n, n0_n, d, nf) - (d / n0_n) * ops.scatter_add(
        np, bi, rib * (wb_n / rb)[:, None], nf)
    g1_be, f_be = be.shifting_vectors(nb)
    _close(g1_be, g1)
    _close(f_be, f)
    # Dirichlet coupling: c sum_j W_ij P_j over fixed fluid neighbours, for kept fluid and wall rows
    keep = rng.random(nf + nw) < 0.7
    pf = rng.uniform(0, 100, nf)
    re_l = s.radii["laplacian"]
    cl = 2.0 * d / (s.n0["laplacian"] * s.lambda0["laplacian"])
    v = np.where(keep[:nf], 0.0, pf)
    w_l, wb_l = kern(r, re_l), kern(rb, re_l)
    wall = bj < nw
    ref = np.concatenate([ops.scatter_add(np, i, w_l * v[j], nf) + ops.scatter_add(np, j, w_l * v[i], nf),
                          ops.scatter_add(np, bj[wall], wb_l[wall] * v[bi[wall]], nw)]) * cl * keep
    _close(be.dirichlet_coupling(nb, keep, pf), ref)
    assert set(GRADIENT_MODELS) >= {"symmetric", "min_pressure", "corrected", "corrected_min_pressure"}


@pytest.mark.parametrize("dim", [2, 3])
def test_laplacian_second_moment_matches_its_definition(dim):
    """S_i = sum_j W_ij r_ij^2 (numerics.laplacian_normalisation = 'local') of NumpyBackend against
    solver.operators.second_moment over fresh pair lists of a disordered scene, and lambda0 n0 (eq. 6) for a
    particle with a full lattice support."""
    rng = np.random.default_rng(SEED + 20 * dim)
    sim, be, pos, vel, p_fw, p_dummy = _disordered_scene(dim, rng)
    nf = sim.nf
    nb = be.neighbours(pos)
    i, j, rij, r, bi, bj, rib, rb = _reference_pairs(be, pos)
    re = be.s.radii["laplacian"]
    w, wb = be.kernel(r, re), be.kernel(rb, re)
    ref = ops.second_moment(np, i, r, w, nf) + ops.second_moment(np, j, r, w, nf) + ops.second_moment(np, bi, rb, wb, nf)
    got = be.laplacian_second_moment(nb)
    _close(got, ref)
    assert np.std(got / (be.s.n0["laplacian"] * be.s.lambda0["laplacian"])) > 0.01, "the disorder shows in S_i"
    # on the lattice: lambda0 n0 = sum_j W_ij r_ij^2 over the full support
    l0 = 0.01
    d = _lattice_neighbours(dim, l0)
    dist = np.linalg.norm(d, axis=1)
    n0, lam = ops.lattice_constants("tian_wan", 2.1 * l0, l0, dim)[:2]
    s_lattice = ops.second_moment(np, np.zeros(len(dist), int), dist, KERNELS["tian_wan"](dist, 2.1 * l0), 1)[0]
    assert s_lattice == pytest.approx(n0 * lam, rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_laplacian_first_moment_matches_its_definition(dim):
    """M_i = sum_j W_ij (r_j - r_i) (numerics.hydrostatic_laplacian_limit) of NumpyBackend against
    solver.operators.first_moment over fresh pair lists of a disordered scene (fluid and wall neighbours, not the
    dummies, as eq. 5's rows hold them), and 0 for a particle with a full lattice support."""
    rng = np.random.default_rng(SEED + 30 * dim)
    sim, be, pos, vel, p_fw, p_dummy = _disordered_scene(dim, rng)
    nf, nw = sim.nf, sim.nw
    nb = be.neighbours(pos)
    i, j, rij, r, bi, bj, rib, rb = _reference_pairs(be, pos)
    re = be.s.radii["laplacian"]
    w, wb = be.kernel(r, re), be.kernel(rb, re)
    wall = bj < nw
    ref = (ops.first_moment(np, i, rij, w, nf, dim) + ops.first_moment(np, j, -rij, w, nf, dim)
           + ops.first_moment(np, bi[wall], rib[wall], wb[wall], nf, dim))
    got = be.laplacian_first_moment(nb)
    assert got.shape == (nf, dim)
    _close(got, ref)
    assert np.abs(ref).max() > 0.2 * be.s.n0["laplacian"] * sim.l0, "the surface rows' moments are a share of n0 l0"
    # on the lattice the support is symmetric: M_i = 0
    l0 = 0.01
    d = _lattice_neighbours(dim, l0)
    dist = np.linalg.norm(d, axis=1)
    m = ops.first_moment(np, np.zeros(len(dist), int), d, KERNELS["tian_wan"](dist, 2.1 * l0), 1, dim)
    assert np.abs(m).max() < 1e-15


@pytest.mark.parametrize("dim", [2, 3])
def test_wendland_density_matches_its_definition(dim):
    """rho_W,i = 1 + sum_j W_C2(r_ij, h) (numerics.density_term_estimate = 'wendland') of NumpyBackend against a
    brute-force sum over every particle of a disordered scene (fluid, wall and dummy) and against
    solver.operators.wendland_density over fresh pair lists; a fully surrounded lattice particle reads
    wendland_lattice_sum; the Wendland function is 1 at 0, 0 from h on, and decreasing."""
    from solver.kernels import wendland_c2
    rng = np.random.default_rng(SEED + 50 * dim)
    sim, be, pos, vel, p_fw, p_dummy = _disordered_scene(dim, rng)
    nf = sim.nf
    h = be.r_max * 0.9
    got = be.wendland_density(be.neighbours(pos), h)
    everyone = np.concatenate([pos, be.boundary_positions])
    brute = np.array([wendland_c2(np.linalg.norm(everyone - x, axis=1), h).sum() for x in pos])   # self: W(0) = 1
    _close(got, brute)
    i, j, rij, r, bi, bj, rib, rb = _reference_pairs(be, pos)
    _close(got, ops.wendland_density(np, i, j, r, bi, rb, h, nf))
    assert np.std(got) > 0.01 * got.mean(), "the disorder shows in rho_W"
    q = np.linspace(0.0, 1.2, 121)
    wq = wendland_c2(q, 1.0)
    assert wq[0] == 1.0 and np.all(wq[q >= 1.0] == 0.0) and np.all(np.diff(wq[q < 1.0]) < 0)
    l0 = 0.01
    d = _lattice_neighbours(dim, l0)
    dist = np.linalg.norm(d, axis=1)
    z = np.zeros(0, int)
    rho = ops.wendland_density(np, np.zeros(len(dist), int), np.arange(len(dist)) + 1, dist, z,
                               np.zeros(0), 2.1 * l0, 1)[0]
    assert rho == pytest.approx(ops.wendland_lattice_sum(2.1, dim), rel=1e-12)


def test_surface_blend_weight():
    """numerics.surface_blend's weight: 0 at and above blend n0, rising linearly to its cap at beta n0."""
    from solver.surface import SURFACE_BLEND_MAX, surface_blend_weight
    ratio = np.array([1.2, 0.95, 0.9, 0.85, 0.8, 0.7])
    s = surface_blend_weight(np, ratio * 10.0, 10.0, 0.8, 0.9)
    np.testing.assert_allclose(s, [0.0, 0.0, 0.0, 0.5, SURFACE_BLEND_MAX, SURFACE_BLEND_MAX], atol=1e-12)
    assert np.all(np.diff(surface_blend_weight(np, np.linspace(0.7, 1.0, 31), 1.0, 0.8, 0.95)) <= 0)


def test_error_compensating_source_against_its_definition():
    """The 'ecs' PPE source: (1 + |eps|) rho/dt div - (gamma + |dt div|) rho/dt^2 eps (b = -rhs); with no density
    error it is the divergence source, with no divergence the mixed source's density term."""
    from solver import ppe

    rng = np.random.default_rng(7)
    div, n0, rho, dt, gamma = rng.normal(0, 3.0, 200), 30.0, 1000.0, 5e-4, 0.01
    n = n0 * (1 + rng.normal(0, 0.02, 200))
    eps = (n - n0) / n0
    ecs = ppe.PPE_SOURCES["ecs"]
    want = -((1 + np.abs(eps)) * rho / dt * div - (gamma + np.abs(dt * div)) * rho / dt ** 2 * eps)
    np.testing.assert_allclose(ecs(div, n, n0, rho, dt, gamma), want, rtol=1e-13)
    np.testing.assert_allclose(ecs(div, np.full(200, n0), n0, rho, dt, gamma),
                               ppe.PPE_SOURCES["divergence"](div, n, n0, rho, dt, gamma), rtol=1e-13)
    zero = np.zeros(200)
    np.testing.assert_allclose(ecs(zero, n, n0, rho, dt, gamma), ppe.PPE_SOURCES["mixed"](zero, n, n0, rho, dt, gamma),
                               rtol=1e-13)


def _sliding_block(offset, l0=0.01):
    """A 2D liquid lattice on a flat wall of particles (one wall row, three dummy rows), shifted ``offset`` along it."""
    from solver.backend_numpy import NumpyBackend
    from solver.protocol import StaticSetup
    nx = 30
    fx, fy = np.meshgrid(np.arange(-nx, nx) * l0 + offset, np.arange(0, 8) * l0, indexing="ij")
    bx, by = np.meshgrid(np.arange(-nx - 4, nx + 4) * l0, -np.arange(1, 5) * l0, indexing="ij")
    fluid = np.stack([fx.ravel(), fy.ravel()], axis=1)
    bound = np.stack([bx.ravel(), by.ravel()], axis=1)
    wall, dummy = bound[bound[:, 1] > -1.5 * l0], bound[bound[:, 1] < -1.5 * l0]
    names = ("number_density", "gradient", "laplacian")
    radii = {k: 2.1 * l0 for k in names}
    n0, lam = {}, {}
    for k in names:
        n0[k], lam[k], _ = ops.lattice_constants("tian_wan", radii[k], l0, 2)
    normals = np.tile([0.0, -1.0], (len(wall), 1))
    be = NumpyBackend()
    be.setup(StaticSetup(np.concatenate([fluid, wall, dummy]), len(fluid), len(wall), len(dummy), 2, "tian_wan",
                         radii, n0, lam, 0.2 * l0, "float64", None, normals))
    inner = np.abs(fluid[:, 0]) < 20 * l0       # away from the block's ends
    return be, fluid, inner


def test_a_liquid_sliding_past_the_wall_has_no_divergence():
    """A lattice of liquid sliding at U along a flat wall of particles: the continuum divergence is zero.

    With the wall at rest in the divergence ('full') the rows next to the wall compress and expand as they
    pass its particles (|div| ~ 0.26 s^-1 at U = 0.17 m/s, l0 = 0.01: the pressure noise at U / l0);
    'normal' sees no relative velocity along the wall and gives zero at every offset.  A liquid moving onto
    the wall still has its divergence.
    """
    walls = "normal"
    u = 0.17
    worst_full = 0.0
    for offset in np.linspace(0.0, 0.01, 9)[1:-1]:
        be, fluid, inner = _sliding_block(offset)
        nb = be.neighbours(fluid)
        vel = np.tile([u, 0.0], (len(fluid), 1))
        div = be.divergence(nb, vel, walls)
        np.testing.assert_allclose(div[:be.nf][inner], 0.0, atol=1e-12)
        worst_full = max(worst_full, np.abs(be.divergence(nb, vel, "full")[:be.nf][inner]).max())
        # towards the wall: the rows next to it see the liquid's approach (compression, div < 0)
        onto = np.tile([0.0, -u], (len(fluid), 1))
        first_row = inner & (fluid[:, 1] < 0.5 * 0.01)
        assert np.all(be.divergence(nb, onto, walls)[:be.nf][first_row] < -1.0)
    assert worst_full > 0.1, "the wall at rest does give the sliding liquid a divergence"


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_zero_vectors_and_coincident_pairs_stay_finite(dtype):
    """A splash droplet with no neighbours has F = 0, and two particles may coincide (r = 0): the surface
    value, the normals and the pair operators are then 0, not NaN, in float32 too (a literal 1e-300 floor is
    0 in float32; it made the CuPy float32 PPE NaN in the 2D sloshing state)."""
    f = np.array([[0.0, 0.0], [3e-3, 4e-3]], dtype)     # the second: outward normal (0.6, 0.8)
    body = np.array([0.0, -9.81], dtype)
    p_s = SURFACE_PRESSURES["half_cell"](np, f, body, 1000.0, 0.01)
    assert np.all(np.isfinite(p_s)) and p_s[0] == 0.0
    assert p_s[1] == pytest.approx(1000.0 * 9.81 * 0.8 * 0.005, rel=1e-5)
    # a coincident pair (0, 1) and a regular one (0, 2)
    i, j = np.array([0, 0]), np.array([1, 2])
    rij = np.array([[0.0, 0.0], [0.006, 0.008]], dtype)
    r = np.sqrt(np.sum(rij * rij, axis=1))
    w = np.array([1.0, 0.5], dtype)
    assert np.all(np.isfinite(ops.f_vector(np, i, j, rij, r, w, 10.0, 2, 3)))
    assert np.all(np.isfinite(ops.gradient_of_one(np, i, j, rij, r, w, 10.0, 2, 3)))
    assert np.all(np.isfinite(ops.velocity_divergence(np, i, j, rij, r, w, rij, 10.0, 2)))
    assert np.all(np.isfinite(ops.pressure_gradient_pair(np, rij, r, w, np.ones(2, dtype), 10.0, 2)))
    dr = ops.shifting_displacement(np, np.zeros((1, 2), dtype), np.zeros((1, 2), dtype), np.zeros(1, dtype),
                                   0.1, 0.01, 0.002)
    assert np.all(np.isfinite(dr))


@pytest.mark.parametrize("dim", [2, 3])
def test_relaxed_density_ratio_table_is_what_the_relaxation_computes(dim):
    """The table of the defaults' relaxed n / n0 holds what relaxed_density_ratio computes (a periodic box,
    shifting from a jittered lattice); the relaxed 3D arrangement's kernel sum lies below the cubic lattice's,
    and neither arrangement is the other (the relaxation moves n by more than 0.1 %)."""
    from solver.config import NumericsConfig
    defaults = NumericsConfig()
    assert ops.RELAXATION_SHIFTING == (defaults.shifting_coefficient, defaults.shifting_max), "the defaults' shifting"
    assert (defaults.kernel, defaults.re_number_density) == ("tian_wan", 2.1)
    key = ("tian_wan", 2.1, dim)
    computed = ops.relaxed_density_ratio(*key, use_table=False)
    assert ops.RELAXED_DENSITY_RATIO[key] == pytest.approx(computed, abs=5e-5)
    assert ops.relaxed_density_ratio(*key) == ops.RELAXED_DENSITY_RATIO[key]
    assert abs(computed - 1.0) > 1e-3
    if dim == 3:
        assert 0.98 < computed < 0.99


@pytest.mark.parametrize("dim", [2, 3])
def test_relaxed_wendland_ratio_table_is_what_the_relaxation_computes(dim):
    """The table of the relaxed arrangement's Wendland sum over the lattice's holds what relaxed_wendland_ratio
    computes (relaxed_density_ratio's box and shifting), and the relaxation moves it less than it moves eq. 3's sum:
    the smooth estimate is the less sensitive to the arrangement."""
    key = ("tian_wan", 2.1, 2.1, dim)
    computed = ops.relaxed_wendland_ratio(*key, use_table=False)
    assert ops.RELAXED_WENDLAND_RATIO[key] == pytest.approx(computed, abs=5e-5)
    assert ops.relaxed_wendland_ratio(*key) == ops.RELAXED_WENDLAND_RATIO[key]
    eq3 = ops.relaxed_density_ratio("tian_wan", 2.1, dim)
    assert abs(computed - 1.0) < 0.5 * abs(eq3 - 1.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_is_linear_in_the_repulsion_weight(dim):
    """numerics.surface_repulsion builds the surface rows' gradient at eps_s = s eps from the operator at eps and
    at 0, G(eps_s) = G(0) + s (G(eps) - G(0)): that needs the operator to be linear in eps on any particles and
    pressures (disordered, seeded), which it is by its definition, P_j - P_i + eps (P_i - P^_i)."""
    rng = np.random.default_rng(SEED + 40 + dim)
    sim, be, pos, _, p_fw, p_dummy = _disordered_scene(dim, rng)
    nb = be.pairs(be.neighbour_list(pos), pos)
    g = {e: be.pressure_gradient(nb, p_fw, p_dummy, "corrected_min_pressure", e)[0] for e in (0.0, 0.5, 0.2)}
    _close(g[0.0] + 0.4 * (g[0.5] - g[0.0]), g[0.2])
    assert np.abs(g[0.5] - g[0.0]).max() > 1e-3 * np.abs(g[0.0]).max(), "the repulsion is not zero here"


@pytest.mark.parametrize("dim", [2, 3])
def test_wall_normal_repulsion_keeps_the_boundary_pairs_repulsion_along_the_normal(dim):
    """numerics.wall_repulsion = 'normal' against its definition on disordered particles (seeded) and random
    pressures: the model's gradient less C_i (D/n0) sum_b eps (P_i - P^_i) (e_ib - (e_ib . n_b) n_b), the tangential
    part of every fluid-boundary pair's repulsion, with e_ib = r_ib W / |r_ib|^2, P^_i and the pairs from a fresh
    k-d tree search, n_b the boundary particles' normals (a dummy: its nearest wall particle's).  The wall's own
    difference terms and every fluid pair stay; the wall force sum is unchanged; the two differ here."""
    from solver.kernels import KERNELS
    rng = np.random.default_rng(SEED + 50 + dim)
    sim, be, pos, _, p_fw, p_dummy = _disordered_scene(dim, rng)
    nb = be.pairs(be.neighbour_list(pos), pos)
    eps = 0.5
    g_full, wall_full = be.pressure_gradient(nb, p_fw, p_dummy, "corrected_min_pressure", eps, "full")
    g_normal, wall_normal = be.pressure_gradient(nb, p_fw, p_dummy, "corrected_min_pressure", eps, "normal")
    i, j, rij, r, bi, bj, rib, rb = _reference_pairs(be, pos)
    re, n0, nf = sim.radii["gradient"], sim.n0["gradient"], sim.nf
    w, wb = KERNELS[sim.cfg.numerics.kernel](r, re), KERNELS[sim.cfg.numerics.kernel](rb, re)
    p_b = np.concatenate([p_fw[nf:], p_dummy])
    p_min = ops.neighbourhood_min(np, p_fw[:nf], i, j, w > 0, p_fw[j], p_fw[i], bi, wb > 0, p_b[bj])
    walls = sim.particles.positions[nf:nf + sim.nw]
    n_wall = sim.scene.outward_normal(walls, 1e-3 * sim.l0)
    normals = np.concatenate([n_wall, n_wall[sim.dummy_nearest]])[bj]
    e = rib * (wb / rb ** 2)[:, None]
    tangential = e - np.sum(e * normals, axis=1)[:, None] * normals
    removed = np.zeros((nf, dim))
    np.add.at(removed, bi, (eps * (p_fw[bi] - p_min[bi]))[:, None] * tangential)
    expected = g_full - (dim / n0) * np.einsum("nkl,nl->nk", be.correction_matrix(nb), removed)
    _close(g_normal, expected)
    np.testing.assert_array_equal(wall_normal, wall_full)
    assert np.abs(g_normal - g_full).max() > 1e-3 * np.abs(g_full).max(), "the tangential repulsion is not zero here"
    with pytest.raises(ConfigError, match="wall_repulsion"):
        config_from_dict({"numerics": {"wall_repulsion": "normal", "gradient_model": "corrected"}})


def test_surface_repulsion_acts_on_the_surface_rows_only():
    """With numerics.surface_repulsion = 0, a step of a disordered 2D case (jittered start) moves the interior
    particles exactly as the defaults do and the free-surface particles exactly as eps = 0 does (the
    definition: eps_s = 0 on the step's own surface set).  At 1 the option changes nothing."""
    def fresh(**numerics):
        cfg = config_from_dict({"tank": {"shape": "box", "length": 0.16, "height": 0.12, "fill": 0.6},
                                "excitation": {"amplitude": 0.01, "frequency": 2.0},
                                "numerics": {"dimension": 2, "spacing": 0.01, "dt": 1e-3, "t_end": 0.05,
                                             "settle_time": 0.0, **numerics}})
        return Simulation(cfg, make_backend("numpy"))
    a, b, c = fresh(), fresh(surface_repulsion=0.0), fresh(surface_repulsion=1.0)
    no_repulsion = fresh(gradient_repulsion=0.0)
    for sim in (a, b, c, no_repulsion):
        sim.step()
    surf = np.asarray(b.last["surface_fluid"])
    assert surf.any() and (~surf).any()
    np.testing.assert_array_equal(a.vel[~surf], b.vel[~surf])
    np.testing.assert_array_equal(no_repulsion.vel[surf], b.vel[surf])
    assert np.abs(a.vel[surf] - b.vel[surf]).max() > 1e-6, "the surface rows feel no change"
    np.testing.assert_array_equal(a.vel, c.vel)


@pytest.mark.parametrize("dim", [2, 3])
def test_wendland_density_term_reads_the_smooth_estimate(dim):
    """numerics.density_term_estimate = 'wendland': in a step of a jittered box the PPE source receives, in the
    fluid rows, n_ref rho_W / rho_W,ref from the step's own pairs, and eq. 6's n* in the wall rows; rho_W,ref is the
    lattice's sum in 2D and the relaxed arrangement's in 3D (as n_ref); 'number_density' passes n* itself; with
    density_term_estimate_limit the fluid rows n* < limit n_ref keep n*; 'calibrated_number_density' passes n* over
    one ratio, the full-support rows' mean n* over their mean n_ref rho_W / rho_W,ref.  A support
    past the largest radius and an unknown estimate are user mistakes, said in one line."""
    from solver import ppe
    def fresh(**numerics):
        cfg = config_from_dict({"tank": {"shape": "box", "length": 0.12, "width": 0.12, "height": 0.1, "fill": 0.6},
                                "excitation": {"amplitude": 0.0},
                                "numerics": {"dimension": dim, "spacing": 0.015 if dim == 3 else 0.01, "dt": 1e-3,
                                             "t_end": 0.01, "settle_time": 0.0, **numerics}})
        return Simulation(cfg, make_backend("numpy"))
    seen = {}
    for estimate, limit in (("number_density", 0.0), ("wendland", 0.0), ("wendland", 0.97),
                            ("calibrated_number_density", 0.0)):
        sim = fresh(density_term_estimate=estimate, density_term_estimate_limit=limit)
        be = sim.backend
        number_density, wendland, source = be.number_density, be.wendland_density, sim.source
        def number_density_seen(nb, number_density=number_density):
            return seen.setdefault("n", number_density(nb))

        def wendland_seen(nb, h, wendland=wendland):
            return seen.setdefault("rho", (h, wendland(nb, h)))[1]

        def source_seen(div, n_source, *rest, source=source):
            seen.setdefault("n_source", n_source)
            return source(div, n_source, *rest)
        be.number_density, be.wendland_density, sim.source = number_density_seen, wendland_seen, source_seen
        seen.clear()
        sim.step()
        nf = sim.nf
        if estimate == "number_density":
            assert "rho" not in seen
            np.testing.assert_array_equal(seen["n_source"], seen["n"])
            continue
        h, rho = seen["rho"]
        assert h == pytest.approx(2.1 * sim.l0)
        lattice = ops.wendland_lattice_sum(2.1, dim)
        ref = lattice if dim == 2 else lattice * ops.RELAXED_WENDLAND_RATIO[("tian_wan", 2.1, 2.1, 3)]
        assert sim.wendland_reference == pytest.approx(ref, rel=1e-12)
        smooth = sim.n_reference_fluid * rho / ref
        if estimate == "calibrated_number_density":      # n* over the full-support rows' mean n* / mean smooth
            full = seen["n"][:nf] >= ppe.CALIBRATION_ROWS * sim.n_reference_fluid
            ratio = seen["n"][:nf][full].sum() / smooth[full].sum()
            assert full.any() and abs(ratio - 1.0) > 1e-4
            np.testing.assert_allclose(seen["n_source"][:nf], seen["n"][:nf] / ratio, rtol=1e-13)
            np.testing.assert_array_equal(seen["n_source"][nf:], seen["n"][nf:])
            continue
        near = seen["n"][:nf] < limit * sim.n_reference_fluid      # numerics.density_term_estimate_limit's rows
        assert near.any() == (limit > 0) and (~near).any()
        np.testing.assert_allclose(seen["n_source"][:nf][~near], smooth[~near], rtol=1e-13)
        np.testing.assert_array_equal(seen["n_source"][:nf][near], seen["n"][:nf][near])
        np.testing.assert_array_equal(seen["n_source"][nf:], seen["n"][nf:])
        assert np.abs(seen["n_source"][:nf] - seen["n"][:nf]).max() > 1e-3 * sim.n_reference_fluid
    with pytest.raises(ConfigError, match="numerics.re_density_term: 3.1 l0 reaches past the largest"):
        config_from_dict({"numerics": {"density_term_estimate": "wendland", "re_density_term": 3.1}})
    with pytest.raises(ConfigError, match="numerics.density_term_estimate_limit: applies to a density_term_estimate"):
        config_from_dict({"numerics": {"density_term_estimate_limit": 0.97}})
    with pytest.raises(ConfigError, match="numerics.density_term_estimate: unknown model 'smooth'"):
        config_from_dict({"numerics": {"density_term_estimate": "smooth"}})
    assert set(ppe.DENSITY_ESTIMATES) == {"number_density", "wendland", "calibrated_number_density"}


def test_near_surface_filter_needs_the_filter():
    """numerics.velocity_filter_scope other than 'all' with the filter off is a user mistake, said in one line."""
    from solver import ConfigError
    with pytest.raises(ConfigError, match="numerics.velocity_filter_scope: 'near_surface' needs numerics.velocity_filter"):
        config_from_dict({"numerics": {"dimension": 2, "velocity_filter_scope": "near_surface"}})
    with pytest.raises(ConfigError, match="numerics.velocity_filter_scope"):
        config_from_dict({"numerics": {"dimension": 2, "velocity_filter": 0.05, "velocity_filter_scope": "surface"}})
    config_from_dict({"numerics": {"dimension": 2, "velocity_filter": 0.05, "velocity_filter_scope": "near_surface"}})


def test_surface_repulsion_needs_the_repulsive_gradient():
    from solver import ConfigError
    with pytest.raises(ConfigError, match="numerics.surface_repulsion: applies to gradient_model"):
        config_from_dict({"numerics": {"dimension": 2, "gradient_model": "corrected", "surface_repulsion": 0.0}})
    with pytest.raises(ConfigError, match="numerics.surface_repulsion: must lie in"):
        config_from_dict({"numerics": {"dimension": 2, "surface_repulsion": 1.5}})
