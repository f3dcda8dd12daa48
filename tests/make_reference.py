"""Writes the 2D reference case's force series (jobs/kobayashi_2d.toml at 1.2 Hz, 2 s, the solver's defaults,
NumPy backend) for test_reference_case_is_unchanged.

A particle run amplifies rounding: the same code on another CPU or library build (another SIMD width in
NumPy's sums, another BLAS kernel) agrees with the stored series to 1e-10 for the first 25 ms, then parts
(:func:`rounding_fingerprint` tells such builds apart).  So two kinds of file:

* ``reference_2d_1.2hz.npz``, the canonical series, written at the last deliberate change of the physics;
  every machine compares its first 25 ms with it;
* ``reference_2d_1.2hz-<fingerprint>.npz``, the same code's series on one rounding environment, compared
  bit for bit over the 2 s where the fingerprint matches.

    python tests/make_reference.py              # this machine's file (only when the physics is unchanged:
                                                # check first that the canonical 25 ms agree)
    python tests/make_reference.py --canonical  # a deliberate change of the physics (say which in the
                                                # commit); removes every machine's file
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
REFERENCE = DATA / "reference_2d_1.2hz.npz"
EARLY_WINDOW = 0.015     # [s] the part of the series that agrees to rounding on every machine: on a second
# machine (NumPy 2.4.6, 2026-12-22) the force agrees to 7e-12 of its scale up to 15 ms and 4e-10 at 20 ms, and a
# discrete event (a particle crossing a threshold) between 20 and 25 ms amplifies that to 5e-8


def rounding_fingerprint() -> str:
    """A short hash of what decides the solver's rounding here: NumPy and SciPy versions, NumPy's enabled
    CPU features, and the bits of a few long reductions (NumPy sum and dot, BLAS ddot)."""
    import scipy
    from scipy.linalg.blas import ddot
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:     # NumPy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as features
    rng = np.random.default_rng(0)
    x, y = rng.standard_normal(100_003), rng.standard_normal(100_003)
    probes = (float(np.sum(x)), float(x @ y), float(ddot(x, y)), float(np.linalg.norm(x)), float(np.sum(x * y)))
    text = "|".join([np.__version__, scipy.__version__, ",".join(sorted(k for k, v in features.items() if v)),
                     *(p.hex() for p in probes)])
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def machine_reference(fingerprint: str | None = None) -> Path:
    return DATA / f"reference_2d_1.2hz-{fingerprint or rounding_fingerprint()}.npz"


def reference_series() -> dict:
    from solver import Simulation, config_from_dict, make_backend, run
    cfg = config_from_dict({"tank": {"shape": "horizontal_cylinder", "diameter": 0.47, "length": 0.94, "fill": 0.5},
                            "excitation": {"amplitude": 0.015, "frequency": 1.2},
                            "numerics": {"dimension": 2, "spacing": 0.01, "dt": 5e-4, "t_end": 2.0},
                            "output": {"interval": 0.005}})
    a = run(Simulation(cfg, make_backend("numpy", quiet=True))).arrays()
    return {k: a[k] for k in ("time", "force", "force_momentum", "cg_iterations", "probe_pressure")}


if __name__ == "__main__":
    DATA.mkdir(exist_ok=True)
    series = reference_series()
    if "--canonical" in sys.argv[1:]:
        for old in DATA.glob("reference_2d_1.2hz-*.npz"):
            old.unlink()
        path = REFERENCE
    else:
        path = machine_reference()
    np.savez_compressed(path, **series)
    print(f"wrote {path}")
