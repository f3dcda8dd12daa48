# (Experiment record, 2026-12-24, seventh session: a prototype, not kept; loaded by forced-step-records-2026-12-24.py with
# PATCHES=geometry-current-2026-12-24.py.  patch_divn, the same for the PPE source's divergence alone, became
# numerics.divergence_positions = "current".)
"""Prototype: every operator of the step on the pair geometry at r^n (eq. 7 as written: n^k, div u* at the particles'
positions), instead of at the predictor's r* = r^n + dt u*."""
import solver.simulation as S
_orig_step = S.Simulation.step
def step(self):
    be = self.backend
    orig_pairs = be.pairs
    me = self
    def pairs(nbrs, pos):
        return orig_pairs(nbrs, me.pos)
    be.pairs = pairs
    try:
        return _orig_step(self)
    finally:
        be.pairs = orig_pairs
S.Simulation.step = step
