"""The NumPy backend: Verlet pair lists (SciPy k-d trees) and vectorised scatter-adds.

The CPU path that CI and laptops run; it implements :class:`solver.protocol.Backend`, and
its operators are tested against the pair-list definitions of :mod:`solver.operators`.  Pairs come in two lists (a :class:`CandidateList`, rebuilt only when some
fluid particle has moved more than half the skin since the last build):

* fluid-fluid (``ff``): each unordered pair once;
* fluid-boundary (``fb``): fluid i with wall or dummy particle b.

Wall and dummy particles never move (the tank's frame): what involves only them
comes once from :mod:`solver.static_walls`; wall-wall pairs are never evaluated per step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from . import operators as ops
from .operators import floor_tiny, jacobi_pcg, wendland_density
from .protocol import StaticSetup, register_backend
from .static_walls import host_dtype, static_walls
from .gradients import CORRECTION_MIN_DET, GRADIENT_MODELS, wall_repulsion_along_normal
from .kernels import KERNELS

try:  # SciPy's own CSR kernel, without the per-call dispatch of A @ x: 22 against 29 us per product at
    # 1.1 k unknowns, about 0.6 ms of a 2.4 ms 2D step (bit for bit the same product); A @ x where absent
    from scipy.sparse._sparsetools import csr_matvec as _csr_matvec
except ImportError:  # pragma: no cover
    _csr_matvec = None
try:
    from scipy.sparse._sparsetools import coo_tocsr as _coo_tocsr
except ImportError:  # pragma: no cover
    _coo_tocsr = None
from scipy.linalg.blas import daxpy as _daxpy, ddot as _ddot   # y += a x and x.y in one call each


def _csr(size, rows, cols, data):
    """CSR matrix of the COO entries (no duplicates) in one pass of SciPy's kernel; rows keep entry order."""
    if _coo_tocsr is None:  # pragma: no cover
        return sp.coo_matrix((data, (rows, cols)), shape=(size, size)).tocsr()
    nnz = len(data)
    indptr, indices, values = np.empty(size + 1, np.int32), np.empty(nnz, np.int32), np.empty(nnz)
    _coo_tocsr(size, size, nnz, rows.astype(np.int32, copy=False), cols.astype(np.int32, copy=False), data, indptr, indices,
               values)
    return sp.csr_matrix((values, indices, indptr), shape=(size, size), copy=False)


def _rows(a, index):
    """a[index] along the first axis (np.take: ~10x faster than fancy indexing for (N, D) arrays)."""
    return a.take(index, axis=0)


def _rowdot(a, b):
    """Row-wise dot product of two (P, D) arrays (faster than einsum for D = 2, 3)."""
    out = a[:, 0] * b[:, 0]
    for k in range(1, a.shape[1]):
        out += a[:, k] * b[:, k]
    return out


@dataclass
class PairGeometry:
    """One pair list evaluated at given positions: i, j, r_j - r_i, |r_ij| and W per radius."""

    i: np.ndarray
    j: np.ndarray
    rij: np.ndarray
    r: np.ndarray
    w: dict = field(default_factory=dict)


@dataclass
class Neighbours:
    """The pairs within the largest radius at one set of fluid positions.

    In ``fb`` the first ``n_fw`` pairs have a wall particle at their boundary
    end, the others a dummy.
    """

    ff: PairGeometry
    fb: PairGeometry
    positions: np.ndarray
    n_fw: int
    cache: dict = field(default_factory=dict)   # per-step values several operators share (corrective matrix)


@dataclass(frozen=True, eq=False)
class CandidateList:
    """The neighbour list as a value (JAX-MD's ``nbrs = nbrs.update(r)``): Verlet candidates built at
    ``reference`` positions, fluid-fluid (each pair once) and fluid-boundary (walls first, ``n_fw``).

    :meth:`update` returns the same list while no fluid particle has moved more than half the skin
    since ``reference``, else a fresh build; a checkpoint stores ``reference`` and a resumed run builds
    the same list from it.
    """

    reference: np.ndarray
    ff_i: np.ndarray
    ff_j: np.ndarray
    fb_i: np.ndarray
    fb_j: np.ndarray
    n_fw: int
    half_skin2: float
    build: object            # the backend's neighbour_list

    def update(self, pos) -> "CandidateList":
        if self.reference.shape != pos.shape or np.max(np.sum((pos - self.reference) ** 2, axis=1)) > self.half_skin2:
            return self.build(pos)
        return self


