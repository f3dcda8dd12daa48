"""The CuPy backend against the NumPy reference (needs a CUDA GPU and CuPy; skipped without them).

Fresh random inputs each run: jittered-lattice fluid, wall and dummy sets in 2D and 3D, outputs
poisoned with NaN before every launch (``backend.poison``) and checked fully written.
"""

from __future__ import annotations

import numpy as np
import pytest

from solver.protocol import StaticSetup
from solver.backend_numpy import NumpyBackend
from solver.operators import jacobi_pcg, lattice_constants
from solver.gradients import GRADIENT_MODELS
from solver.kernels import KERNELS

cp = pytest.importorskip("cupy")
try:
    _ok = bool(cp.cuda.is_available())
except Exception:  # a broken CUDA install
    _ok = False
if not _ok:
    pytest.skip("CuPy sees no CUDA device", allow_module_level=True)

from solver.cuda.backend_cupy import CupyBackend, PPEMatrix  # noqa: E402

pytestmark = pytest.mark.gpu
L0 = 0.01
RTOL = 1e-10


def rel_err(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = max(float(np.max(np.abs(b))) if b.size else 0.0, 1e-300)
    return float(np.max(np.abs(a - b))) / scale if a.size else 0.0


def written(a):
    a = cp.asnumpy(a)
    assert np.all(np.isfinite(a)), "output not fully written (NaN poison left)"
    return a


def random_scene(dim, rng, kernel="tian_wan", dtype="float64", n_side=None, radii_l0=(2.1, 2.1, 2.6)):
    """Box lattice: 2 outer dummy layers, 1 wall layer, fluid inside up to a random level (a free surface)."""
    n = n_side or (15 if dim == 3 else 34)
    ax = np.arange(n)
    g = np.stack([a.ravel() for a in np.meshgrid(*([ax] * dim), indexing="ij")], axis=1)
    depth = np.minimum(g, n - 1 - g).min(axis=1)       # 0, 1: dummy; 2: wall; >= 3: inside
    level = rng.uniform(0.55, 0.8) * n
    fluid = g[(depth >= 3) & (g[:, -1] < level)].astype(float)
    fluid = fluid[rng.random(len(fluid)) > 0.03]           # a few holes
    fluid += rng.uniform(-0.2, 0.2, fluid.shape)
    wall = g[depth == 2].astype(float)
    dummy = g[depth < 2].astype(float)
    pos = np.concatenate([fluid, wall, dummy]) * L0
    nf, nw, nd = len(fluid), len(wall), len(dummy)
    names = ("number_density", "gradient", "laplacian")
    radii = {k: r * L0 for k, r in zip(names, radii_l0)}
    n0, lam = {}, {}
    for k in names:
        n0[k], lam[k], _ = lattice_constants(kernel, radii[k], L0, dim)
    normals = rng.normal(size=(nw, dim))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)      # any unit vectors: the operators' test
    boundary_normals = rng.normal(size=(nw + nd, dim))
    boundary_normals /= np.linalg.norm(boundary_normals, axis=1, keepdims=True)
    return StaticSetup(pos, nf, nw, nd, dim, kernel, radii, n0, lam, 0.4 * L0, dtype, None, normals, boundary_normals)


def backends(s):
    ref = NumpyBackend()
    ref.setup(s)
    gpu = CupyBackend()
    gpu.setup(s)
    gpu.poison = True
    return ref, gpu


