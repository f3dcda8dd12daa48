# (Experiment record, 2026-12-25, twelfth session: a prototype, loaded with PATCHES=zero-pressure-fill-near-surface-2026-12-25.py.)
"""Prototype: numerics.zero_pressure_fill's virtual P = 0 neighbours only in the fluid rows with n* < ZPF_LIMIT n_ref
(default 0.97), the rows the free surface cuts short.  As built, every kept row with n* < n_ref gets them, and in a
disordered liquid about half the interior rows lack a per cent or so of n_ref by the arrangement alone: their
virtual neighbours at P = 0 pull the interior pressure down, which would be why the wall force at rest reads
-0.6 to -0.75 % with zero_pressure_fill = 3 (quick mode, twelfth session).  Both backends' arrays."""
import os

import solver.simulation as S

LIMIT = float(os.environ.get("ZPF_LIMIT", "0.97"))
_orig = S.Simulation.zero_pressure_fill_diagonal


def zero_pressure_fill_diagonal(self, n_star_fluid, keep_fluid):
    near = n_star_fluid < LIMIT * self.n_reference_fluid
    return _orig(self, n_star_fluid, keep_fluid) * near


S.Simulation.zero_pressure_fill_diagonal = zero_pressure_fill_diagonal
