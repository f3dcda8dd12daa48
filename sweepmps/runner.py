"""Running a job on every rank: check first, then the shared queue of cases, then gather.

:func:`execute` is the whole run (:func:`run_job`: the same, its errors reported as
one line and an exit status, as the command line needs them):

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
from dataclasses import dataclass, replace
from pathlib import Path

from sweepfiles.jobfile import Job, JobError

from .case import run_case
from .costs import dry_run_lines, estimate_costs
from .errors import SetupError, UserError
from .folder import OutputFolder
from .hooks import NO_HOOKS, RunHooks
from .mpi import pick_device, world
from .progress import Reporter


def _root_call(comm, fn):
    """Run ``fn`` on rank 0 and broadcast its result to every rank; on every rank, raise what it raised.

    A :class:`JobError` (a user mistake) is raised as :class:`UserError`, anything else as
    :class:`SetupError` (an unexpected error on rank 0 must not leave the other ranks waiting).
    """
    res, err = None, None
    if comm.rank == 0:
        try:
            res = fn()
        except JobError as exc:
            err = ("user", str(exc))
        except Exception as exc:
            err = ("setup", f"{type(exc).__name__}: {exc}")
    res, err = comm.bcast((res, err), root=0)
    if err:
        raise (UserError if err[0] == "user" else SetupError)(err[1])
    return res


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


@dataclass(frozen=True)
class RunOutcome:
    """What a run (:func:`execute`) ended with, the same on every rank."""

    n_cases: int
    n_failed: int = 0
    sweep_file: Path | None = None     # the gathered sweep.nc (None: a dry run, or gathering failed)
    gather_error: str | None = None    # why gathering failed (already reported on the stream)

    @property
    def code(self) -> int:
        """The exit status: 0 every case ok (or a dry run), 1 some case failed or gathering failed."""
        return 1 if self.n_failed or self.gather_error else 0


def execute(job: Job, out, *, backend: str = "auto", force: bool = False, dry_run: bool = False,
            comm=None, stream=None, hooks: RunHooks = NO_HOOKS, only=None) -> RunOutcome:
    """Run every pending case of ``job`` into ``out`` on all ranks, then gather ``sweep.nc``.

    A user mistake found before anything is written (a bad scene, an unusable
    ``backend``, a folder holding another job, an unwritable folder) raises
    :class:`UserError` with its one-line message on every rank; an unexpected error
    while checking or preparing (on rank 0) raises :class:`SetupError` on every rank.
    A case that fails does not raise: it is counted in :attr:`RunOutcome.n_failed` and
    recorded in its case file.  ``dry_run``: the table of cases is printed (rank 0) and
    nothing runs or is written.  Progress goes to ``stream`` (default stderr).
    ``hooks``: the test hooks (:class:`sweepmps.hooks.RunHooks`; none by default).  ``only``: the ids of
    the cases to run (``--only``; :func:`sweepfiles.jobfile.select_cases`), the others left as they are;
    None: all.
    """
    comm = comm or world()
    stream = stream or sys.stderr
    folder = OutputFolder(out)
    chosen = None if only is None else set(only)

    costs = _root_call(comm, lambda: estimate_costs(job))
    if dry_run:
        if comm.rank == 0:
            shown = job if chosen is None else replace(job, cases=[c for c in job.cases if c.case_id in chosen])
            for line in dry_run_lines(shown, costs):
                print(line)
        return RunOutcome(n_cases=len(job.cases))
    # every rank's backend must be usable before anything is written
    name, device, problem = "numpy", None, None
    try:
        name, device = rank_backend(backend, comm, stream)
    except (RuntimeError, ValueError, ImportError) as exc:
        problem = f"--backend {backend}: {exc}" if not str(exc).startswith("--backend") else str(exc)
    problems = [p for p in comm.allgather(problem) if p]
    if problems:
        raise UserError(problems[0])

    def setup():
        folder.check(job)
        folder.prepare(job)
        todo, done = folder.pending(job, costs, force)
        if chosen is not None:
            todo, done = [c for c in todo if c.case_id in chosen], [c for c in done if c.case_id in chosen]
        return [c.case_id for c in todo], [c.case_id for c in done]

    todo_ids, done_ids = _root_call(comm, setup)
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
    gathered = (None, None)
    if comm.rank == 0:
        try:
            path = folder.gather()
            n_ok = sum(folder.case_status(c.case_id) == "ok" for c in job.cases)
            rest = len(job.cases) - n_ok - n_failed
            print(f"sweepmps: wrote {path} ({n_ok}/{len(job.cases)} case(s) ok"
                  f"{'' if not n_failed else f', {n_failed} failed'}{'' if not rest else f', {rest} still to run'})",
                  file=stream)
            gathered = (path, None)
        except Exception as exc:
            msg = f"gathering {folder.sweep_file} failed: {exc}"
            print(f"sweepmps: error: {msg}", file=stream)
            gathered = (None, msg)
    path, gather_error = comm.bcast(gathered, root=0)
    return RunOutcome(n_cases=len(job.cases), n_failed=n_failed, sweep_file=path, gather_error=gather_error)


def run_job(job: Job, out, *, backend: str = "auto", force: bool = False, dry_run: bool = False,
            comm=None, stream=None, hooks: RunHooks = NO_HOOKS, only=None) -> int:
    """:func:`execute`, its errors reported as one line on ``stream`` (rank 0); returns the exit status (0, 1 or 2).

    ``hooks``: the test hooks (:class:`sweepmps.hooks.RunHooks`; none by default).
    """
    comm = comm or world()
    stream = stream or sys.stderr
    try:
        outcome = execute(job, out, backend=backend, force=force, dry_run=dry_run, comm=comm, stream=stream,
                          hooks=hooks, only=only)
    except (UserError, SetupError) as exc:
        if comm.rank == 0:
            print(f"sweepmps: error: {exc}", file=stream)
        return 2
    return outcome.code
