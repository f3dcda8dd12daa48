"""(Experiment helper, 2026-12-24, seventh session.)  The 2D reference case of the experiment scripts (half-full
cylinder, A = 15 mm, 1.2 Hz, dt = 0.1 l0, samples every 5 ms, NumPy with one BLAS thread as ``sweepmps run``) from
their shared command line  L0 SEED T_END OUT ["{numerics overrides}"] [further arguments].  Import it before NumPy
(a script in this folder finds it on its own path) and, where prototypes patch the solver, after them."""
import importlib.util
import json
import os
import sys

from sweepmps.cli import one_blas_thread

os.environ.update(one_blas_thread(os.environ))   # as `sweepmps run`, before NumPy loads


def load_patches(names: str) -> None:
    """Load the prototype files named (space-separated, in this folder) that patch the solver at run time."""
    here = os.path.dirname(os.path.abspath(__file__))
    for name in names.split():
        spec = importlib.util.spec_from_file_location(name.replace("-", "_").removesuffix(".py"), os.path.join(here, name))
        spec.loader.exec_module(importlib.util.module_from_spec(spec))


def reference_simulation(argv=None):
    """(the Simulation, l0, seed, t_end, out, the overrides, the further arguments) from the command line."""
    from solver import Simulation, config_from_dict, make_backend
    a = sys.argv[1:] if argv is None else argv
    l0, seed, t_end, out = float(a[0]), int(a[1]), float(a[2]), a[3]
    extra = json.loads(a[4]) if len(a) > 4 else {}
    cfg = config_from_dict({"excitation": {"amplitude": 0.015, "frequency": 1.2},
                            "numerics": {"dimension": 2, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed,
                                         **extra},
                            "output": {"interval": 0.005}})
    return Simulation(cfg, make_backend("numpy")), l0, seed, t_end, out, extra, a[5:]


def yawing_box_config(spacing, seed, probes, t_end=5.0, omega=5.0, half_width=0.1, extra=None):
    """(Eighth session.)  The configuration of tests/test_motion.py's yawing box (a square box 2 a wide, half of its
    0.2 m filled, 3D, yawing at omega [rad/s] from rest, dt = 0.1 l0) at ``spacing``, with ``probes`` [m]; the motion
    file goes to a temporary folder."""
    import tempfile

    import numpy as np

    from solver import config_from_dict
    f = os.path.join(tempfile.mkdtemp(), "yaw.csv")
    with open(f, "w") as fh:
        for t in np.arange(0, t_end + 0.5, 0.05):      # the test's rows, digit for digit
            fh.write(f"{round(t, 3)},0,0,0,0,0,{omega * t}\n")
    return config_from_dict({"tank": {"shape": "box", "length": 2 * half_width, "width": 2 * half_width, "height": 0.2,
                                      "fill": 0.5},
                             "excitation": {"motion": "file", "motion_file": f},
                             "numerics": {"dimension": 3, "spacing": spacing, "dt": 0.1 * spacing, "t_end": t_end,
                                          "seed": seed, **(extra or {})},
                             "output": {"interval": 0.01, "probes": probes}})
