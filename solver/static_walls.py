"""The walls' static part, shared by every backend: what involves only wall and dummy particles.

Wall and dummy particles never move (the tank's frame), so the wall particles' number density
from their wall and dummy neighbours, the wall-wall entries of the PPE matrix and the wall-wall
part of :meth:`solver.protocol.Backend.wall_moment` are computed once, on the host, here; no
backend evaluates a wall-wall pair per step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .kernels import KERNELS
from .protocol import StaticSetup


@dataclass(frozen=True)
class StaticWalls:
    density: np.ndarray      # (Nw,) n of each wall particle from walls and dummies (+ the layout's offset) [-]
    ww_i: np.ndarray         # wall-wall pairs within the Laplacian radius with W > 0 (each unordered pair once)
    ww_j: np.ndarray
    ww_w: np.ndarray         # their Laplacian weight W [-]
    moment: np.ndarray       # (Nw, D) sum_j W_ij (r_w - r_j) over wall neighbours [m]


def host_dtype(precision: str) -> np.dtype:
    """The floating dtype of host-side particle arrays for ``numerics.precision``."""
    return np.dtype("float64" if precision in ("float64", "mixed") else "float32")


def static_walls(s: StaticSetup, tree: cKDTree | None = None) -> StaticWalls:
    """The static wall quantities of a case (``tree``: a k-d tree of the boundary positions, if at hand)."""
    nf, nw = s.n_fluid, s.n_wall
    bpos = np.asarray(s.positions[nf:], dtype=host_dtype(s.precision))
    kernel = KERNELS[s.kernel]
    tree = cKDTree(bpos) if tree is None else tree
    pairs = tree.query_pairs(max(s.radii.values()), output_type="ndarray")
    a, b = pairs[:, 0], pairs[:, 1]
    keep = (a < nw) | (b < nw)
    a, b = a[keep], b[keep]
    r = np.linalg.norm(bpos[b] - bpos[a], axis=1)
    w_n = kernel(r, s.radii["number_density"])
    # number density of wall particles from their static neighbours (both ends when both are walls)
    n_static = np.zeros(nw)
    np.add.at(n_static, a[a < nw], w_n[a < nw])
    np.add.at(n_static, b[b < nw], w_n[b < nw])
    if s.wall_density_offset is not None:   # a wall layout off the lattice (solver.simulation)
        n_static = n_static + s.wall_density_offset
    both = (a < nw) & (b < nw)
    w_l = kernel(r[both], s.radii["laplacian"])
    nz = w_l > 0
    ww_i, ww_j, ww_w = a[both][nz].astype(np.int32), b[both][nz].astype(np.int32), w_l[nz]
    d_ww = bpos[ww_i] - bpos[ww_j]   # r_a - r_b of pair (a, b)
    moment = np.zeros((nw, s.dimension))
    for c in range(s.dimension):
        moment[:, c] = (np.bincount(ww_i, ww_w * d_ww[:, c], minlength=nw)
                        - np.bincount(ww_j, ww_w * d_ww[:, c], minlength=nw))
    return StaticWalls(n_static, ww_i, ww_j, ww_w, moment)
