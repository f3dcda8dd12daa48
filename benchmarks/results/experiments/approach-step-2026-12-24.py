"""(Experiment record, 2026-12-24, sixth session.)  An adaptive step set by how fast close pairs approach.

At l0 = 0.0025 the halved step (dt = 0.05 l0) takes the reference case's noise from 17.3 to 11.8 % (docs/accuracy.md,
"The collision model's reach is a stability margin"), and the collision model's pairs are caught in the step they
enter its reach, at about 0.09 l0 a step.  This prototype keeps dt = 0.1 l0 but cuts the step wherever a fluid pair
closer than REACH l0 approaches faster than FRACTION l0 a step:  dt = min(the adaptive step, FRACTION l0 / a_max),
a_max = max over fluid pairs with r < REACH l0 of max(0, -(v_j - v_i) . e_ij), from the positions and velocities at
the step's start (a k-d tree per step; its cost is the prototype's, not the rule's).  NumPy only, patched into
solver.simulation.Simulation.time_step at run time; not part of the solver.
Run from the repository root:
    python benchmarks/results/experiments/approach-step-2026-12-24.py OUT SEED [FRACTION [REACH]]
(the 2D reference case, 1.2 Hz, l0 = 0.0025, dt = 2.5e-4 s, 5 s, 1-ms output; prints the share of cut steps), then
    python -m benchmarks.noise --sweeps OUT ... --t-to 5.0
"""
import json
import os
import sys

from sweepmps.cli import one_blas_thread

os.environ.update(one_blas_thread(os.environ))   # as `sweepmps run`, before NumPy loads

import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from solver import simulation  # noqa: E402

FRACTION = float(sys.argv[3]) if len(sys.argv) > 3 else 0.05
REACH = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
_adaptive = simulation.Simulation.time_step
COUNT = {"steps": 0, "cut": 0, "dt_sum": 0.0}


def approach_step(self) -> float:
    dt = _adaptive(self)
    nf, l0 = self.nf, self.l0
    pos, vel = np.asarray(self.pos[:nf]), np.asarray(self.vel[:nf])
    pairs = cKDTree(pos).query_pairs(REACH * l0, output_type="ndarray")
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        rij = pos[j] - pos[i]
        e = rij / np.sqrt((rij * rij).sum(1))[:, None]
        a = float(np.max(-((vel[j] - vel[i]) * e).sum(1)))
        if a > 0 and FRACTION * l0 / a < dt:
            dt = FRACTION * l0 / a
            COUNT["cut"] += 1
    COUNT["steps"] += 1
    COUNT["dt_sum"] += dt
    return dt


simulation.Simulation.time_step = approach_step

if __name__ == "__main__":
    import sweepmps

    out, seed = sys.argv[1], int(sys.argv[2])
    sweepmps.run("jobs/kobayashi_2d.toml", out=out, backend="numpy", overrides={
        "excitation.frequency": [1.2], "numerics.spacing": 0.0025, "numerics.dt": 2.5e-4, "numerics.t_end": 5.0,
        "numerics.seed": seed, "output.interval": 0.001, "output.checkpoint_interval": 0.25})
    print(json.dumps({"fraction": FRACTION, "reach": REACH, **COUNT,
                      "cut_share": COUNT["cut"] / max(COUNT["steps"], 1),
                      "mean_dt": COUNT["dt_sum"] / max(COUNT["steps"], 1)}))
