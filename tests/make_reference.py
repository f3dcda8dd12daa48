"""Writes tests/data/reference_2d_1.2hz.npz: the 2D reference case (jobs/kobayashi_2d.toml at 1.2 Hz, 2 s,
the solver's defaults) on the NumPy backend, for test_reference_case_is_unchanged.

Regenerate it only for a deliberate change of the physics (say which in the commit):
    python tests/make_reference.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "reference_2d_1.2hz.npz"


def reference_series() -> dict:
    from solver import Simulation, config_from_dict, make_backend, run
    cfg = config_from_dict({"tank": {"shape": "horizontal_cylinder", "diameter": 0.47, "length": 0.94, "fill": 0.5},
                            "excitation": {"amplitude": 0.015, "frequency": 1.2},
                            "numerics": {"dimension": 2, "spacing": 0.01, "dt": 5e-4, "t_end": 2.0},
                            "output": {"interval": 0.005}})
    a = run(Simulation(cfg, make_backend("numpy", quiet=True))).arrays()
    return {k: a[k] for k in ("time", "force", "force_momentum", "cg_iterations", "probe_pressure")}


if __name__ == "__main__":
    REFERENCE.parent.mkdir(exist_ok=True)
    np.savez_compressed(REFERENCE, **reference_series())
    print(f"wrote {REFERENCE}")