def compare_operators(ref, gpu, s, pos, rng, nbrs_g=None):
    """Every operator of both backends at ``pos`` (CuPy from the neighbour list ``nbrs_g`` if given)."""
    nf, nw, nd, d = s.n_fluid, s.n_wall, s.n_dummy, s.dimension
    nb_r = ref.neighbours(pos)
    nb_g = gpu.neighbours(cp.asarray(pos)) if nbrs_g is None else gpu.pairs(nbrs_g, cp.asarray(pos))
    vel = rng.normal(0, 0.1, (nf, d))
    vel_g = cp.asarray(vel)
    assert rel_err(written(gpu.number_density(nb_g)), ref.number_density(nb_r)) <= RTOL
    assert rel_err(written(gpu.f_vector_norm(nb_g)), ref.f_vector_norm(nb_r)) <= RTOL
    c_g = cp.asnumpy(gpu.fluid_wall_contact(nb_g))
    assert c_g.dtype == bool and np.array_equal(c_g, ref.fluid_wall_contact(nb_r))
    for nu_f in (0.0, 2e-3):    # numerics.velocity_filter's fluid-pairs-only term
        a_g, w_g = gpu.viscous_acceleration(nb_g, vel_g, 1e-3, nu_f)
        a_r, w_r = ref.viscous_acceleration(nb_r, vel, 1e-3, nu_f)
        assert rel_err(written(a_g), a_r) <= RTOL and rel_err(written(w_g), w_r) <= RTOL, nu_f
    near = rng.random(nf) < 0.3    # numerics.velocity_filter_scope = 'near_surface'
    a_g, w_g = gpu.viscous_acceleration(nb_g, vel_g, 1e-3, 2e-3, cp.asarray(near))
    a_r, w_r = ref.viscous_acceleration(nb_r, vel, 1e-3, 2e-3, near)
    assert rel_err(written(a_g), a_r) <= RTOL and rel_err(written(w_g), w_r) <= RTOL, "near-surface filter"
    for walls in ("full", "normal"):
        assert rel_err(written(gpu.divergence(nb_g, vel_g, walls)), ref.divergence(nb_r, vel, walls)) <= RTOL, walls
    p_fw = rng.uniform(0, 1000, nf + nw)
    p_d = rng.uniform(0, 1000, nd)
    for model in GRADIENT_MODELS:
        g_g, gw_g = gpu.pressure_gradient(nb_g, cp.asarray(p_fw), cp.asarray(p_d), model)
        g_r, gw_r = ref.pressure_gradient(nb_r, p_fw, p_d, model)
        assert rel_err(written(g_g), g_r) <= RTOL and rel_err(written(gw_g), gw_r) <= RTOL, model
    for dist in (0.5 * L0, 0.9 * L0):
        dv_g, iw_g = gpu.collision(nb_g, vel_g, dist, 0.2)
        dv_r, iw_r = ref.collision(nb_r, vel, dist, 0.2)
        assert rel_err(written(dv_g), dv_r) <= RTOL
        assert float(np.max(np.abs(written(iw_g) - iw_r))) <= RTOL * max(1.0, float(np.max(np.abs(dv_r))))
    return nb_r, nb_g


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_operators_match_numpy(dim, kernel):
    rng = np.random.default_rng(20262 + dim)
    s = random_scene(dim, rng, kernel)
    ref, gpu = backends(s)
    pos = s.positions[:s.n_fluid].copy()
    nbrs = gpu.neighbour_list(cp.asarray(pos))
    compare_operators(ref, gpu, s, pos, rng, nbrs)
    builds = gpu.n_builds
    # inside the skin: the candidate lists are kept
    pos2 = pos + rng.uniform(-0.1, 0.1, pos.shape) * L0
    nbrs2 = nbrs.update(cp.asarray(pos2))
    assert nbrs2 is nbrs and gpu.n_builds == builds
    compare_operators(ref, gpu, s, pos2, rng, nbrs2)
    # past half the skin: rebuilt
    pos3 = pos2 + rng.uniform(-0.35, 0.35, pos.shape) * L0
    nbrs3 = nbrs2.update(cp.asarray(pos3))
    assert nbrs3 is not nbrs2 and gpu.n_builds == builds + 1
    compare_operators(ref, gpu, s, pos3, rng, nbrs3)
    # a list built again at saved reference positions (a resumed run)
    compare_operators(ref, gpu, s, pos3, rng, gpu.neighbour_list(nbrs3.reference))


