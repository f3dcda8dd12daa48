"""The ``sweepmps`` command line.

::

    sweepmps run JOB.toml [--out DIR] [--backend numpy|cupy|auto] [--set KEY=VALUE ...] [--force] [--dry-run]
    sweepmps gather DIR
    sweepmps analyze DIR ...          (analysis.cli)
    sweepmps theory JOB.toml [--json] (analysis.cli)

Exit status: 0 success, 1 some case failed, 2 a usage or input mistake
(reported as one line on stderr before anything runs).
Under ``mpiexec -n N`` / ``srun`` every rank runs cases from a shared queue.

This outermost layer is the one place that reads the test hooks from the
environment (:func:`hooks_from_env`: ``SWEEPMPS_FAIL_CASE``, ``SWEEPMPS_FAIL_AT``,
``SWEEPMPS_SAMPLE_DELAY``, see README "Environment") and hands them to the runner.
"""

from __future__ import annotations

import argparse
import os
import sys

from . import __version__


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweepmps", description="Improved-MPS sloshing solver: parameter sweeps.")
    p.add_argument("--version", action="version", version=f"sweepmps {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    r = sub.add_parser("run", help="run (or resume) every case of a job file",
                       description="Run every case of JOB (a TOML job file; list values are swept). "
                                   "Completed cases in --out are skipped; failed/unfinished ones are rerun.")
    r.add_argument("job", metavar="JOB.toml")
    r.add_argument("--out", metavar="DIR", help="output folder (default: runs/<job name>)")
    r.add_argument("--backend", choices=("numpy", "cupy", "auto"), default="auto",
                   help="array backend (auto: the GPU of the node-local rank if there is one, else NumPy)")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key, VALUE as TOML (e.g. numerics.spacing=0.02, "
                        "'excitation.frequency=[1.1,1.2]'); repeatable")
    r.add_argument("--only", action="append", default=[], metavar="KEY=VALUE",
                   help="run only the cases whose swept KEY has this VALUE (repeatable: one key several times "
                        "picks any of its values, different keys must all match); the folder keeps the whole "
                        "job, so the other cases can run into it later, e.g. on another machine")
    r.add_argument("--force", action="store_true", help="rerun every case, also completed ones")
    r.add_argument("--dry-run", action="store_true",
                   help="list the cases (ids, swept values, particles, cost); run and write nothing")
    g = sub.add_parser("gather", help="(re)build DIR/sweep.nc from the case files there",
                       description="Gather DIR/cases/*.nc into DIR/sweep.nc (missing cases: status unfinished).")
    g.add_argument("dir", metavar="DIR")
    g.add_argument("--output", metavar="FILE", help="write here instead of DIR/sweep.nc")
    a = sub.add_parser("analyze", help="analyse a sweep's results (analysis.cli)", add_help=False)
    a.set_defaults(lazy="analyze")
    t = sub.add_parser("theory", help="linear theory of a job's tank (analysis.cli)", add_help=False)
    t.set_defaults(lazy="theory")
    return p


def _lazy(command: str, argv: list) -> int:
    try:
        from analysis import cli as acli

        add = getattr(acli, f"add_{command}_arguments")
        fn = getattr(acli, f"{command}_main")
    except (ImportError, AttributeError) as exc:
        print(f"sweepmps: error: '{command}' is not available: analysis.cli could not be loaded ({exc})",
              file=sys.stderr)
        return 2
    p = argparse.ArgumentParser(prog=f"sweepmps {command}")
    add(p)
    args = p.parse_args(argv)
    return int(fn(args) or 0)


def hooks_from_env(environ=None):
    """The test hooks (:class:`sweepmps.hooks.RunHooks`) set in the environment (none by default).

    ``SWEEPMPS_FAIL_CASE=SUBSTR[,SUBSTR...]`` (``*``: every case), ``SWEEPMPS_FAIL_AT=N``
    (default 3), ``SWEEPMPS_SAMPLE_DELAY=SECONDS`` (default 0); empty values count as unset.
    """
    from .hooks import RunHooks

    env = os.environ if environ is None else environ
    return RunHooks(fail_cases=tuple(env.get("SWEEPMPS_FAIL_CASE", "").split(",")),
                    fail_at=int(env.get("SWEEPMPS_FAIL_AT", "3") or 3),
                    sample_delay=float(env.get("SWEEPMPS_SAMPLE_DELAY", "0") or 0))


def cmd_run(args) -> int:
    from sweepfiles.jobfile import JobError, select_cases

    from .api import default_out, load
    from .mpi import world
    from .runner import run_job

    comm = world()
    try:
        hooks = hooks_from_env()
    except ValueError as exc:
        if comm.rank == 0:
            print(f"sweepmps: error: a test hook in the environment (SWEEPMPS_FAIL_AT, SWEEPMPS_SAMPLE_DELAY): {exc}",
                  file=sys.stderr)
        return 2
    try:
        job = load(args.job, args.overrides)
        out = args.out or default_out(args.job)
        only = [c.case_id for c in select_cases(job, args.only)] if args.only else None
    except JobError as exc:
        if comm.rank == 0:
            print(f"sweepmps: error: {exc}", file=sys.stderr)
        return 2
    return run_job(job, out, backend=args.backend, force=args.force, dry_run=args.dry_run, comm=comm, hooks=hooks,
                   only=only)


def cmd_gather(args) -> int:
    from sweepfiles.jobfile import JobError

    from .api import gather

    try:
        path = gather(args.dir, args.output)
    except JobError as exc:
        print(f"sweepmps: error: {exc}", file=sys.stderr)
        return 2
    print(f"sweepmps: wrote {path}", file=sys.stderr)
    return 0


BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def one_blas_thread(environ) -> dict:
    """The thread settings to add to ``environ`` before NumPy loads: one BLAS thread per process unless the
    user set any of :data:`BLAS_THREAD_VARIABLES` (then none).  The NumPy backend's CG splits its dot
    products over OpenBLAS' threads, one per core; where runs share the cores (MPI ranks on a CPU node,
    runs side by side) the threads wait for each other's cores (benchmarks/blas_threads.py, docs/performance.md)."""
    if any(v in environ for v in BLAS_THREAD_VARIABLES):
        return {}
    return {v: "1" for v in BLAS_THREAD_VARIABLES}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    os.environ.update(one_blas_thread(os.environ))
    if argv and argv[0] in ("analyze", "theory"):
        return _lazy(argv[0], argv[1:])
    args = build_parser().parse_args(argv)
    try:
        if args.command == "run":
            return cmd_run(args)
        if args.command == "gather":
            return cmd_gather(args)
    except KeyboardInterrupt:
        print("sweepmps: interrupted", file=sys.stderr)
        return 130
    return 2


if __name__ == "__main__":
    sys.exit(main())
