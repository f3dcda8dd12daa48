# (Experiment record, 2026-12-25, thirteenth session: a prototype, loaded with PATCHES=zero-pressure-fill-previous-2026-12-25.py.)
"""Prototype: numerics.zero_pressure_fill's virtual neighbours at the particle's own previous pressure P^n instead of 0.

zero_pressure_fill adds c theta (n_ref - n*_i) P_i to a near-surface row's diagonal: virtual neighbours at P = 0,
which at rest pull the row below the hydrostatic pressure, so that the 3D liquid compresses to carry its weight
(docs/accuracy.md).  Here the same neighbours stand at P^n_i: the source gains c theta (n_ref - n*_i) P^n_i, so the
term is a penalty theta (n_ref - n*_i) (P_i - P^n_i) that vanishes at rest and acts on the pressure's change only.
Use with numerics.zero_pressure_fill > 0 (and its limit).  NumPy backend only."""
import solver.simulation as S

_orig_init = S.Simulation.__init__
_orig_div = S.source_divergence
_captured = {}


def source_divergence(backend, nb, u_star, body, body_w, dt, walls, wall_velocity):
    _captured["nb"] = nb
    return _orig_div(backend, nb, u_star, body, body_w, dt, walls, wall_velocity)


S.source_divergence = source_divergence


def __init__(self, cfg, backend):
    _orig_init(self, cfg, backend)
    sim, src = self, self.source

    def source(div, n_star, n_ref, rho, dt, gamma):
        b = src(div, n_star, n_ref, rho, dt, gamma).copy()
        be, nb, nf = sim.backend, _captured["nb"], sim.nf
        ones = sim.xp.ones(nf)
        term = sim.zero_pressure_fill_diagonal(be.number_density(nb)[:nf], ones) * sim.pressure[:nf]
        if sim.cfg.numerics.laplacian_normalisation == "local":
            c = be.laplacian_coefficient()
            term = term / (be.laplacian_second_moment(nb) * (c / (2.0 * sim.dim)))
        b[:nf] += term
        return b

    self.source = source


S.Simulation.__init__ = __init__