@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_gradient_and_shifting_match_numpy(dim):
    """Every gradient model, the corrective matrix, the shifting vectors, the Dirichlet coupling, the walls' moment,
    the Laplacian's moments and the density term's Wendland sum."""
    rng = np.random.default_rng(20261 + dim)
    s = random_scene(dim, rng)
    ref, gpu = backends(s)
    nf, nw, nd = s.n_fluid, s.n_wall, s.n_dummy
    pos = s.positions[:nf].copy()
    # an isolated pair above the tank (outside every other particle's reach, inside the cell grid): a
    # rank-1 moment matrix, so C_i falls back to the identity there
    top = s.positions[:, -1].max() + 4.0 * L0
    centre = s.positions.mean(axis=0)
    pos[0], pos[1] = centre, centre + 0.6 * L0
    pos[0, -1], pos[1, -1] = top, top + 0.7 * L0
    nb_r, nb_g = ref.neighbours(pos), gpu.neighbours(cp.asarray(pos))
    c_r = ref.correction_matrix(nb_r)
    assert np.array_equal(c_r[0], np.eye(dim)) and np.array_equal(c_r[1], np.eye(dim))
    assert not np.allclose(c_r[2:], np.eye(dim))
    c_g = written(gpu.correction_matrix(nb_g))
    assert rel_err(c_g, c_r) <= RTOL
    p_fw = rng.uniform(0, 1000, nf + nw)
    p_d = rng.uniform(0, 1000, nd)
    for model, eps, walls in [(m, e, w) for m in GRADIENT_MODELS for e in (1.0, 0.2) for w in ("full", "normal")]:
        g_g, gw_g = gpu.pressure_gradient(nb_g, cp.asarray(p_fw), cp.asarray(p_d), model, eps, walls)
        g_r, gw_r = ref.pressure_gradient(nb_r, p_fw, p_d, model, eps, walls)
        assert rel_err(written(g_g), g_r) <= RTOL and rel_err(written(gw_g), gw_r) <= RTOL, (model, eps, walls)
        if model == "corrected":   # the pair's (P_j - P_i) terms, through C_i = I
            assert np.all(np.abs(g_r[:2]).sum(axis=1) > 0)
    with pytest.raises(ValueError):
        gpu.pressure_gradient(nb_g, cp.asarray(p_fw), cp.asarray(p_d), "nope")
    for grad_r, grad_g in zip(ref.shifting_vectors(nb_r), gpu.shifting_vectors(nb_g)):
        assert rel_err(written(grad_g), grad_r) <= RTOL
    # Dirichlet coupling of fixed surface values into kept rows, and the walls' moment vector
    keep = rng.random(nf + nw) < 0.8
    p_s = rng.uniform(0, 100, nf)
    cpl_g = gpu.dirichlet_coupling(nb_g, cp.asarray(keep), cp.asarray(p_s))
    cpl_r = ref.dirichlet_coupling(nb_r, keep, p_s)
    assert rel_err(written(cpl_g), cpl_r) <= RTOL and np.abs(cpl_r).max() > 0
    assert rel_err(written(gpu.wall_moment(nb_g)), ref.wall_moment(nb_r)) <= RTOL
    m_r = ref.laplacian_first_moment(nb_r)
    assert rel_err(written(gpu.laplacian_first_moment(nb_g)), m_r) <= RTOL and np.abs(m_r).max() > 0
    s_r = ref.laplacian_second_moment(nb_r)
    assert rel_err(written(gpu.laplacian_second_moment(nb_g)), s_r) <= RTOL and s_r.min() > 0
    h = 0.9 * ref.r_max
    rho_r = ref.wendland_density(nb_r, h)
    assert rel_err(written(gpu.wendland_density(nb_g, h)), rho_r) <= RTOL and rho_r.min() >= 1.0
    assert gpu.laplacian_coefficient() == ref.laplacian_coefficient()


def ppe_pair(dim, rng):
    s = random_scene(dim, rng)
    ref, gpu = backends(s)
    pos = s.positions[:s.n_fluid]
    nb_r, nb_g = ref.neighbours(pos), gpu.neighbours(cp.asarray(pos))
    keep = rng.random(s.n_fluid + s.n_wall) < 0.85
    a_r, d_r = ref.ppe_matrix(nb_r, keep)
    a_g, d_g = gpu.ppe_matrix(nb_g, cp.asarray(keep))
    return s, ref, gpu, keep, a_r, d_r, a_g, d_g


