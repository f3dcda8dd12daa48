# (Experiment record, 2026-12-25, eleventh session: a prototype, loaded with PATCHES=surface-pressure-uniform-2026-12-25.py.)
"""Prototype: numerics.surface_pressure = 'half_cell_uniform', the half-cell value without its normal,
P_s = rho |b| l0 / 2 on every surface particle, to tell whether the half-cell pressure's feed into a free decay
(docs/accuracy.md, 'The operators' look-ahead damps at omega dt / 2') comes through the F-vector normal it is set
from, or through the value itself as the surface set changes."""
import solver.surface as surface


@surface.register_surface_pressure("half_cell_uniform")
def half_cell_uniform_surface_pressure(xp, f_vec, body, density, l0):
    size = xp.sqrt(xp.sum(body * body, axis=-1))
    return density * size * (0.5 * l0) * xp.ones(f_vec.shape[0])
