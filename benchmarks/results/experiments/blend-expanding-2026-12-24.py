# (Experiment record, 2026-12-24, seventh session: a prototype, not kept; loaded by forced-step-records-2026-12-24.py
# with PATCHES=blend-expanding-2026-12-24.py.)
"""Prototype: the surface blend's penalty only on rows that are not being compressed (div u* >= 0)."""
import os
import solver.simulation as S, solver.surface as SU
_orig_div, _orig_w = S.source_divergence, SU.surface_blend_weight
_state = {}
MODE = os.environ.get("BLEND_PATCH", "expanding")
def source_divergence(*a, **k):
    d = _orig_div(*a, **k); _state["div"] = d; return d
def surface_blend_weight(xp, n_star, n0, beta, blend):
    s = _orig_w(xp, n_star, n0, beta, blend)
    d = _state["div"][:len(s)]
    if MODE == "expanding":
        return s * (d >= 0)
    return s
S.source_divergence = source_divergence
SU.surface_blend_weight = surface_blend_weight
