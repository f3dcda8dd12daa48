# (Experiment record, 2026-12-25, tenth session: a prototype, not kept; loaded with PATCHES=reference-split-2026-12-25.py
# by decay-box-2026-12-25.py.)
"""Prototype: numerics.density_reference = 'relaxed' split into its two uses, to tell which one moves the 3D free
decay's f1 (the 3D box at W = 0.2 m, l0 = 0.01: +1.69 % relaxed, +1.18 % lattice).  Run with
density_reference = 'relaxed'; REFERENCE_SPLIT = 'source_relaxed' puts the fluid rows' thresholds (free surface,
surface blend, shifting's limit, the volume diagnostic) back on the lattice's n0 and keeps the PPE source's
reference relaxed; 'thresholds_relaxed' keeps the thresholds relaxed and puts every PPE row's source reference
(fluid and wall) on n0."""
import os

import numpy as np

import solver.simulation as S

SPLIT = os.environ["REFERENCE_SPLIT"]
_orig_init = S.Simulation.__init__


def __init__(self, cfg, backend):
    _orig_init(self, cfg, backend)
    n0 = self.n0["number_density"]
    if SPLIT == "source_relaxed":
        self.n_reference_fluid = n0
    elif SPLIT == "thresholds_relaxed":
        self.n_reference = backend.asarray(np.full(self.nf + self.nw, n0))
    else:
        raise SystemExit(f"unknown REFERENCE_SPLIT {SPLIT!r}")


S.Simulation.__init__ = __init__