@pytest.mark.parametrize("dim", [2, 3])
def test_ppe_matrix_matches_numpy(dim):
    rng = np.random.default_rng(20263 + dim)
    s, ref, gpu, keep, a_r, d_r, a_g, d_g = ppe_pair(dim, rng)
    assert isinstance(a_g, PPEMatrix)
    assert rel_err(written(d_g), d_r) <= RTOL
    m = a_g.to_scipy()
    assert np.all(np.isfinite(m.data)) and m.indices.min() >= 0 and m.indices.max() < m.shape[0]
    diff = abs(m - a_r).max()
    assert diff <= RTOL * abs(a_r).max()
    assert abs(m - m.T).max() <= 1e-14 * abs(a_r).max()
    for _ in range(3):
        v = rng.normal(size=m.shape[0])
        assert rel_err(m @ v, a_r @ v) <= RTOL
    c = a_g.to_cupyx()
    v = rng.normal(size=m.shape[0])
    assert rel_err(cp.asnumpy(c @ cp.asarray(v)), a_r @ v) <= RTOL
    # the artificial sound speed's diagonal term on the kept fluid rows
    nb_r, nb_g = ref.neighbours(s.positions[:s.n_fluid]), gpu.neighbours(cp.asarray(s.positions[:s.n_fluid]))
    ak_r, dk_r = ref.ppe_matrix(nb_r, keep, 3.7e4)
    ak_g, dk_g = gpu.ppe_matrix(nb_g, cp.asarray(keep), 3.7e4)
    assert rel_err(written(dk_g), dk_r) <= RTOL and np.abs(dk_r - d_r).max() > 0
    assert abs(ak_g.to_scipy() - ak_r).max() <= RTOL * abs(ak_r).max()
    # one diagonal term per fluid row (numerics.surface_blend's penalty beside the sound speed's)
    k_rows = 3.7e4 + rng.uniform(0, 1e5, s.n_fluid)
    av_r, dv_r = ref.ppe_matrix(nb_r, keep, k_rows)
    av_g, dv_g = gpu.ppe_matrix(nb_g, cp.asarray(keep), cp.asarray(k_rows))
    assert rel_err(written(dv_g), dv_r) <= RTOL and np.abs(dv_r - dk_r).max() > 0
    assert abs(av_g.to_scipy() - av_r).max() <= RTOL * abs(av_r).max()


@pytest.mark.parametrize("path", ["fast", "fast_direct", "fast_strided", "cupyx"])
@pytest.mark.parametrize("dim", [2, 3])
def test_pcg_paths_match_scipy(path, dim, monkeypatch):
    """fast: the iterations replayed as CUDA graphs on as many blocks as rows take; fast_direct: each kernel
    launched; fast_strided: three blocks, each looping over many rows.  (The default, four blocks per
    multiprocessor, is the path of every other test here.)"""
    import scipy.sparse.linalg as spla

    rng = np.random.default_rng(20264 + dim)
    s, ref, gpu, keep, a_r, d_r, a_g, d_g = ppe_pair(dim, rng)
    monkeypatch.setenv("SWEEPMPS_CG", path.split("_")[0])
    monkeypatch.setenv("SWEEPMPS_CG_GRAPH", "0" if path == "fast_direct" else "1")
    monkeypatch.setenv("SWEEPMPS_CG_BLOCKS", "3" if path == "fast_strided" else "0")
    g2 = CupyBackend()
    assert g2.cg_blocks == (3 if path == "fast_strided" else 0)
    monkeypatch.delenv("SWEEPMPS_CG_BLOCKS")
    sm = cp.cuda.runtime.getDeviceProperties(0)["multiProcessorCount"]
    assert CupyBackend().cg_blocks == 4 * sm       # the default
    assert g2.cg_path == path.split("_")[0]
    assert g2.cg_graph == (path != "fast_direct")
    g2.setup(s)
    b = rng.normal(size=a_r.shape[0]) * keep
    x0 = rng.normal(size=a_r.shape[0]) * keep
    exact = spla.spsolve(a_r.tocsc(), b)
    tol = 1e-10
    x, it, res = g2.pcg(a_g, cp.asarray(b), cp.asarray(x0), d_g, tol, 5000)
    assert isinstance(it, int) and isinstance(res, float)
    assert res <= (tol if path == "fast" else 10 * tol) and it > 0
    assert rel_err(written(x), exact) <= 1e-6
    x_r, it_r, res_r = jacobi_pcg(np, lambda v: a_r @ v, b, x0, d_r, tol, 5000)
    assert abs(it - it_r) <= (1 if path == "fast" else 2)
    # the residual is checked only every few iterations: small maxiter and cold chunks are honoured
    x, it, res = g2.pcg(a_g, cp.asarray(b), cp.asarray(x0), d_g, tol, 7)
    assert it == 7 and res > tol
    # zero right-hand side
    x, it, res = g2.pcg(a_g, cp.zeros(a_r.shape[0]), cp.asarray(x0), d_g, tol, 100)
    assert it == 0 and res == 0.0 and float(cp.abs(x).max()) == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_cg_graph_replays_the_direct_launches(dim):
    """The captured graphs run the same kernels in the same order: the same solution and count as launching
    each kernel, whether the solve stops inside a graph or at maxiter.  (Not to the bit: the dot products'
    per-block atomics add in no fixed order, so two direct solves differ in the last bits too.)"""
    rng = np.random.default_rng(777 + dim)
    s, ref, gpu, keep, a_r, d_r, a_g, d_g = ppe_pair(dim, rng)
    b = cp.asarray(rng.normal(size=a_r.shape[0]) * keep)
    x0 = cp.asarray(rng.normal(size=a_r.shape[0]) * keep)
    out = {}
    for graph in (True, False):
        g2 = CupyBackend(cg_graph=graph)
        g2.setup(s)
        out[graph] = [g2.pcg(a_g, b, x0, d_g, tol, maxiter) for tol, maxiter in ((1e-10, 5000), (1e-10, 13))]
        assert g2.cg_graph == graph            # capture worked (it falls back to direct launches otherwise)
    for (xg, itg, resg), (xd, itd, resd) in zip(out[True], out[False]):
        assert abs(itg - itd) <= 1
        assert rel_err(written(xg), written(xd)) <= 1e-9
    assert out[True][1][1] == out[False][1][1] == 13
    assert out[True][0][2] <= 1e-10


