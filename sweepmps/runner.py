"""Running a job on every rank: check first, then the shared queue of cases, then gather.

:func:`run_job` is the whole run:

1. cost estimates (:mod:`sweepmps.costs`, rank 0; also validates the scenes);
2. every rank's backend (:func:`rank_backend`): usable on every rank before anything is written;
3. the output folder (:class:`sweepmps.folder.OutputFolder`, rank 0): refused if it holds
   another job, job.json written, the cases still to run found;
4. the queue (:meth:`comm.counter`, largest cost first): each rank takes the next case
   whenever it is free and runs it (:func:`sweepmps.case.run_case`);
5. gathering ``sweep.nc`` (rank 0).

Test hooks (:class:`sweepmps.hooks.RunHooks`) come in as an argument; this module
reads no environment variable.
"""

from __future__ import annotations

import sys

from sweepfiles.jobfile import Job, JobError

from .case import run_case
from .costs import dry_run_lines, estimate_costs
from .errors import UserError  # noqa: F401  (raised by the folder and cost checks; re-exported)
from .folder import OutputFolder
from .hooks import NO_HOOKS, RunHooks
from .mpi import pick_device, world
from .progress import Reporter


def _root_call(comm, fn):
    """Run ``fn`` on rank 0 and broadcast (result, error message) to every rank."""
    res, err = None, None
    if comm.rank == 0:
        try:
            res = fn()
        except JobError as exc:
            err = str(exc)
        except Exception as exc:  # an unexpected error on rank 0 must not leave the other ranks waiting
            err = f"{type(exc).__name__}: {exc}"
    return comm.bcast((res, err), root=0)


def rank_backend(backend: str, comm, stream) -> tuple[str, int | None]:
    """(backend name, device) of this rank, the backend built once to prove it usable.

    :func:`sweepmps.mpi.pick_device` only assigns the rank its GPU (node-local rank
    modulo the visible GPUs); whether ``auto`` takes it is :func:`solver.make_backend`'s
    decision (a usable GPU whose CuPy backend passes :func:`solver.backend.cupy_self_check`),
    not repeated here.  When ``auto`` declines the rank's GPU this says why on ``stream``
    (the self-check's reason: the check is cached, so asking costs nothing).
    Raises what the solver raises for an unusable ``--backend``.
    """
    from solver import make_backend
    from solver.backend import cupy_self_check

    name, device = pick_device(backend, comm.local_rank)
    if backend != "auto":
        make_backend(name, device=device, quiet=True)
        return name, device
    built = make_backend("auto", device=device, quiet=True)
    if built.name == "cupy":
        return "cupy", device
    if name == "cupy":   # a GPU was there but the solver runs NumPy: its self-check failed
        why = cupy_self_check(device)[1]
        print(f"sweepmps: rank {comm.rank}: the CuPy backend failed its self-check against NumPy ({why}); "
              "running on NumPy (tests/test_gpu_backend.py says more)", file=stream)
    return "numpy", None


def run_job(job: Job, out, *, backend: str = "auto", force: bool = False, dry_run: bool = False,
            comm=None, stream=None, hooks: RunHooks = NO_HOOKS) -> int:
    """Run every pending case of ``job`` into ``out`` on all ranks; returns the exit status (0, 1 or 2).

    ``hooks``: the test hooks (:class:`sweepmps.hooks.RunHooks`; none by default).
    """
    comm = comm or world()
    stream = stream or sys.stderr
    folder = OutputFolder(out)

    def err(msg):
        if comm.rank == 0:
            print(f"sweepmps: error: {msg}", file=stream)
        return 2

    costs, e = _root_call(comm, lambda: estimate_costs(job))
    if e:
        return err(e)
    if dry_run:
        if comm.rank == 0:
            for line in dry_run_lines(job, costs):
                print(line)
        return 0
    # every rank's backend must be usable before anything is written
    name, device, problem = "numpy", None, None
    try:
        name, device = rank_backend(backend, comm, stream)
    except (RuntimeError, ValueError, ImportError) as exc:
        problem = f"--backend {backend}: {exc}" if not str(exc).startswith("--backend") else str(exc)
    problems = [p for p in comm.allgather(problem) if p]
    if problems:
        return err(problems[0])

    def setup():
        folder.check(job)
        folder.prepare(job)
        todo, done = folder.pending(job, costs, force)
        return [c.case_id for c in todo], [c.case_id for c in done]

    got, e = _root_call(comm, setup)
    if e:
        return err(e)
    todo_ids, done_ids = got
    if backend == "auto":
        gpus = comm.allgather(name == "cupy")
        if comm.rank == 0 and not all(gpus):
            print(f"sweepmps: {gpus.count(False)} of {len(gpus)} rank(s) found no usable GPU and run on NumPy",
                  file=stream)
    by_id = {c.case_id: c for c in job.cases}
    todo = [by_id[i] for i in todo_ids]
    label = "cpu" if device is None else f"gpu{device}"
    reporter = Reporter(comm, label, todo, costs, stream)
    if comm.rank == 0 and done_ids:
        print(f"sweepmps: {len(done_ids)} case(s) already done in {folder.root}, {len(todo)} to run", file=stream)
    failed = 0
    with comm.counter() as counter:
        while True:
            i = counter.next()
            if i >= len(todo):
                break
            status = run_case(todo[i], folder, name, device, costs, reporter, i, force=force, hooks=hooks)
            failed += status != "ok"
    comm.barrier()
    n_failed = sum(comm.allgather(failed))
    code = 1 if n_failed else 0
    if comm.rank == 0:
        try:
            path = folder.gather()
            print(f"sweepmps: wrote {path} ({len(job.cases) - n_failed - 0}/{len(job.cases)} case(s) ok"
                  f"{'' if not n_failed else f', {n_failed} failed'})", file=stream)
        except Exception as exc:
            print(f"sweepmps: error: gathering {folder.sweep_file} failed: {exc}", file=stream)
            code = 1
    return comm.bcast(code, root=0)