@register_backend("numpy")
class NumpyBackend:
    xp = np
    device_name = "cpu"
    check_every = 1

    def __init__(self):
        self.n_builds = 0

    def asarray(self, a, dtype=None):
        return np.asarray(a, dtype=dtype if dtype is not None else getattr(self, "dtype", None))

    def to_host(self, a):
        return np.asarray(a)

    # ------------------------------------------------------------------ setup
    def setup(self, s: StaticSetup) -> None:
        self.s = s
        self.dtype = host_dtype(s.precision)
        self.nf, self.nw, self.nd = s.n_fluid, s.n_wall, s.n_dummy
        self.dim = s.dimension
        self.kernel = KERNELS[s.kernel]
        self.r_max = max(s.radii.values())
        self.r_cut = self.r_max + s.skin
        self.boundary_positions = np.asarray(s.positions[self.nf:], dtype=self.dtype)
        self.tree_b = cKDTree(self.boundary_positions)
        walls = static_walls(s, self.tree_b)
        self.wall_static_density, self.wall_static_moment = walls.density, walls.moment
        self.ww_i, self.ww_j, self.ww_w = walls.ww_i, walls.ww_j, walls.ww_w
        self._diag_index = np.arange(self.nf + self.nw, dtype=np.int32)

    # ------------------------------------------------------------- neighbours
    def neighbour_list(self, pos) -> "CandidateList":
        """Verlet candidates at fluid positions ``pos``: pairs closer than r_max + skin (a fresh build)."""
        tree_f = cKDTree(pos)
        ff = tree_f.query_pairs(self.r_cut, output_type="ndarray")
        fb = tree_f.sparse_distance_matrix(self.tree_b, self.r_cut, output_type="ndarray")
        bi, bj = fb["i"].astype(np.int32), fb["j"].astype(np.int32)
        order = np.argsort(bj >= self.nw, kind="stable")      # wall neighbours first, then dummies
        bi, bj = bi[order], bj[order]
        self.n_builds += 1
        return CandidateList(pos.copy(), ff[:, 0].astype(np.int32), ff[:, 1].astype(np.int32), bi, bj,
                             int(np.count_nonzero(bj < self.nw)), (0.5 * self.s.skin) ** 2, self.neighbour_list)

    def pairs(self, nbrs: "CandidateList", pos) -> Neighbours:
        """Pair geometry at fluid positions ``pos`` from candidates ``nbrs`` valid for them.

        Keeps the candidates closer than r_max (every operator's pairs), so that no operator pays for
        the skin.
        """
        ci, cj, bi, bj = nbrs.ff_i, nbrs.ff_j, nbrs.fb_i, nbrs.fb_j
        r2_max = self.r_max * self.r_max
        rij = _rows(pos, cj) - _rows(pos, ci)
        r2 = _rowdot(rij, rij)
        ff_in = np.flatnonzero(r2 < r2_max)
        ff = PairGeometry(ci.take(ff_in), cj.take(ff_in), _rows(rij, ff_in), np.sqrt(r2.take(ff_in)))
        rib = _rows(self.boundary_positions, bj) - _rows(pos, bi)
        r2 = _rowdot(rib, rib)
        fb_in = np.flatnonzero(r2 < r2_max)
        fb = PairGeometry(bi.take(fb_in), bj.take(fb_in), _rows(rib, fb_in), np.sqrt(r2.take(fb_in)))
        n_fw = int(np.searchsorted(fb_in, nbrs.n_fw))
        return Neighbours(ff, fb, pos, n_fw)

    def neighbours(self, pos) -> Neighbours:
        """The pair geometry at ``pos`` from candidates built there (tests and one-off evaluations)."""
        return self.pairs(self.neighbour_list(pos), pos)

    def _w(self, g: PairGeometry, op: str):
        re = self.s.radii[op]
        if re not in g.w:
            g.w[re] = self.kernel(g.r, re)
        return g.w[re]

    def _weighted_directions(self, g: PairGeometry, op: str, power: int):
        """Per coordinate k, the contiguous arrays (r_j - r_i)_k W / |r_ij|^power, cached per radius.

        power 2 is the pair factor of the gradient and divergence models (eq. 4, 7), power 1 that of
        the F-vector (eq. 8).  Operators then gather and scatter 1-D arrays only.
        """
        key = (op, power, self.s.radii[op])
        if key not in g.w:
            r = floor_tiny(np, g.r)
            f = self._w(g, op) / (r * r if power == 2 else r)
            g.w[key] = [g.rij[:, k] * f for k in range(self.dim)]
        return g.w[key]

    # --------------------------------------------------------------- operators
    def number_density(self, nb: Neighbours):
        """n* of fluid and wall particles, shape (Nf + Nw,): fluid pairs, fluid-boundary pairs, static wall part."""
        nf, nw, k = self.nf, self.nw, nb.n_fw
        w = self._w(nb.ff, "number_density")
        wb = self._w(nb.fb, "number_density")
        n_f = (np.bincount(nb.ff.i, w, minlength=nf) + np.bincount(nb.ff.j, w, minlength=nf)
               + np.bincount(nb.fb.i, wb, minlength=nf))
        n_w = self.wall_static_density + np.bincount(nb.fb.j[:k], wb[:k], minlength=nw)
        return np.concatenate([n_f, n_w])

    def wendland_density(self, nb: Neighbours, support: float):
        """rho_W of fluid particles, shape (Nf,): fluid pairs and fluid-boundary pairs, the particle included."""
        return wendland_density(np, nb.ff.i, nb.ff.j, nb.ff.r, nb.fb.i, nb.fb.r, support, self.nf)

    def f_vector_norm(self, nb: Neighbours):
        """|F| (eq. 8) of each fluid particle, over fluid, wall and dummy neighbours.

        The same sums as :func:`solver.operators.f_vector`, one coordinate at a time.
        """
        nf, d, n0 = self.nf, self.dim, self.s.n0["number_density"]
        e = self._weighted_directions(nb.ff, "number_density", 1)
        eb = self._weighted_directions(nb.fb, "number_density", 1)
        out = np.zeros(nf)
        for k in range(d):
            fk = (np.bincount(nb.ff.j, e[k], minlength=nf) - np.bincount(nb.ff.i, e[k], minlength=nf)
                  - np.bincount(nb.fb.i, eb[k], minlength=nf))
            out += fk * fk
        return (d / n0) * np.sqrt(out)

    def viscous_acceleration(self, nb: Neighbours, vel, nu: float, nu_fluid: float = 0.0, near=None):
        """nu <lap u> (eq. 5) of fluid particles [m/s^2] (walls at rest), the fluid pairs' part with
        nu + nu_fluid, and minus its wall part summed.

        The second value times the particle mass is the viscous force of the liquid on the tank (``nu_fluid``
        takes no part in it).  The sums of :func:`solver.operators.laplacian`, one velocity component at a time.
        ``near`` ((Nf,) bool, or None: every pair): ``nu_fluid`` acts only on the fluid pairs with a
        near-surface end (:func:`solver.operators.near_surface_pairs`).
        """
        nf, d = self.nf, self.dim
        # nu_fluid = 0 gives the bits of the code before the filter: c as it was, and c_f's term adds zeros
        c = nu * 2.0 * d / (self.s.n0["laplacian"] * self.s.lambda0["laplacian"])
        c_f = nu_fluid * 2.0 * d / (self.s.n0["laplacian"] * self.s.lambda0["laplacian"])
        w = self._w(nb.ff, "laplacian")
        wb = self._w(nb.fb, "laplacian")
        pair_near = None if near is None else ops.near_surface_pairs(np, np.asarray(near, bool), nb.ff.i, nb.ff.j)
        acc = np.empty((nf, d))
        wall = np.empty(d)
        for k in range(d):
            u = vel[:, k]
            diff = (u.take(nb.ff.j) - u.take(nb.ff.i)) * w
            diff_b = u.take(nb.fb.i) * wb           # walls at rest: (0 - u_i) W, with the sign below
            fluid_pairs = np.bincount(nb.ff.i, diff, minlength=nf) - np.bincount(nb.ff.j, diff, minlength=nf)
            acc[:, k] = c * (fluid_pairs - np.bincount(nb.fb.i, diff_b, minlength=nf))
            if nu_fluid and near is None:
                acc[:, k] += c_f * fluid_pairs
            elif nu_fluid:
                diff_near = diff * pair_near
                acc[:, k] += c_f * (np.bincount(nb.ff.i, diff_near, minlength=nf)
                                    - np.bincount(nb.ff.j, diff_near, minlength=nf))
            wall[k] = c * diff_b.sum()
        return acc, wall

    def divergence(self, nb: Neighbours, vel, walls: str = "full"):
        """<div u*> of fluid and wall rows [1/s], shape (Nf + Nw,).

        Dummy particles carry no PPE unknown and take no part in the divergence.  The pair terms of
        :func:`solver.operators.velocity_divergence`, one velocity component at a time.  ``walls``
        (numerics.wall_divergence): 'full', walls at rest (u_w = 0); 'normal', the fluid rows' wall
        pairs take (u_i . n_w) n_w (:func:`solver.operators.wall_normal_velocity`), the wall rows u_i.
        """
        nf, nw, d, n0, k = self.nf, self.nw, self.dim, self.s.n0["gradient"], nb.n_fw
        if walls not in ("full", "normal"):
            raise ValueError(f"unknown wall divergence {walls!r}")
        if walls == "normal" and self.s.wall_normals is None:
            raise ValueError(f"wall_divergence {walls!r} needs StaticSetup.wall_normals")
        e = self._weighted_directions(nb.ff, "gradient", 2)
        eb = self._weighted_directions(nb.fb, "gradient", 2)
        fi, fj = nb.fb.i[:k], nb.fb.j[:k]
        normals = self.s.wall_normals
        t = np.zeros(len(nb.ff.i))
        tb = np.zeros(k)
        un, ne = (np.zeros(k), np.zeros(k)) if walls == "normal" else (None, None)
        for c in range(d):
            u = vel[:, c]
            t += (u.take(nb.ff.j) - u.take(nb.ff.i)) * e[c]
            ui = u.take(fi)
            tb -= ui * eb[c][:k]
            if un is not None:
                nc = normals[:, c].take(fj)
                un += ui * nc
                ne += nc * eb[c][:k]
        t *= d / n0
        tb *= d / n0
        div_f = np.bincount(nb.ff.i, t, minlength=nf) + np.bincount(nb.ff.j, t, minlength=nf)
        div_f += np.bincount(fi, tb if un is None else (-d / n0) * un * ne, minlength=nf)
        div_w = np.bincount(fj, tb, minlength=nw)
        return np.concatenate([div_f, div_w])

    def fluid_wall_contact(self, nb: Neighbours):
        """Whether each wall particle has a fluid particle within the Laplacian radius, shape (Nw,)."""
        k = nb.n_fw
        return np.bincount(nb.fb.j[:k], self._w(nb.fb, "laplacian")[:k], minlength=self.nw) > 0

    def laplacian_coefficient(self) -> float:
        """c = 2D / (n0 lambda0) of eq. 5 [1/m^2], the factor of every PPE matrix entry."""
        return 2.0 * self.dim / (self.s.n0["laplacian"] * self.s.lambda0["laplacian"])

    def laplacian_second_moment(self, nb: Neighbours):
        """S_i = sum_j W_ij r_ij^2 over fluid, wall and dummy neighbours (Laplacian radius), (Nf,) [m^2]:
        :func:`solver.operators.second_moment` over both ends of the fluid pairs and the boundary pairs."""
        nf = self.nf
        g, gb = nb.ff, nb.fb
        t = self._w(g, "laplacian") * g.r * g.r
        return (np.bincount(g.i, t, minlength=nf) + np.bincount(g.j, t, minlength=nf)
                + np.bincount(gb.i, self._w(gb, "laplacian") * gb.r * gb.r, minlength=nf))

    def laplacian_first_moment(self, nb: Neighbours):
        """M_i = sum_j W_ij (r_j - r_i) over each fluid particle's fluid and wall neighbours (Laplacian radius), (Nf, D):
        :func:`solver.operators.first_moment` over both ends of the fluid pairs and the fluid-wall pairs."""
        nf, d, k = self.nf, self.dim, nb.n_fw
        g, gb = nb.ff, nb.fb
        w, wb = self._w(g, "laplacian"), self._w(gb, "laplacian")[:k]
        out = np.empty((nf, d))
        for c in range(d):
            t = w * g.rij[:, c]
            out[:, c] = (np.bincount(g.i, t, minlength=nf) - np.bincount(g.j, t, minlength=nf)
                         + np.bincount(gb.i[:k], wb * gb.rij[:k, c], minlength=nf))
        return out

    def wall_moment(self, nb: Neighbours):
        """sum_j W_ij (r_w - r_j) over each wall particle's fluid and wall neighbours (Laplacian radius) [m], (Nw, D).

        The wall-wall part is static (set up once); the fluid part changes each step.
        """
        nw, k = self.nw, nb.n_fw
        wb = self._w(nb.fb, "laplacian")[:k]
        out = np.empty((nw, self.dim))
        for c in range(self.dim):
            out[:, c] = self.wall_static_moment[:, c] + np.bincount(nb.fb.j[:k], wb * nb.fb.rij[:k, c], minlength=nw)
        return out

    def dirichlet_coupling(self, nb: Neighbours, keep, p_fluid):
        """c sum_j W_ij P_j over the fixed (not kept) fluid neighbours j of each kept fluid or wall row, (Nf + Nw,).

        The right-hand side's share of Dirichlet values P_j != 0 (solver.surface.SURFACE_PRESSURES):
        the matrix of :meth:`ppe_matrix` keeps no entry between a kept and a fixed row.
        """
        nf, nw, k = self.nf, self.nw, nb.n_fw
        c = 2.0 * self.dim / (self.s.n0["laplacian"] * self.s.lambda0["laplacian"])
        keep = np.asarray(keep, bool)
        v = np.where(keep[:nf], 0.0, p_fluid)
        w, wb = self._w(nb.ff, "laplacian"), self._w(nb.fb, "laplacian")[:k]
        i, j, bi, bj = nb.ff.i, nb.ff.j, nb.fb.i[:k], nb.fb.j[:k]
        out_f = np.bincount(i, w * v.take(j), minlength=nf) + np.bincount(j, w * v.take(i), minlength=nf)
        out_w = np.bincount(bj, wb * v.take(bi), minlength=nw)
        return c * np.concatenate([out_f, out_w]) * keep

    def ppe_matrix(self, nb: Neighbours, keep, compressibility: float = 0.0):
        """The PPE matrix A = -<lap> (eq. 5) over fluid + wall unknowns, as CSR.

        Rows of particles not in ``keep`` (free surface, dry walls) become
        identity rows with zero off-diagonals, so A stays symmetric positive
        definite; kept rows have A_ii = c sum_j W_ij over all PPE neighbours
        (so a Dirichlet neighbour adds to the diagonal only) and A_ij = -c W_ij,
        c = 2D / (n0 lambda0); kept fluid rows add ``compressibility`` to the
        diagonal (a number, or one per fluid row).  Only non-zero entries are stored: each row holds
        its diagonal, then its pairs in pair-list order (columns unsorted).
        """
        nf, nw, k = self.nf, self.nw, nb.n_fw
        size = nf + nw
        c = 2.0 * self.dim / (self.s.n0["laplacian"] * self.s.lambda0["laplacian"])
        i = np.concatenate([nb.ff.i, nb.fb.i[:k], self.ww_i + nf])
        j = np.concatenate([nb.ff.j, nb.fb.j[:k] + nf, self.ww_j + nf])
        w = np.concatenate([self._w(nb.ff, "laplacian"), self._w(nb.fb, "laplacian")[:k], self.ww_w])
        keep = np.asarray(keep, bool)
        diag = c * (np.bincount(i, w, minlength=size) + np.bincount(j, w, minlength=size))
        diag = np.where(keep, diag, 1.0)
        if np.any(compressibility):
            diag[:nf] += compressibility * keep[:nf]
        stored = np.flatnonzero(keep.take(i) & keep.take(j) & (w > 0.0))
        i, j, off = i.take(stored), j.take(stored), (-c) * w.take(stored)
        rows = np.concatenate([self._diag_index, i, j])
        cols = np.concatenate([self._diag_index, j, i])
        data = np.concatenate([diag, off, off])
        return _csr(size, rows, cols, data), diag

    def pcg(self, a, b, x0, diag, tol: float, maxiter: int):
        """Jacobi-preconditioned conjugate gradients; returns (x, iterations, relative residual).

        The same algorithm as :func:`jacobi_pcg`, with SciPy's CSR kernel called
        directly and every vector update done in place (no temporaries): at
        ~1 k unknowns the Python overhead per iteration is what costs.
        """
        if _csr_matvec is None:
            return jacobi_pcg(np, lambda v: a @ v, b, x0, diag, tol, maxiter)
        n = a.shape[0]
        indptr, indices, data = a.indptr, a.indices, a.data
        dot, axpy = _ddot, _daxpy
        bnorm = float(np.sqrt(dot(b, b)))
        if bnorm == 0.0:
            return np.zeros_like(b), 0, 0.0
        inv = 1.0 / diag
        x = np.array(x0, dtype=np.float64)
        r = b.astype(np.float64, copy=True)
        ap = np.zeros(n)
        _csr_matvec(n, n, indptr, indices, data, x, ap)
        r -= ap
        z = inv * r
        p = z.copy()
        rz = dot(r, z)
        stop = (tol * bnorm) ** 2
        rr = dot(r, r)
        k = 0
        while rr > stop and k < maxiter:
            ap.fill(0.0)
            _csr_matvec(n, n, indptr, indices, data, p, ap)
            alpha = rz / dot(p, ap)
            axpy(p, x, a=alpha)
            axpy(ap, r, a=-alpha)
            rr = dot(r, r)
            k += 1
            if rr <= stop:
                break
            np.multiply(inv, r, out=z)
            rz_new = dot(r, z)
            p *= rz_new / rz
            p += z
            rz = rz_new
        return x, k, float(np.sqrt(rr)) / bnorm

    def correction_matrix(self, nb: Neighbours):
        """C_i of the corrected gradient models (:func:`solver.operators.correction_matrix`), shape (Nf, D, D).

        The moment matrix over fluid, wall and dummy neighbours within the gradient's radius, one
        entry at a time; computed once per step (cached on ``nb``).
        """
        if "correction" not in nb.cache:
            nf, d, n0 = self.nf, self.dim, self.s.n0["gradient"]
            e = self._weighted_directions(nb.ff, "gradient", 2)
            eb = self._weighted_directions(nb.fb, "gradient", 2)
            m = np.empty((nf, d, d))
            for k in range(d):
                for l in range(k, d):
                    t, tb = e[k] * nb.ff.rij[:, l], eb[k] * nb.fb.rij[:, l]
                    m[:, k, l] = m[:, l, k] = (np.bincount(nb.ff.i, t, minlength=nf) + np.bincount(nb.ff.j, t, minlength=nf)
                                               + np.bincount(nb.fb.i, tb, minlength=nf))
            nb.cache["correction"] = ops.correction_matrix(np, (d / n0) * m, CORRECTION_MIN_DET)
        return nb.cache["correction"]

    def pressure_gradient(self, nb: Neighbours, p_fw, p_dummy, model: str = "symmetric", repulsion: float = 1.0,
                          wall_repulsion: str = "full"):
        """<grad P> of fluid particles [Pa/m] and the part of it due to boundary neighbours, summed.

        ``p_fw`` are the pressures of fluid and wall particles, ``p_dummy`` of
        the dummies (already clamped if so configured).  ``model`` names one of
        :data:`solver.gradients.GRADIENT_MODELS` (the pair's pressure term and
        whether the corrective matrix applies); ``repulsion`` is the weight eps of
        ``corrected_min_pressure``.  The second value, times the
        particle volume, is the liquid's pressure force on the tank: in every
        model the eq. 4 pair terms between fluid and boundary particles,
        sum (P_i + P_j) r_ij W / r^2 (for ``symmetric`` the exact reaction of
        what the walls do to the liquid; for the others the same consistent
        estimate of the integral of P n over the wetted wall).  ``wall_repulsion`` 'normal' (the min-difference
        models): each fluid-boundary pair's P_b - P^_i, split into P_b - P_i and the repulsion P_i - P^_i (times
        eps in ``corrected_min_pressure``), the repulsion along the boundary particle's normal.
        """
        spec = GRADIENT_MODELS[model]
        normal_walls = wall_repulsion_along_normal(model, wall_repulsion, self.s.boundary_normals is not None)
        nf, d, n0 = self.nf, self.dim, self.s.n0["gradient"]
        i, j, bi, bj = nb.ff.i, nb.ff.j, nb.fb.i, nb.fb.j
        e = self._weighted_directions(nb.ff, "gradient", 2)
        eb = self._weighted_directions(nb.fb, "gradient", 2)
        p_b = np.concatenate([p_fw[nf:], p_dummy])
        p_i, p_j, p_bi, p_bj = p_fw.take(i), p_fw.take(j), p_fw.take(bi), p_b.take(bj)
        s_wall = p_bi + p_bj
        if spec.pressure_term == "sum":
            s_i = s_j = p_i + p_j
            s_b = s_wall
        elif spec.pressure_term == "difference":
            s_i = p_j - p_i
            s_j = -s_i
            s_b = p_bj - p_bi
        else:
            w, wb = self._w(nb.ff, "gradient"), self._w(nb.fb, "gradient")
            p_min = ops.neighbourhood_min(np, p_fw[:nf], i, j, w > 0, p_j, p_i, bi, wb > 0, p_bj)
            s_i, s_j, s_b = p_j - p_min.take(i), p_i - p_min.take(j), p_bj - p_min.take(bi)
            if spec.corrected and repulsion != 1.0:   # P_j - P_i + eps (P_i - P^_i)
                s_i = s_i * repulsion + (1.0 - repulsion) * (p_j - p_i)
                s_j = s_j * repulsion + (1.0 - repulsion) * (p_i - p_j)
                s_b = s_b * repulsion + (1.0 - repulsion) * (p_bj - p_bi)
        eb_rep, s_rep = None, None
        if normal_walls:   # s_b = (P_b - P_i) + eps (P_i - P^_i): the second part along n_b
            s_b, s_rep = p_bj - p_bi, s_b - (p_bj - p_bi)
            n_b = self.s.boundary_normals.take(bj, axis=0)
            e_n = sum(eb[k] * n_b[:, k] for k in range(d))
            eb_rep = [e_n * n_b[:, k] for k in range(d)]
        g = np.empty((nf, d))
        wall = np.empty(d)
        for k in range(d):
            g[:, k] = (np.bincount(i, s_i * e[k], minlength=nf) - np.bincount(j, s_j * e[k], minlength=nf)
                       + np.bincount(bi, s_b * eb[k], minlength=nf))
            if eb_rep is not None:
                g[:, k] += np.bincount(bi, s_rep * eb_rep[k], minlength=nf)
            wall[k] = np.dot(s_wall, eb[k])
        if spec.corrected:
            g = np.einsum("nkl,nl->nk", self.correction_matrix(nb), g)
        return (d / n0) * g, (d / n0) * wall

    def shifting_vectors(self, nb: Neighbours):
        """<grad 1>_i [1/m] (gradient radius) and the F-vector F_i [-] (number-density radius, eq. 8), each (Nf, D).

        What particle shifting needs (:func:`solver.operators.shifting_displacement`): the direction
        in which particles crowd, and the free surface's outward normal F/|F|.
        """
        nf, d = self.nf, self.dim
        g = np.empty((nf, d))
        f = np.empty((nf, d))
        for out, op, power in ((g, "gradient", 2), (f, "number_density", 1)):
            e = self._weighted_directions(nb.ff, op, power)
            eb = self._weighted_directions(nb.fb, op, power)
            for k in range(d):
                out[:, k] = (np.bincount(nb.ff.i, e[k], minlength=nf) - np.bincount(nb.ff.j, e[k], minlength=nf)
                             + np.bincount(nb.fb.i, eb[k], minlength=nf))
        return (d / self.s.n0["gradient"]) * g, -(d / self.s.n0["number_density"]) * f

    def collision(self, nb: Neighbours, vel, distance: float, restitution: float):
        """Velocity change of the collision model (Lee et al. 2011) for pairs closer than ``distance`` [m].

        Approaching pairs lose (1 + e) of their normal relative velocity,
        shared equally between two fluid particles; wall and dummy particles
        are fixed (infinite mass).  Returns dv (Nf, D) and the impulse rate the
        walls take, which the caller turns into a force.
        """
        nf = self.nf
        dv = np.zeros_like(vel)
        wall_impulse = np.zeros(self.dim)
        g = nb.ff
        m = g.r < distance
        if m.any():
            i, j, e = g.i[m], g.j[m], g.rij[m] / g.r[m, None]
            vn = _rowdot(_rows(vel, j) - _rows(vel, i), e)
            hit = vn < 0
            imp = (0.5 * (1.0 + restitution) * vn * hit)[:, None] * e
            dv += ops.scatter_add(np, i, imp, nf) - ops.scatter_add(np, j, imp, nf)
        g = nb.fb
        m = g.r < distance
        if m.any():
            i, e = g.i[m], g.rij[m] / g.r[m, None]
            vn = -_rowdot(_rows(vel, i), e)
            imp = ((1.0 + restitution) * vn * (vn < 0))[:, None] * e
            dv += ops.scatter_add(np, i, imp, nf)
            wall_impulse = -imp.sum(axis=0)
        return dv, wall_impulse