def test_constructor_cg_option():
    assert CupyBackend(cg="cupyx").cg_path == "cupyx"
    with pytest.raises(ValueError):
        CupyBackend(cg="nope")
    b = CupyBackend()
    assert b.name == "cupy" and "#0" in b.device_name and b.check_every >= 1


def _series(dim, spacing, backend, steps=200, precision="float64", **numerics):
    from solver.config import config_from_dict
    from solver.simulation import Simulation
    from solver.driver import run

    dt = 5e-4
    cfg = config_from_dict({"numerics": {"dimension": dim, "spacing": spacing, "dt": dt, "t_end": steps * dt,
                                         "precision": precision, **numerics},
                            "excitation": {"amplitude": 0.03, "frequency": 1.2},
                            "output": {"interval": 10 * dt}})
    sim = Simulation(cfg, backend)
    return run(sim).arrays()


# The surface blend's case over 100 steps, not 200: on an H100 (2026-12-21) its force agrees with NumPy's to
# 2e-15 for 150 steps, then a rounding-sized difference grows tenfold or more every 10 steps (2e-12 at step
# 160, 3e-5 at 190): the two runs part as any two particle runs do, and with the blend this case parts
# sooner (the blend on the lattice coefficient: 2e-10 at step 200).  Since 2026-12-21 (fifth session) the blend
# towards P^n is the default: the 2D defaults' case runs 100 steps, and the case without the blend 200.
@pytest.mark.parametrize("dim,spacing,numerics,steps", [(2, 0.02, {}, 100), (3, 0.03, {}, 200),
                                                        (2, 0.02, {"surface_blend": 0.0}, 200),
                                                        (2, 0.02, {"sound_speed": 60.0, "surface_blend": 0.0}, 200),
                                                        (2, 0.02, {"surface_blend_target": "surface"}, 100),
                                                        (2, 0.02, {"surface_repulsion": 0.0}, 100),
                                                        (2, 0.02, {"velocity_filter": 0.05}, 100),
                                                        (2, 0.02, {"velocity_filter": 0.05,
                                                                   "velocity_filter_scope": "near_surface"}, 100),
                                                        (2, 0.02, {"zero_pressure_fill": 3.0}, 100),
                                                        (2, 0.02, {"zero_pressure_fill": 3.0,
                                                                   "zero_pressure_fill_limit": 0.97}, 100),
                                                        (2, 0.02, {"divergence_wall_velocity": "body"}, 100),
                                                        (2, 0.02, {"divergence_positions": "current"}, 100),
                                                        (2, 0.02, {"divergence_positions": "midpoint"}, 100),
                                                        (2, 0.02, {"operator_positions": "current"}, 100),
                                                        (2, 0.02, {"operator_positions": "midpoint"}, 100),
                                                        (2, 0.02, {"density_term_limit": 0.97}, 100),
                                                        (2, 0.02, {"density_term_limit": 0.97,
                                                                   "hydrostatic_laplacian_limit": 0.97}, 100),
                                                        (3, 0.03, {"density_term_limit": 0.97,
                                                                   "hydrostatic_laplacian_limit": 0.97}, 100),
                                                        (2, 0.02, {"operator_positions": "current",
                                                                   "position_update": "mean_velocity"}, 100),
                                                        (3, 0.03, {"operator_positions": "current",
                                                                   "position_update": "mean_velocity"}, 100),
                                                        (2, 0.02, {"density_term_estimate": "wendland"}, 100),
                                                        (3, 0.03, {"density_term_estimate": "wendland"}, 100),
                                                        (2, 0.02, {"density_term_estimate": "calibrated_number_density"},
                                                         100),
                                                        (2, 0.02, {"wall_repulsion": "normal"}, 100),
                                                        (3, 0.03, {"wall_repulsion": "normal"}, 100),
                                                        (2, 0.02, {"laplacian_normalisation": "lattice",
                                                                   "surface_blend": 0.0}, 200)])
