"""MPI, when there is one: the world communicator, node-local ranks, GPUs and the shared case counter.

Without mpi4py, or when not started by a launcher, everything degrades to
one process (:class:`SerialComm`).  ``SWEEPMPS_MPI=0`` forces that, and
``SWEEPMPS_MPI=1`` forces importing mpi4py (a singleton MPI world).

The queue of cases is one integer on rank 0, read and incremented with
``MPI_Fetch_and_op`` inside a single passive-target epoch
(``Lock_all(MODE_NOCHECK)`` once, ``Flush`` per access), so that every rank,
rank 0 included, takes the next case whenever it is free.
"""

from __future__ import annotations

import os

import numpy as np

_LAUNCHER_VARS = ("PMI_RANK", "PMI_SIZE", "PMIX_RANK", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS",
                  "MV2_COMM_WORLD_SIZE", "I_MPI_HYDRA_HOST")


class SerialComm:
    """The one-process stand-in for an mpi4py communicator (the few calls the runner makes)."""

    rank, size, local_rank, local_size = 0, 1, 0, 1
    is_mpi = False

    def bcast(self, obj, root=0):
        return obj

    def allgather(self, obj):
        return [obj]

    def gather(self, obj, root=0):
        return [obj]

    def barrier(self):
        pass

    def counter(self):
        return SerialCounter()


class SerialCounter:
    def __init__(self):
        self.value = 0

    def next(self) -> int:
        v, self.value = self.value, self.value + 1
        return v

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class MPIComm:
    """Thin wrapper of ``MPI.COMM_WORLD`` with node-local rank (``COMM_TYPE_SHARED`` split)."""

    is_mpi = True

    def __init__(self, MPI):
        self.MPI = MPI
        self.comm = MPI.COMM_WORLD
        self.rank, self.size = self.comm.Get_rank(), self.comm.Get_size()
        local = self.comm.Split_type(MPI.COMM_TYPE_SHARED, key=self.rank)
        self.local_rank, self.local_size = local.Get_rank(), local.Get_size()
        local.Free()

    def bcast(self, obj, root=0):
        return self.comm.bcast(obj, root=root)

    def allgather(self, obj):
        return self.comm.allgather(obj)

    def gather(self, obj, root=0):
        return self.comm.gather(obj, root=root)

    def barrier(self):
        self.comm.Barrier()

    def counter(self):
        return MPICounter(self.MPI, self.comm)


class MPICounter:
    """A shared integer on rank 0; :meth:`next` returns its value and adds one (atomically)."""

    def __init__(self, MPI, comm):
        self.MPI = MPI
        itemsize = MPI.INT64_T.Get_size()
        self.win = MPI.Win.Allocate(itemsize if comm.Get_rank() == 0 else 0, disp_unit=itemsize, comm=comm)
        if comm.Get_rank() == 0:
            buf = np.frombuffer(self.win.tomemory(), dtype=np.int64)
            buf[:] = 0
        comm.Barrier()
        self.win.Lock_all(MPI.MODE_NOCHECK)
        self.one = np.ones(1, dtype=np.int64)
        self.result = np.zeros(1, dtype=np.int64)
        self.comm = comm
        self.open = True

    def next(self) -> int:
        MPI = self.MPI
        self.win.Fetch_and_op([self.one, MPI.INT64_T], [self.result, MPI.INT64_T], 0, 0, MPI.SUM)
        self.win.Flush(0)
        return int(self.result[0])

    def close(self):
        if self.open:
            self.win.Unlock_all()
            self.comm.Barrier()
            self.win.Free()
            self.open = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


_WORLD = None


def world():
    """The communicator of this process: MPI when launched by mpiexec/srun, else :class:`SerialComm`."""
    global _WORLD
    if _WORLD is not None:
        return _WORLD
    mode = os.environ.get("SWEEPMPS_MPI", "").strip()
    use = mode == "1" or (mode != "0" and any(v in os.environ for v in _LAUNCHER_VARS)) \
        or (mode != "0" and int(os.environ.get("SLURM_STEP_NUM_TASKS", "1") or 1) > 1)
    comm = SerialComm()
    if use:
        try:
            from mpi4py import MPI
        except ImportError:
            MPI = None
        if MPI is not None and MPI.COMM_WORLD.Get_size() >= 1:
            comm = MPIComm(MPI)
    _WORLD = comm
    return comm


def visible_gpu_count() -> int:
    """Number of CUDA devices this process may use (CuPy honours CUDA_VISIBLE_DEVICES); 0 without CuPy/GPU."""
    from solver.backend import gpu_available

    ok, _ = gpu_available()
    if not ok:
        return 0
    import cupy

    return int(cupy.cuda.runtime.getDeviceCount())


def pick_device(backend: str, local_rank: int) -> tuple[str, int | None]:
    """(backend name, device index) of a rank: GPU ``local_rank % visible`` or NumPy for 'auto' without one.

    ``--backend cupy`` without a usable GPU is left to :func:`solver.make_backend`, which raises.
    """
    if backend == "numpy":
        return "numpy", None
    n = visible_gpu_count()
    if n == 0:
        return ("numpy", None) if backend == "auto" else ("cupy", None)
    return "cupy", local_rank % n
