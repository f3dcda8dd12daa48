"""The CuPy backend: cell-list neighbour search, gather kernels, CSR PPE and a sync-free PCG on one GPU.

Implements :class:`solver.protocol.Backend`; its operators are tested against NumpyBackend, itself
tested against the pair-list definitions of :mod:`solver.operators`.
The CUDA RawKernels live in the ``*_ker.cu`` files beside this module, sharing ``mps_common.cuh``;
they are compiled once per process and configuration (dimension, kernel, precision) and cached.

Design (docs/performance.md):

* neighbour search: cells of size r_max + skin, particle indices sorted by cell (``cupy.argsort``),
  candidate lists (CSR, both directions) rebuilt only when some fluid particle has moved more
  than half the skin since the last build -- as NumpyBackend; walls and dummies never move, so their
  cell order, the walls' static number density and the wall-wall PPE entries are set up once;
* operators: one thread per particle (row) looping over its candidates, keeping the pairs within
  r_max at the current positions (no pair arrays, no scatter atomics; per-block atomics only for
  the force on the walls);
* PPE: CSR on the GPU (count, scan, fill), rows = fluid + wall unknowns, identity rows for the
  free surface and dry walls;
* CG: ``fast`` (default) -- two fused kernels per iteration, scalars kept on the device, the
  residual read back only every ``cg_check`` iterations (finished iterations are device-side no-ops,
  so x and the iteration count are those of NumPy's loop), the iteration number on the device,
  ``cg_check`` iterations captured once per solve as a CUDA graph that is replayed (one launch from Python
  per ``cg_check`` iterations: in 2D launching each kernel from Python took longer than the GPU's work),
  and both kernels looping grid-stride over ``cg_blocks`` blocks (one atomic per block on the scalars);
  ``cupyx`` --
  ``cupyx.scipy.sparse.linalg.cg`` with the Jacobi preconditioner as a LinearOperator
  (choose with ``CupyBackend(cg="cupyx")`` or the environment variable ``SWEEPMPS_CG=cupyx``).

Precision: ``float64``; ``float32`` (particles and CG in float32, CG dot products in double);
``mixed`` (float32 particles, float64 PPE matrix and CG).
"""

from __future__ import annotations

import inspect
import math
import os
from dataclasses import dataclass, field

import numpy as np
import cupy as cp

from ..protocol import StaticSetup, register_backend
from ..static_walls import static_walls
from ..gradients import CORRECTION_MIN_DET, GRADIENT_MODELS, wall_repulsion_along_normal
from ..kernels import kernel_code

_HERE = os.path.dirname(os.path.abspath(__file__))
_SOURCES = ("neighbours_ker.cu", "operators_ker.cu", "ppe_ker.cu", "cg_ker.cu")
_HEADER = "mps_common.cuh"
_MODULES: dict = {}
BLOCK = 256
LANES = 8          # threads per CSR row in the CG's SpMV


def module_source() -> str:
    """The header once, then every *_ker.cu (their #include lines dropped): one NVRTC translation unit."""
    with open(os.path.join(_HERE, _HEADER)) as f:
        parts = [f.read()]
    for name in _SOURCES:
        with open(os.path.join(_HERE, name)) as f:
            parts.append(f"// ---- {name}\n" + f.read().replace(f'#include "{_HEADER}"', ""))
    return "\n".join(parts).replace("#pragma once", "")


def compile_options(dim: int, kernel_id: int, real: str, cgreal: str) -> tuple:
    return ("-std=c++17", f"-DDIM={dim}", f"-DKERNEL_ID={kernel_id}", f"-DREAL={real}", f"-DCGREAL={cgreal}",
            f"-DLANES={LANES}", "--fmad=false")


def get_module(dim: int, kernel_id: int, real: str, cgreal: str):
    """Compiled RawModule for one configuration (compiled once per process, cached)."""
    key = (dim, kernel_id, real, cgreal, cp.cuda.runtime.getDevice())
    mod = _MODULES.get(key)
    if mod is None:
        mod = cp.RawModule(code=module_source(), options=compile_options(dim, kernel_id, real, cgreal))
        mod.compile()
        _MODULES[key] = mod
    return mod