def test_whole_case_matches_numpy(dim, spacing, numerics, steps):
    from solver.backend import make_backend

    a = _series(dim, spacing, NumpyBackend(), steps=steps, **numerics)
    b = _series(dim, spacing, make_backend("cupy"), steps=steps, **numerics)
    assert len(a["time"]) == len(b["time"])
    for key in ("force", "force_momentum"):
        assert rel_err(b[key], a[key]) <= 1e-6, key
    assert np.allclose(b["cg_iterations"], a["cg_iterations"], rtol=0.05, atol=2)


def test_corrected_gradient_with_shifting_matches_numpy():
    """A short 2D run with the corrected gradient (eps = 0) and Fickian shifting: positions agree after 50 steps."""
    from solver.backend import make_backend
    from solver.config import config_from_dict
    from solver.simulation import Simulation

    dt, spacing, steps = 5e-4, 0.02, 50
    cfg = config_from_dict({"numerics": {"dimension": 2, "spacing": spacing, "dt": dt, "t_end": steps * dt,
                                         "settle_time": 0.0, "gradient_model": "corrected", "shifting": "fickian"},
                            "excitation": {"amplitude": 0.03, "frequency": 1.2},
                            "output": {"interval": 10 * dt}})
    ref, gpu = Simulation(cfg, NumpyBackend()), Simulation(cfg, make_backend("cupy"))
    for _ in range(steps):
        f_ref, f_gpu = ref.step()["force"], gpu.step()["force"]
    assert float(np.max(np.abs(ref.pos - gpu.backend.to_host(gpu.pos)))) <= 1e-6 * spacing
    assert rel_err(gpu.backend.to_host(f_gpu), f_ref) <= 1e-6


@pytest.mark.parametrize("precision", ["mixed", "float32"])
def test_reduced_precision_close_to_float64(precision):
    """float32 particles (and, for float32, a float32 CG): the 2D case stays close to float64 over 200 steps."""
    from solver.backend import make_backend

    a = _series(2, 0.02, make_backend("cupy"))
    b = _series(2, 0.02, make_backend("cupy"), precision=precision)
    assert np.all(np.isfinite(b["force"]))
    assert rel_err(b["force"], a["force"]) <= 5e-2


def _droplet_steps(backend, precision, steps=3):
    """The 2D cylinder at rest with one fluid particle lifted into the air, alone (F = 0, no neighbours)."""
    from solver.config import config_from_dict
    from solver.simulation import Simulation

    cfg = config_from_dict({"numerics": {"dimension": 2, "spacing": 0.02, "dt": 5e-4, "t_end": 1.0,
                                         "precision": precision},
                            "excitation": {"amplitude": 0.015, "frequency": 1.2}})
    sim = Simulation(cfg, backend)
    sim.settled = True
    pos = sim.backend.to_host(sim.pos).astype(np.float64)
    pos[0] = [pos[:, 0].mean(), pos[:, 1].max() + 0.1]
    sim.pos = sim.backend.asarray(pos)
    for _ in range(steps):
        sim.step()
    return sim


