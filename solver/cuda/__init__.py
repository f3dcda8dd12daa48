"""CUDA backend of the solver: CuPy launchers (backend_cupy.py) and RawKernels (*_ker.cu, mps_common.cuh).

Importing this package does not import CuPy; ``solver.backend.make_backend("cupy")`` imports
:mod:`solver.cuda.backend_cupy`, which registers the backend as ``cupy``.
"""
