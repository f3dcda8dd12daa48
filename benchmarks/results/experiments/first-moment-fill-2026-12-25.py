# (Experiment record, 2026-12-25, thirteenth session: a prototype, loaded with PATCHES=first-moment-fill-2026-12-25.py.)
"""Prototype: the PPE's fluid rows made exact for the hydrostatic field where the free surface cuts the kernel off.

On a neighbourhood with first moment M_i = sum_j W_ij (r_j - r_i) != 0 (the Laplacian's neighbours: fluid and wall),
eq. 5's c sum_j W_ij (P_j - P_i) of a linear field reads c grad P . M_i, not 0.  Near the free surface M_i points
into the liquid and is a large share of a spacing times n0, so the truncated Laplacian of the hydrostatic field
is c rho b . M_i ~ rho g / l0, a first-order error that the liquid can balance only by compressing.  The rows here
take that part out: c sum_j W_ij (P_i - P_j) = b_i - c rho b_i . M_i, with b the body force of the step (gravity and
the frame's acceleration), i.e. the Laplacian of P minus its hydrostatic linear part.  The twelfth-session note of
docs/accuracy.md's 'first-moment term' tried it on every row, in the cancellation regime.  FM_LIMIT (default 0.97)
keeps it to the rows with n* < FM_LIMIT n_ref (0: every fluid row); FM_WEIGHT (default 1) scales it.
FM_GRADIENT: 'body' (default) takes grad P = rho b, the hydrostatic gradient of the step's body force;
'previous' the previous step's pressure gradient (the step's gradient model at eps = 0, from P^n), which holds the
dynamic part rho (b - Du/Dt) as well (the first step takes rho b).
NumPy backend only (the pair arrays)."""
import os

import numpy as np

import solver.simulation as S

LIMIT = float(os.environ.get("FM_LIMIT", "0.97"))
WEIGHT = float(os.environ.get("FM_WEIGHT", "1.0"))
GRADIENT = os.environ.get("FM_GRADIENT", "body")
_orig_init = S.Simulation.__init__
_orig_div = S.source_divergence
_captured = {}


def source_divergence(backend, nb, u_star, body, body_w, dt, walls, wall_velocity):
    _captured["nb"], _captured["body"] = nb, body
    return _orig_div(backend, nb, u_star, body, body_w, dt, walls, wall_velocity)


S.source_divergence = source_divergence


def first_moment(be, nb):
    """M_i = sum_j W_ij (r_j - r_i) over each fluid particle's fluid and wall neighbours (Laplacian radius), (Nf, D)."""
    nf, k = be.nf, nb.n_fw
    w, wb = be._w(nb.ff, "laplacian"), be._w(nb.fb, "laplacian")[:k]
    out = np.empty((nf, be.dim))
    for c in range(be.dim):
        t = w * nb.ff.rij[:, c]
        out[:, c] = (np.bincount(nb.ff.i, t, minlength=nf) - np.bincount(nb.ff.j, t, minlength=nf)
                     + np.bincount(nb.fb.i[:k], wb * nb.fb.rij[:k, c], minlength=nf))
    return out


def __init__(self, cfg, backend):
    _orig_init(self, cfg, backend)
    sim, src = self, self.source
    be = self.backend
    grad_orig = be.pressure_gradient
    state = {"grad": None}

    def pressure_gradient(nb, p, p_dummy, model, eps, wall_repulsion):
        out = grad_orig(nb, p, p_dummy, model, eps, wall_repulsion)
        state["grad"] = out[0] if eps == 0.0 else grad_orig(nb, p, p_dummy, model, 0.0, wall_repulsion)[0]
        return out

    if GRADIENT == "previous":
        be.pressure_gradient = pressure_gradient

    def source(div, n_star, n_ref, rho, dt, gamma):
        b = src(div, n_star, n_ref, rho, dt, gamma)
        be, nb, body, nf = sim.backend, _captured["nb"], _captured["body"], sim.nf
        c = be.laplacian_coefficient()
        m = first_moment(be, nb)
        bf = body if body.ndim == 1 else body[:nf]
        if GRADIENT == "previous" and state["grad"] is not None:
            corr = WEIGHT * c * np.sum(m * state["grad"], axis=1)
        else:
            corr = WEIGHT * c * rho * np.sum(m * bf, axis=1)
        if LIMIT > 0:
            # the step's own n* (the source's may hold n_ref in the near-surface rows: density_term_limit)
            corr = corr * sim.near_surface_rows(be.number_density(nb)[:nf], LIMIT)
        if sim.cfg.numerics.laplacian_normalisation == "local":
            # the step scales the fluid rows' source by S_i / (lambda0 n0) after this; the correction is the
            # matrix's own (eq. 5's coefficient), so it goes in unscaled
            corr = corr / (be.laplacian_second_moment(nb) * (c / (2.0 * sim.dim)))
        b = b.copy()
        b[:nf] -= corr
        return b

    self.source = source


S.Simulation.__init__ = __init__
