"""Backend selection: which backend a case runs on, and the GPU backend's self-check.

The contract every backend implements is :class:`solver.protocol.Backend`; backends register
themselves in :data:`solver.protocol.BACKENDS`.  This module sits above the physics (its
self-check steps a :class:`solver.simulation.Simulation` on both backends) and is the one place
that decides: :func:`make_backend` (``numpy``, ``cupy`` or ``auto``: CuPy when a GPU is usable and
its backend passes :func:`cupy_self_check`, otherwise NumPy, saying why once).
"""

from __future__ import annotations

import functools
import sys

import numpy as np

from .protocol import BACKENDS, Backend


def gpu_available() -> tuple[bool, str]:
    """(usable, reason): whether CuPy imports and sees a CUDA device."""
    try:
        import cupy  # noqa: F401
    except Exception as exc:  # ImportError, or a broken CUDA install
        return False, f"CuPy is not importable ({type(exc).__name__}: {exc})"
    try:
        if not cupy.cuda.is_available():
            return False, "CuPy sees no CUDA device"
        cupy.cuda.runtime.getDeviceCount()
    except Exception as exc:
        return False, f"no usable CUDA device ({exc})"
    return True, "ok"


# how far the CuPy backend may be from NumPy after the self-check's steps: rounding is ~1e-15 here
SELF_CHECK_TOLERANCE = 1e-6


@functools.lru_cache(maxsize=None)
def cupy_self_check(device: int | None = None) -> tuple[bool, str]:
    """(passed, reason): a tiny 2D and 3D tank stepped on CuPy and on NumPy must agree.

    Guards ``auto``: a GPU whose CuPy backend fails to build or disagrees with NumPy is not used
    (the kernels compile once per process and configuration, so this costs a few seconds, once).
    Positions must agree to SELF_CHECK_TOLERANCE l0 and the wall force to SELF_CHECK_TOLERANCE of
    its size after five steps.
    """
    from .config import config_from_dict
    from .simulation import Simulation

    try:
        for dim in (2, 3):
            size = {"length": 0.08, "width": 0.05, "height": 0.06, "fill": 0.5}
            cfg = config_from_dict({"tank": {"shape": "box", **size}, "excitation": {"amplitude": 0.01, "frequency": 2.0},
                                    "numerics": {"dimension": dim, "spacing": 0.01, "t_end": 1.0, "settle_time": 0.0}})
            ref, gpu = Simulation(cfg, make_backend("numpy")), Simulation(cfg, make_backend("cupy", device=device))
            for _ in range(5):
                f_ref, f_gpu = ref.step()["force"], gpu.step()["force"]
            d_pos = float(np.max(np.abs(ref.pos - gpu.backend.to_host(gpu.pos))))
            d_force = float(np.max(np.abs(np.asarray(f_ref) - gpu.backend.to_host(f_gpu))))
            scale = float(np.max(np.abs(f_ref))) or 1.0
            if not (d_pos <= SELF_CHECK_TOLERANCE * cfg.numerics.spacing and d_force <= SELF_CHECK_TOLERANCE * scale):
                return False, (f"{dim}D check: positions differ by {d_pos:.3g} m and the wall force by {d_force:.3g} N "
                               "from NumPy after 5 steps")
    except Exception as exc:  # a compile error, a launch failure, a missing package
        return False, f"{type(exc).__name__}: {exc}"
    return True, "ok"


def make_backend(name: str = "auto", *, device: int | None = None, quiet: bool = False) -> Backend:
    """Build the backend called ``name`` (numpy, cupy or auto).

    ``auto`` takes CuPy when a GPU is usable and the CuPy backend passes :func:`cupy_self_check`,
    otherwise NumPy (saying why unless ``quiet``).
    """
    from . import backend_numpy  # noqa: F401  (registers 'numpy')

    if name == "auto":
        ok, why = gpu_available()
        if ok:
            ok, check = cupy_self_check(device)
            why = why if ok else f"the CuPy backend failed its self-check against NumPy ({check})"
        if ok:
            name = "cupy"
        else:
            if not quiet:
                print(f"sweepmps: no GPU backend ({why}); running on NumPy", file=sys.stderr)
            name = "numpy"
    if name == "cupy":
        ok, why = gpu_available()
        if not ok:
            raise RuntimeError(f"--backend cupy: {why}; install the 'gpu' extra on a machine with a CUDA GPU")
        from .cuda import backend_cupy  # noqa: F401  (registers 'cupy')
    if name not in BACKENDS:
        raise ValueError(f"unknown backend {name!r} (known: numpy, cupy, auto)")
    cls = BACKENDS[name]
    return cls(device=device) if name == "cupy" else cls()