@pytest.mark.parametrize("precision", ["mixed", "float32"])
def test_reduced_precision_with_a_lone_droplet(precision):
    """A splash droplet's zero F-vector: its surface value was 0 / 0 in float32 (a 1e-300 floor), the PPE NaN
    at the first step from the 2D sloshing state (benchmarks/gpu.py, 2026-12-21).  Now the run goes on and
    stays with float64's."""
    from solver.backend import make_backend

    ref = _droplet_steps(NumpyBackend(), "float64")
    gpu = _droplet_steps(make_backend("cupy"), precision)
    pos, p = gpu.backend.to_host(gpu.pos), gpu.backend.to_host(gpu.pressure)
    assert np.all(np.isfinite(pos)) and np.all(np.isfinite(p))
    assert p[0] == 0.0                       # the droplet is a free-surface particle
    assert float(np.max(np.abs(pos - ref.pos))) <= 1e-4 * 0.02
    # float32 positions move n* by ~1e-7, which the density term's rho gamma / dt^2 makes ~1e-3 of the pressure
    # (NumPy's own float32 against its float64: 3.4e-3)
    assert float(np.max(np.abs(p - ref.pressure))) <= 1e-2 * float(np.max(ref.pressure))


def _motion_series(backend, steps=120, **numerics):
    """A 3D box that surges, rolls, pitches and yaws at once (every term of the tank-frame body force)."""
    from solver.config import config_from_dict
    from solver.simulation import Simulation
    from solver.driver import run

    dt = 5e-4
    cfg = config_from_dict({
        "tank": {"shape": "box", "length": 0.3, "width": 0.15, "height": 0.2, "fill": 0.4},
        "excitation": {"amplitude": 0.01, "frequency": 1.5, "axis": "surge", "phase": 0.7,
                       "roll_amplitude": 0.05, "roll_frequency": 1.1, "pitch_amplitude": 0.03,
                       "yaw_amplitude": 0.2, "yaw_frequency": 2.0, "rotation_centre": [0.02, -0.01, 0.05]},
        "numerics": {"dimension": 3, "spacing": 0.015, "dt": dt, "t_end": steps * dt, "settle_time": 0.0, **numerics},
        "output": {"interval": 10 * dt}})
    return run(Simulation(cfg, backend)).arrays()


@pytest.mark.parametrize("numerics", [{}, {"divergence_wall_velocity": "body"}])
def test_rigid_motion_matches_numpy(numerics):
    """Translation plus roll, pitch and yaw about an off-centre point (3D box): the CuPy backend gives
    NumPy's tank-frame force, inertial-frame force, moment and tank angles (also with the walls moving by the
    body force in the divergence, whose per-particle body field a rotating tank has)."""
    from solver.backend import make_backend

    a = _motion_series(NumpyBackend(), **numerics)
    b = _motion_series(make_backend("cupy"), **numerics)
    assert len(a["time"]) == len(b["time"]) > 5
    for key in ("force", "force_inertial", "moment", "tank_angles"):
        assert key in a and key in b, key
        assert np.all(np.isfinite(b[key])), key
        assert rel_err(b[key], a[key]) <= 1e-6, key


def test_api_run_with_snapshots_on_cupy(tmp_path):
    """sweepmps.run on the CuPy backend: a two-case 2D sweep, gathered, with ParaView snapshots written."""
    import sweepmps

    job = {"tank": {"shape": "box", "length": 0.3, "height": 0.2, "fill": 0.4},
           "excitation": {"amplitude": 0.005, "frequency": [1.0, 1.5]},
           "numerics": {"dimension": 2, "spacing": 0.02, "t_end": 0.1},
           "output": {"interval": 0.01, "snapshot_interval": 0.05, "snapshot_inertial": True}}
    ds = sweepmps.run(job, out=tmp_path / "run", backend="cupy")
    assert ds.sizes["frequency"] == 2
    assert all(str(s) == "ok" for s in ds["status"].values), ds["status"].values
    assert all("cupy" in str(b) for b in ds["backend"].values)
    xdmf = sorted((tmp_path / "run" / "snapshots").glob("*.xdmf"))
    assert len(xdmf) == 4 and sum(p.name.endswith("_inertial.xdmf") for p in xdmf) == 2
    assert "<Xdmf" in xdmf[0].read_text()