def _grid(n: int, per: int = 1) -> tuple:
    return (max(1, (n * per + BLOCK - 1) // BLOCK),)


def _check(name: str, a, dtype, shape) -> None:
    if not isinstance(a, cp.ndarray):
        raise TypeError(f"{name}: expected a cupy array, got {type(a).__name__}")
    if a.dtype != np.dtype(dtype):
        raise TypeError(f"{name}: expected dtype {np.dtype(dtype)}, got {a.dtype}")
    if tuple(a.shape) != tuple(shape):
        raise ValueError(f"{name}: expected shape {tuple(shape)}, got {tuple(a.shape)}")
    if not a.flags.c_contiguous:
        raise ValueError(f"{name}: expected a C-contiguous array")


@dataclass
class Lists:
    """Candidate lists (CSR, int32) built at one set of reference positions."""

    ff_off: cp.ndarray
    ff_idx: cp.ndarray
    fb_off: cp.ndarray
    fb_idx: cp.ndarray
    wf_off: cp.ndarray
    wf_idx: cp.ndarray
    ppe_capacity: int      # upper bound of the PPE matrix's entries


@dataclass
class Neighbours:
    """Opaque: the fluid positions (a private copy) and the candidate lists valid for them."""

    positions: cp.ndarray
    lists: Lists
    cache: dict = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class CandidateList:
    """The neighbour list as a value (as NumpyBackend's): CSR candidate lists built at ``reference``;
    :meth:`update` keeps them until some fluid particle has moved more than half the skin."""

    reference: cp.ndarray
    lists: Lists
    backend: object

    def update(self, pos) -> "CandidateList":
        be = self.backend
        pos = cp.ascontiguousarray(pos, dtype=be.dtype)
        if self.reference.shape != pos.shape or be._max_displacement2(pos, self.reference) > (0.5 * be.s.skin) ** 2:
            return be.neighbour_list(pos)
        return self


@dataclass
class PPEMatrix:
    """CSR of the PPE matrix; ``indices``/``data`` may be longer than ``indptr[-1]`` (capacity)."""

    indptr: cp.ndarray
    indices: cp.ndarray
    data: cp.ndarray
    n: int

    @property
    def shape(self):
        return (self.n, self.n)

    def nnz(self) -> int:
        return int(self.indptr[-1])

    def to_cupyx(self):
        import cupyx.scipy.sparse as csp
        k = self.nnz()
        m = csp.csr_matrix((self.data[:k], self.indices[:k], self.indptr), shape=self.shape)
        m.has_sorted_indices = False
        m.sort_indices()
        return m

    def to_scipy(self):
        import scipy.sparse as sp
        k = self.nnz()
        return sp.csr_matrix((cp.asnumpy(self.data[:k]), cp.asnumpy(self.indices[:k]), cp.asnumpy(self.indptr)),
                             shape=self.shape)


class Kernels:
    """One launcher per RawKernel: checks shapes and dtypes, converts scalars, launches."""

    def __init__(self, mod, dim: int, real, cgreal):
        self.f = {n: mod.get_function(n) for n in (
            "cell_index", "max_displacement2", "candidates", "density_rows", "viscous", "divergence_rows",
            "pressure_gradient", "correction_matrix", "shifting_vectors", "dirichlet_coupling", "wall_moment", "collision",
            "laplacian_second_moment", "laplacian_first_moment", "wendland_density",
            "ppe_count",
            "ppe_fill", "cg_init", "cg_spmv", "cg_update")}
        self.dim, self.real, self.cgreal = dim, np.dtype(real), np.dtype(cgreal)
        self.R = self.real.type
        self._dummy = cp.zeros(1, cp.int32)

    def _lists(self, L: Lists, nf: int, nw: int):
        _check("ff_off", L.ff_off, np.int32, (nf + 1,))
        _check("fb_off", L.fb_off, np.int32, (nf + 1,))
        _check("wf_off", L.wf_off, np.int32, (nw + 1,))

    def cell_index(self, pos, grid, out):
        n = pos.shape[0]
        _check("pos", pos, self.real, (n, self.dim))
        _check("cell", out, np.int32, (n,))
        o, inv_h, (nx, ny, nz) = grid
        self.f["cell_index"](_grid(n), (BLOCK,), (pos, np.int32(n), self.R(o[0]), self.R(o[1]), self.R(o[2]),
                                                  self.R(inv_h), np.int32(nx), np.int32(ny), np.int32(nz), out))

    def max_displacement2(self, pos, ref, out):
        n = pos.shape[0]
        _check("pos", pos, self.real, (n, self.dim))
        _check("ref", ref, self.real, (n, self.dim))
        _check("out", out, np.uint64, (1,))
        self.f["max_displacement2"](_grid(n), (BLOCK,), (pos, ref, np.int32(n), out))

    def candidates(self, q, src, order, start, self_exclude, rcut2, grid, counts, offsets=None, idx=None):
        nq, ns = q.shape[0], src.shape[0]
        _check("q", q, self.real, (nq, self.dim))
        _check("src", src, self.real, (ns, self.dim))
        _check("order", order, np.int32, (ns,))
        _check("counts", counts, np.int32, (nq,))
        o, inv_h, (nx, ny, nz) = grid
        _check("start", start, np.int32, (nx * ny * nz + 1,))
        fill = idx is not None
        if fill:
            _check("offsets", offsets, np.int32, (nq + 1,))
        self.f["candidates"](_grid(nq), (BLOCK,), (
            q, np.int32(nq), src, order, start, np.int32(1 if self_exclude else 0), self.R(rcut2),
            self.R(o[0]), self.R(o[1]), self.R(o[2]), self.R(inv_h), np.int32(nx), np.int32(ny), np.int32(nz),
            counts, offsets if fill else self._dummy, idx if fill else self._dummy, np.int32(1 if fill else 0)))

    def density_rows(self, pos, bpos, L, nf, nw, rmax2, re_n, re_l, f_coef, wall_static, n_out, fnorm_out,
                     contact_out):
        _check("pos", pos, self.real, (nf, self.dim))
        _check("bpos", bpos, self.real, (bpos.shape[0], self.dim))
        self._lists(L, nf, nw)
        _check("wall_static", wall_static, self.real, (nw,))
        _check("n_out", n_out, self.real, (nf + nw,))
        _check("fnorm_out", fnorm_out, self.real, (nf,))
        _check("contact_out", contact_out, np.uint8, (nw,))
        self.f["density_rows"](_grid(nf + nw), (BLOCK,), (
            pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, L.wf_off, L.wf_idx, np.int32(nf), np.int32(nw),
            self.R(rmax2), self.R(re_n), self.R(re_l), self.R(f_coef), wall_static, n_out, fnorm_out, contact_out))

    def viscous(self, pos, vel, bpos, L, nf, nw, rmax2, re_l, coef, coef_wall, near, masked, coef_near,
                acc_out, wall_out):
        _check("pos", pos, self.real, (nf, self.dim))
        _check("vel", vel, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        if masked:
            _check("near", near, np.uint8, (nf,))
        _check("acc_out", acc_out, self.real, (nf, self.dim))
        _check("wall_out", wall_out, np.float64, (self.dim,))
        self.f["viscous"](_grid(nf), (BLOCK,), (
            pos, vel, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), self.R(rmax2), self.R(re_l),
            self.R(coef), self.R(coef_wall), near, np.int32(1 if masked else 0), self.R(coef_near), acc_out, wall_out))

    def divergence_rows(self, pos, vel, bpos, L, nf, nw, rmax2, re_g, coef, wall_normal, normal_walls, out):
        _check("pos", pos, self.real, (nf, self.dim))
        _check("vel", vel, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("wall_normal", wall_normal, self.real, (nw, self.dim))
        _check("out", out, self.real, (nf + nw,))
        self.f["divergence_rows"](_grid(nf + nw), (BLOCK,), (
            pos, vel, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, L.wf_off, L.wf_idx, np.int32(nf), np.int32(nw),
            self.R(rmax2), self.R(re_g), self.R(coef), wall_normal, np.int32(bool(normal_walls)), out))

    def pressure_gradient(self, pos, p_fw, p_dummy, bpos, L, nf, nw, rmax2, re_g, coef, model, eps, min_det,
                          bnormal, wall_normal, grad_out, wall_out):
        _check("pos", pos, self.real, (nf, self.dim))
        _check("p_fw", p_fw, self.real, (nf + nw,))
        _check("p_dummy", p_dummy, self.real, (bpos.shape[0] - nw,))
        _check("bnormal", bnormal, self.real, (bpos.shape[0], self.dim))
        self._lists(L, nf, nw)
        _check("grad_out", grad_out, self.real, (nf, self.dim))
        _check("wall_out", wall_out, np.float64, (self.dim,))
        self.f["pressure_gradient"](_grid(nf), (BLOCK,), (
            pos, p_fw, p_dummy, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), np.int32(nw),
            self.R(rmax2), self.R(re_g), self.R(coef), np.int32(model), self.R(eps), self.R(min_det), bnormal,
            np.int32(wall_normal), grad_out, wall_out))

    def correction_matrix(self, pos, bpos, L, nf, nw, rmax2, re_g, coef, min_det, c_out):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("c_out", c_out, self.real, (nf, self.dim, self.dim))
        self.f["correction_matrix"](_grid(nf), (BLOCK,), (
            pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), self.R(rmax2), self.R(re_g),
            self.R(coef), self.R(min_det), c_out))

    def shifting_vectors(self, pos, bpos, L, nf, nw, rmax2, re_g, re_n, coef_g, coef_n, grad_out, f_out):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("grad_out", grad_out, self.real, (nf, self.dim))
        _check("f_out", f_out, self.real, (nf, self.dim))
        self.f["shifting_vectors"](_grid(nf), (BLOCK,), (
            pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), self.R(rmax2), self.R(re_g),
            self.R(re_n), self.R(coef_g), self.R(coef_n), grad_out, f_out))

    def dirichlet_coupling(self, pos, bpos, L, nf, nw, rmax2, re_l, c, v, keep, out):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("v", v, self.real, (nf,))
        _check("keep", keep, np.uint8, (nf + nw,))
        _check("out", out, self.real, (nf + nw,))
        self.f["dirichlet_coupling"](_grid(nf + nw), (BLOCK,), (
            pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, L.wf_off, L.wf_idx, np.int32(nf), np.int32(nw),
            self.R(rmax2), self.R(re_l), self.R(c), v, keep, out))

    def wall_moment(self, pos, bpos, L, nf, nw, rmax2, re_l, static, out):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("static", static, self.real, (nw, self.dim))
        _check("out", out, self.real, (nw, self.dim))
        self.f["wall_moment"](_grid(nw), (BLOCK,), (
            pos, bpos, L.wf_off, L.wf_idx, np.int32(nw), self.R(rmax2), self.R(re_l), static, out))

    def laplacian_second_moment(self, pos, bpos, L, nf, nw, rmax2, re_l, out):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("out", out, self.real, (nf,))
        self.f["laplacian_second_moment"](_grid(nf), (BLOCK,), (
            pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), self.R(rmax2), self.R(re_l), out))

    def laplacian_first_moment(self, pos, bpos, L, nf, nw, rmax2, re_l, out):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("out", out, self.real, (nf, self.dim))
        self.f["laplacian_first_moment"](_grid(nf), (BLOCK,), (
            pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), np.int32(nw), self.R(rmax2),
            self.R(re_l), out))

    def wendland_density(self, pos, bpos, L, nf, nw, rmax2, h, out):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("out", out, self.real, (nf,))
        self.f["wendland_density"](_grid(nf), (BLOCK,), (
            pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), self.R(rmax2), self.R(h), out))

    def collision(self, pos, vel, bpos, L, nf, nw, rmax2, dist, restitution, dv_out, wall_out):
        _check("pos", pos, self.real, (nf, self.dim))
        _check("vel", vel, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("dv_out", dv_out, self.real, (nf, self.dim))
        _check("wall_out", wall_out, np.float64, (self.dim,))
        self.f["collision"](_grid(nf), (BLOCK,), (
            pos, vel, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, np.int32(nf), self.R(rmax2), self.R(dist),
            self.R(restitution), dv_out, wall_out))

    def _ppe_args(self, pos, bpos, L, ww, keep, nf, nw, rmax2, re_l, c):
        _check("pos", pos, self.real, (nf, self.dim))
        self._lists(L, nf, nw)
        _check("keep", keep, np.uint8, (nf + nw,))
        ww_off, ww_idx, ww_w = ww
        _check("ww_off", ww_off, np.int32, (nw + 1,))
        _check("ww_w", ww_w, self.real, ww_idx.shape)
        return (pos, bpos, L.ff_off, L.ff_idx, L.fb_off, L.fb_idx, L.wf_off, L.wf_idx, ww_off, ww_idx, ww_w, keep,
                np.int32(nf), np.int32(nw), self.R(rmax2), self.R(re_l), self.R(c))

    def ppe_count(self, pos, bpos, L, ww, keep, nf, nw, rmax2, re_l, c, row_len):
        args = self._ppe_args(pos, bpos, L, ww, keep, nf, nw, rmax2, re_l, c)
        _check("row_len", row_len, np.int32, (nf + nw,))
        self.f["ppe_count"](_grid(nf + nw), (BLOCK,), args + (row_len,))

    def ppe_fill(self, pos, bpos, L, ww, keep, nf, nw, rmax2, re_l, c, row_ptr, col, val, diag):
        args = self._ppe_args(pos, bpos, L, ww, keep, nf, nw, rmax2, re_l, c)
        _check("row_ptr", row_ptr, np.int32, (nf + nw + 1,))
        _check("col", col, np.int32, (col.shape[0],))
        _check("val", val, self.cgreal, col.shape)
        _check("diag", diag, self.cgreal, (nf + nw,))
        self.f["ppe_fill"](_grid(nf + nw), (BLOCK,), args + (row_ptr, col, val, diag))

    def _csr(self, a: PPEMatrix):
        _check("indptr", a.indptr, np.int32, (a.n + 1,))
        _check("indices", a.indices, np.int32, a.indices.shape)
        _check("data", a.data, self.cgreal, a.indices.shape)

    def cg_init(self, a, b, x0, inv, x, r, z, S):
        self._csr(a)
        for nm, v in (("b", b), ("x0", x0), ("inv", inv), ("x", x), ("r", r), ("z", z)):
            _check(nm, v, self.cgreal, (a.n,))
        _check("S", S, np.float64, S.shape)
        self.f["cg_init"](_grid(a.n, LANES), (BLOCK,), (a.indptr, a.indices, a.data, b, x0, inv, np.int32(a.n),
                                                          x, r, z, S))

    def cg_iteration(self, a, z, p0, p1, ap, x, r, inv, S, K, kmax, tol, blocks: int = 0):
        """One CG iteration (cg_spmv, cg_update) as a callable with its arguments built once: the iteration
        number lives in K on the device, so every call launches the same two kernels (and a CUDA graph can
        replay them)."""
        n = a.n
        for nm, v in (("z", z), ("p0", p0), ("p1", p1), ("ap", ap), ("x", x), ("r", r), ("inv", inv)):
            _check(nm, v, self.cgreal, (n,))
        _check("K", K, np.int32, (2,))
        spmv, update = self.f["cg_spmv"], self.f["cg_update"]
        g_spmv, g_update, block = _grid(n, LANES), _grid(n), (BLOCK,)
        if blocks > 0:       # the kernels loop grid-stride: fewer blocks, fewer atomics on S
            g_spmv, g_update = (min(g_spmv[0], blocks),), (min(g_update[0], blocks),)
        tail = (S, K, np.int32(kmax), np.int32(n), np.float64(tol))
        a_spmv = (a.indptr, a.indices, a.data, z, p0, p1, ap) + tail
        a_update = (x, r, z, inv, p0, p1, ap) + tail

        def iteration():
            spmv(g_spmv, block, a_spmv)
            update(g_update, block, a_update)
        return iteration


@register_backend("cupy")
class CupyBackend:
    xp = cp
    check_every = 20

    def __init__(self, device: int | None = None, cg: str | None = None, cg_check: int = 8,
                 cg_graph: bool | None = None):
        self.device_id = 0 if device is None else int(device)
        cp.cuda.Device(self.device_id).use()
        props = cp.cuda.runtime.getDeviceProperties(self.device_id)
        name = props["name"]
        name = name.decode() if isinstance(name, bytes) else str(name)
        self.device_name = f"{name} #{self.device_id}"
        self.cg_path = (cg or os.environ.get("SWEEPMPS_CG", "fast")).lower()
        if self.cg_path not in ("fast", "cupyx"):
            raise ValueError(f"CG path {self.cg_path!r}: expected 'fast' or 'cupyx' (SWEEPMPS_CG)")
        self.cg_check = int(cg_check)
        # the fast CG replays its iterations as a captured CUDA graph of cg_check iterations (one launch from
        # Python per graph instead of two per iteration); SWEEPMPS_CG_GRAPH=0 launches each kernel instead
        self.cg_graph = (os.environ.get("SWEEPMPS_CG_GRAPH", "1") != "0") if cg_graph is None else bool(cg_graph)
        self._capture_stream = None
        # blocks of the CG kernels, which loop grid-stride: four per multiprocessor by default (the fastest of
        # 1-16 on an H200, docs/performance.md); 0: as many as one row group per thread group takes
        blocks = os.environ.get("SWEEPMPS_CG_BLOCKS", "")
        self.cg_blocks = int(blocks) if blocks else 4 * int(props["multiProcessorCount"])
        self.n_builds = 0
        self.poison = False          # tests: fill outputs with NaN / -1 before each launch
        self._last_iters = 8

    # ------------------------------------------------------------------ copies
    def asarray(self, a, dtype=None):
        return cp.asarray(a, dtype=dtype if dtype is not None else getattr(self, "dtype", None))

    def to_host(self, a):
        return cp.asnumpy(a) if isinstance(a, cp.ndarray) else np.asarray(a)

    def synchronize(self) -> None:
        cp.cuda.get_current_stream().synchronize()

    def _out(self, shape, dtype):
        dtype = np.dtype(dtype)
        if not self.poison:
            return cp.empty(shape, dtype)
        fill = np.nan if dtype.kind == "f" else (255 if dtype == np.uint8 else -1)
        return cp.full(shape, fill, dtype)

    # ------------------------------------------------------------------- setup
    def setup(self, s: StaticSetup) -> None:
        self.s = s
        self.dtype = np.dtype("float64" if s.precision == "float64" else "float32")
        self.cg_dtype = np.dtype("float32" if s.precision == "float32" else "float64")
        self.nf, self.nw, self.nd = s.n_fluid, s.n_wall, s.n_dummy
        self.dim = d = s.dimension
        real = "double" if self.dtype == np.float64 else "float"
        cgreal = "double" if self.cg_dtype == np.float64 else "float"
        self.k = Kernels(get_module(d, kernel_code(s.kernel), real, cgreal), d, self.dtype, self.cg_dtype)
        self.r_max = max(s.radii.values())
        self.r_cut = self.r_max + s.skin
        self.rmax2 = self.r_max * self.r_max
        self._no_mask = cp.zeros(1, cp.uint8)   # the viscous kernel's near-surface mask when the filter takes every pair
        self.bpos = cp.ascontiguousarray(cp.asarray(s.positions[self.nf:], dtype=self.dtype))
        # the tank surface's normals at the walls (wall_divergence 'normal'); zeros, never read, when none given
        self.has_wall_normals = s.wall_normals is not None
        self.wall_normal = cp.ascontiguousarray(cp.asarray(
            s.wall_normals if self.has_wall_normals else np.zeros((self.nw, self.dim)), dtype=self.dtype))
        # walls' and dummies' normals (the gradient's wall_repulsion 'normal'); zeros, never read, when none given
        self.has_boundary_normals = s.boundary_normals is not None
        self.boundary_normal = cp.ascontiguousarray(cp.asarray(
            s.boundary_normals if self.has_boundary_normals else np.zeros((self.nw + self.nd, self.dim)),
            dtype=self.dtype))
        # static wall part, on the host (wall-wall pairs are never evaluated per step)
        ref = static_walls(s)
        self.wall_static_density = cp.asarray(ref.density, dtype=self.dtype)
        self.wall_static_moment = cp.ascontiguousarray(cp.asarray(ref.moment, dtype=self.dtype))
        nw = self.nw
        rows = np.concatenate([ref.ww_i, ref.ww_j])
        cols = np.concatenate([ref.ww_j, ref.ww_i])
        ws = np.concatenate([ref.ww_w, ref.ww_w])
        o = np.argsort(rows, kind="stable")
        self.ww = (cp.asarray(np.searchsorted(rows[o], np.arange(nw + 1)).astype(np.int32)),
                   cp.asarray(cols[o].astype(np.int32)), cp.asarray(ws[o], dtype=self.dtype))
        self.ww_nnz = int(rows.size)
        # cell grid covering every particle (and a margin), cells of size r_cut
        h = self.r_cut if self.r_cut > 0 else 1.0
        lo = s.positions.min(axis=0) - 2 * h
        hi = s.positions.max(axis=0) + 2 * h
        dims = [int(math.ceil((hi[k] - lo[k]) / h)) + 1 for k in range(d)]
        origin = [float(lo[k]) for k in range(d)] + [0.0] * (3 - d)
        dims = dims + [1] * (3 - d)
        self.grid = (origin, 1.0 / h, tuple(dims))
        self.n_cells = dims[0] * dims[1] * dims[2]
        self.b_order, self.b_start = self._sort_by_cell(self.bpos)

    def _sort_by_cell(self, pts):
        cell = cp.empty(pts.shape[0], cp.int32)
        self.k.cell_index(pts, self.grid, cell)
        order = cp.argsort(cell).astype(cp.int32)
        start = cp.searchsorted(cell[order], cp.arange(self.n_cells + 1, dtype=cp.int32)).astype(cp.int32)
        return order, start

    # -------------------------------------------------------------- neighbours
    def neighbour_list(self, pos) -> "CandidateList":
        """Verlet candidates at fluid positions ``pos`` (CSR, both directions): a fresh build."""
        pos = cp.ascontiguousarray(pos, dtype=self.dtype)
        nf, nw = self.nf, self.nw
        f_order, f_start = self._sort_by_cell(pos)
        rc2 = self.r_cut * self.r_cut
        walls = self.bpos[:nw]
        specs = (("ff", pos, pos, f_order, f_start, True), ("fb", pos, self.bpos, self.b_order, self.b_start, False),
                 ("wf", walls, pos, f_order, f_start, False))
        counts, offs = {}, {}
        for name, q, src, order, start, excl in specs:
            c = cp.empty(q.shape[0], cp.int32)
            self.k.candidates(q, src, order, start, excl, rc2, self.grid, c)
            counts[name] = c
            offs[name] = cp.concatenate([cp.zeros(1, cp.int32), cp.cumsum(c, dtype=cp.int32)])
        totals = cp.asnumpy(cp.stack([offs[n][-1] for n in ("ff", "fb", "wf")]))
        idx = {}
        for (name, q, src, order, start, excl), tot in zip(specs, totals):
            idx[name] = cp.empty(max(int(tot), 1), cp.int32)
            self.k.candidates(q, src, order, start, excl, rc2, self.grid, counts[name], offs[name], idx[name])
        cap = int(totals[0]) + int(totals[1]) + int(totals[2]) + self.ww_nnz + nf + nw
        self.n_builds += 1
        return CandidateList(pos.copy(), Lists(offs["ff"], idx["ff"], offs["fb"], idx["fb"], offs["wf"], idx["wf"], cap),
                             self)

    def pairs(self, nbrs: "CandidateList", pos) -> Neighbours:
        """The pair geometry at ``pos`` from candidates valid for them (a private copy of ``pos``: the
        simulation updates its positions in place after the collision model)."""
        pos = cp.ascontiguousarray(pos, dtype=self.dtype)
        return Neighbours(pos.copy(), nbrs.lists)

    def neighbours(self, pos) -> Neighbours:
        """The pair geometry at ``pos`` from candidates built there (tests and one-off evaluations)."""
        return self.pairs(self.neighbour_list(pos), pos)

    def _max_displacement2(self, pos, ref) -> float:
        out = cp.zeros(1, cp.uint64)
        self.k.max_displacement2(pos, ref, out)
        return float(cp.asnumpy(out.view(cp.float64))[0])

    # --------------------------------------------------------------- operators
    def _density(self, nb: Neighbours):
        c = nb.cache
        if "n" not in c:
            s, nf, nw = self.s, self.nf, self.nw
            n = self._out(nf + nw, self.dtype)
            fnorm = self._out(nf, self.dtype)
            contact = self._out(nw, np.uint8)
            self.k.density_rows(nb.positions, self.bpos, nb.lists, nf, nw, self.rmax2, s.radii["number_density"],
                                s.radii["laplacian"], self.dim / s.n0["number_density"], self.wall_static_density,
                                n, fnorm, contact)
            c["n"], c["fnorm"], c["contact"] = n, fnorm, contact.view(cp.bool_)
        return c

    def number_density(self, nb: Neighbours):
        return self._density(nb)["n"]

    def f_vector_norm(self, nb: Neighbours):
        return self._density(nb)["fnorm"]

    def fluid_wall_contact(self, nb: Neighbours):
        return self._density(nb)["contact"]

    def _vec(self, v, shape):
        v = cp.ascontiguousarray(cp.asarray(v, dtype=self.dtype))
        if tuple(v.shape) != tuple(shape):
            raise ValueError(f"expected shape {tuple(shape)}, got {tuple(v.shape)}")
        return v

    def viscous_acceleration(self, nb: Neighbours, vel, nu: float, nu_fluid: float = 0.0, near=None):
        s, nf, d = self.s, self.nf, self.dim
        vel = self._vec(vel, (nf, d))
        # nu_fluid = 0: both coefficients are the one coefficient of the code before the filter, bit for bit
        c = 2.0 * d / (s.n0["laplacian"] * s.lambda0["laplacian"])
        coef_wall = nu * c
        acc = self._out((nf, d), self.dtype)
        wall = cp.zeros(d, cp.float64)
        if near is None:
            coef, coef_near, mask = (nu + nu_fluid) * c, 0.0, self._no_mask
        else:
            coef, coef_near = coef_wall, nu_fluid * c
            mask = cp.ascontiguousarray(cp.asarray(near, dtype=cp.bool_)).view(cp.uint8)
            if mask.shape != (nf,):
                raise ValueError(f"near: expected shape ({nf},), got {tuple(mask.shape)}")
        self.k.viscous(nb.positions, vel, self.bpos, nb.lists, nf, self.nw, self.rmax2, s.radii["laplacian"],
                       coef, coef_wall, mask, near is not None, coef_near, acc, wall)
        return acc, wall.astype(self.dtype, copy=False)

    def divergence(self, nb: Neighbours, vel, walls: str = "full"):
        s, nf, nw, d = self.s, self.nf, self.nw, self.dim
        if walls not in ("full", "normal"):
            raise ValueError(f"unknown wall divergence {walls!r}")
        normal_walls = walls == "normal"
        if normal_walls and not self.has_wall_normals:
            raise ValueError("wall_divergence 'normal' needs StaticSetup.wall_normals")
        vel = self._vec(vel, (nf, d))
        out = self._out(nf + nw, self.dtype)
        self.k.divergence_rows(nb.positions, vel, self.bpos, nb.lists, nf, nw, self.rmax2, s.radii["gradient"],
                               d / s.n0["gradient"], self.wall_normal, normal_walls, out)
        return out

    def ppe_matrix(self, nb: Neighbours, keep, compressibility: float = 0.0):
        s, nf, nw = self.s, self.nf, self.nw
        n = nf + nw
        c = 2.0 * self.dim / (s.n0["laplacian"] * s.lambda0["laplacian"])
        keep = cp.ascontiguousarray(cp.asarray(keep, dtype=cp.bool_)).view(cp.uint8)
        args = (nb.positions, self.bpos, nb.lists, self.ww, keep, nf, nw, self.rmax2, s.radii["laplacian"], c)
        row_len = self._out(n, np.int32)
        self.k.ppe_count(*args, row_len)
        row_ptr = cp.concatenate([cp.zeros(1, cp.int32), cp.cumsum(row_len, dtype=cp.int32)])
        cap = nb.lists.ppe_capacity
        col = self._out(cap, np.int32)
        val = self._out(cap, self.cg_dtype)
        diag = self._out(n, self.cg_dtype)
        self.k.ppe_fill(*args, row_ptr, col, val, diag)
        if not (np.isscalar(compressibility) and compressibility == 0):
            # each row's diagonal is its first entry (ppe_fill); a number or one per fluid row
            add = (cp.asarray(compressibility) * keep[:nf]).astype(self.cg_dtype)
            val[row_ptr[:nf]] += add
            diag[:nf] += add
        return PPEMatrix(row_ptr, col, val, n), diag

    def pcg(self, a, b, x0, diag, tol: float, maxiter: int):
        """Jacobi-preconditioned CG; returns (x, iterations, relative residual) as NumpyBackend.pcg."""
        if isinstance(a, PPEMatrix) and self.cg_path == "fast":
            x, k, res = self._pcg_fast(a, b, x0, diag, tol, maxiter)
        else:
            x, k, res = self._pcg_cupyx(a, b, x0, diag, tol, maxiter)
        return x.astype(self.dtype, copy=False), int(k), float(res)

    def _pcg_fast(self, a: PPEMatrix, b, x0, diag, tol, maxiter):
        n, cg = a.n, self.cg_dtype
        b = cp.ascontiguousarray(cp.asarray(b, dtype=cg))
        x0 = cp.ascontiguousarray(cp.asarray(x0, dtype=cg))
        inv = 1.0 / cp.asarray(diag, dtype=cg)
        S = cp.zeros(1 + 3 * (maxiter + 2), cp.float64)
        K = cp.zeros(2, cp.int32)
        x, r, z, ap, p0, p1 = (cp.empty(n, cg) for _ in range(6))
        self.k.cg_init(a, b, x0, inv, x, r, z, S)
        iteration = self.k.cg_iteration(a, z, p0, p1, ap, x, r, inv, S, K, maxiter, tol, self.cg_blocks)
        block = max(1, self.cg_check)
        graph = self._cg_graph(iteration, block) if self.cg_graph else None
        queued = 0
        chunk = max(1, min(self._last_iters, maxiter))
        found = None
        while queued < maxiter:
            m = min(chunk, maxiter - queued)
            if graph is not None:
                # whole graphs: iterations past maxiter are device-side no-ops (k >= kmax)
                launches = -(-m // block)
                for _ in range(launches):
                    graph.launch()
                m = launches * block
            else:
                for _ in range(m):
                    iteration()
            queued = min(queued + m, maxiter)
            sh = cp.asnumpy(S[:3 * queued + 3])
            if sh[0] == 0.0:
                return cp.zeros(n, cg), 0, 0.0
            res = np.sqrt(sh[2::3][:queued + 1]) / math.sqrt(sh[0])
            hit = np.nonzero(res <= tol)[0]
            if hit.size:
                found = int(hit[0])
                break
            chunk = self.cg_check
        if found is None:
            found = maxiter
        self._last_iters = max(1, found)
        return x, found, float(res[found])

    def _cg_graph(self, iteration, count: int):
        """``count`` CG iterations captured as a CUDA graph on a side stream (launched on the current one);
        None, and direct launches from then on, where capture is not available."""
        if self._capture_stream is None:
            self._capture_stream = cp.cuda.Stream(non_blocking=True)
        stream = self._capture_stream
        try:
            with stream:
                stream.begin_capture()
                try:
                    for _ in range(count):
                        iteration()
                finally:
                    graph = stream.end_capture()
            return graph
        except (cp.cuda.runtime.CUDARuntimeError, cp.cuda.driver.CUDADriverError):
            self.cg_graph = False
            return None

    def _pcg_cupyx(self, a, b, x0, diag, tol, maxiter):
        from cupyx.scipy.sparse.linalg import LinearOperator, cg

        A = a.to_cupyx() if isinstance(a, PPEMatrix) else a
        dt = self.cg_dtype
        b = cp.asarray(b, dtype=dt)
        x0 = cp.asarray(x0, dtype=dt)
        n = b.shape[0]
        bnorm = float(cp.linalg.norm(b))
        if bnorm == 0.0:
            return cp.zeros_like(b), 0, 0.0
        r0 = float(cp.linalg.norm(b - A @ x0)) / bnorm
        if r0 <= tol:
            return x0.copy(), 0, r0
        inv = 1.0 / cp.asarray(diag, dtype=dt)
        M = LinearOperator((n, n), matvec=lambda v: inv * v, dtype=dt)
        count = [0]

        def cb(_xk):
            count[0] += 1

        params = inspect.signature(cg).parameters
        tol_kw = {"rtol": tol} if "rtol" in params else {"tol": tol}
        x, _info = cg(A, b, x0=x0, maxiter=maxiter, M=M, callback=cb, **tol_kw)
        res = float(cp.linalg.norm(b - A @ x)) / bnorm
        return x, count[0], res

    def correction_matrix(self, nb: Neighbours):
        """C_i of the corrected gradient models, shape (Nf, D, D), as NumpyBackend.correction_matrix (cached on nb).

        pressure_gradient forms the same C_i itself, in registers; this is the same sum in its own kernel.
        """
        if "correction" not in nb.cache:
            s, nf, d = self.s, self.nf, self.dim
            c = self._out((nf, d, d), self.dtype)
            self.k.correction_matrix(nb.positions, self.bpos, nb.lists, nf, self.nw, self.rmax2, s.radii["gradient"],
                                     d / s.n0["gradient"], CORRECTION_MIN_DET, c)
            nb.cache["correction"] = c
        return nb.cache["correction"]

    def pressure_gradient(self, nb: Neighbours, p_fw, p_dummy, model: str = "symmetric", repulsion: float = 1.0,
                          wall_repulsion: str = "full"):
        """<grad P> of fluid particles and its boundary part summed (models: solver.gradients; ``repulsion``: the
        eps of ``corrected_min_pressure``; ``wall_repulsion``: as NumpyBackend.pressure_gradient)."""
        if model not in GRADIENT_MODELS:
            raise ValueError(f"pressure gradient model {model!r}: known {', '.join(GRADIENT_MODELS)}")
        normal_walls = wall_repulsion_along_normal(model, wall_repulsion, self.has_boundary_normals)
        s, nf, nw, d = self.s, self.nf, self.nw, self.dim
        p_fw = self._vec(p_fw, (nf + nw,))
        p_dummy = self._vec(p_dummy, (self.nd,))
        grad = self._out((nf, d), self.dtype)
        wall = cp.zeros(d, cp.float64)
        self.k.pressure_gradient(nb.positions, p_fw, p_dummy, self.bpos, nb.lists, nf, nw, self.rmax2,
                                 s.radii["gradient"], d / s.n0["gradient"], GRADIENT_MODELS[model].code, repulsion,
                                 CORRECTION_MIN_DET, self.boundary_normal, int(normal_walls), grad, wall)
        return grad, wall.astype(self.dtype, copy=False)

    def shifting_vectors(self, nb: Neighbours):
        """(<grad 1>, F), each (Nf, D), as NumpyBackend.shifting_vectors."""
        s, nf, d = self.s, self.nf, self.dim
        grad = self._out((nf, d), self.dtype)
        f = self._out((nf, d), self.dtype)
        self.k.shifting_vectors(nb.positions, self.bpos, nb.lists, nf, self.nw, self.rmax2, s.radii["gradient"],
                                s.radii["number_density"], d / s.n0["gradient"], d / s.n0["number_density"], grad, f)
        return grad, f

    def laplacian_coefficient(self) -> float:
        """c = 2D / (n0 lambda0) of eq. 5 [1/m^2], as NumpyBackend."""
        return 2.0 * self.dim / (self.s.n0["laplacian"] * self.s.lambda0["laplacian"])

    def dirichlet_coupling(self, nb: Neighbours, keep, p_fluid):
        """c sum_j W_ij P_j over fixed fluid neighbours of each kept row, (Nf + Nw,), as NumpyBackend."""
        nf, nw = self.nf, self.nw
        keep = cp.ascontiguousarray(cp.asarray(keep, dtype=cp.bool_)).view(cp.uint8)
        v = self._vec(cp.where(keep[:nf].view(cp.bool_), 0.0, p_fluid), (nf,))
        out = self._out(nf + nw, self.dtype)
        self.k.dirichlet_coupling(nb.positions, self.bpos, nb.lists, nf, nw, self.rmax2, self.s.radii["laplacian"],
                                  self.laplacian_coefficient(), v, keep, out)
        return out

    def laplacian_second_moment(self, nb: Neighbours):
        """S_i = sum_j W_ij r_ij^2 over fluid, wall and dummy neighbours (Laplacian radius), (Nf,), as NumpyBackend."""
        out = self._out(self.nf, self.dtype)
        self.k.laplacian_second_moment(nb.positions, self.bpos, nb.lists, self.nf, self.nw, self.rmax2,
                                       self.s.radii["laplacian"], out)
        return out

    def laplacian_first_moment(self, nb: Neighbours):
        """M_i = sum_j W_ij (r_j - r_i) over each fluid particle's fluid and wall neighbours, (Nf, D), as NumpyBackend."""
        out = self._out((self.nf, self.dim), self.dtype)
        self.k.laplacian_first_moment(nb.positions, self.bpos, nb.lists, self.nf, self.nw, self.rmax2,
                                      self.s.radii["laplacian"], out)
        return out

    def wendland_density(self, nb: Neighbours, support: float):
        """rho_W of fluid particles over every neighbour, the particle included, (Nf,), as NumpyBackend."""
        out = self._out(self.nf, self.dtype)
        self.k.wendland_density(nb.positions, self.bpos, nb.lists, self.nf, self.nw, self.rmax2, support, out)
        return out

    def wall_moment(self, nb: Neighbours):
        """sum_j W_ij (r_w - r_j) over each wall particle's fluid and wall neighbours, (Nw, D), as NumpyBackend."""
        out = self._out((self.nw, self.dim), self.dtype)
        self.k.wall_moment(nb.positions, self.bpos, nb.lists, self.nf, self.nw, self.rmax2, self.s.radii["laplacian"],
                           self.wall_static_moment, out)
        return out

    def collision(self, nb: Neighbours, vel, distance: float, restitution: float):
        nf, d = self.nf, self.dim
        vel = self._vec(vel, (nf, d))
        dv = self._out((nf, d), self.dtype)
        wall = cp.zeros(d, cp.float64)
        self.k.collision(nb.positions, vel, self.bpos, nb.lists, nf, self.nw, self.rmax2, distance, restitution,
                         dv, wall)
        return dv, wall.astype(self.dtype, copy=False)
