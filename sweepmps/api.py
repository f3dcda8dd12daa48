"""The Python API: what the command line does, as functions that return datasets and dicts.

::

    import sweepmps

    ds = sweepmps.run("jobs/tiny_2d.toml", out="runs/tiny", overrides={"numerics.t_end": 0.5})
    ds = sweepmps.open("runs/tiny")                  # the same Dataset, later
    th = sweepmps.theory("jobs/tiny_2d.toml")        # what `sweepmps theory --json` prints

A job is the path of a TOML job file, a dict of a job file's tables
(``{"tank": {...}, "excitation": {"frequency": [1.0, 1.2]}, ...}``) or a loaded
:class:`sweepfiles.jobfile.Job` (:func:`load`).  ``overrides`` are what ``--set``
gives: a dict of dotted keys to typed values (``{"excitation.frequency": [1.1, 1.2]}``,
a list is a sweep) or a list of ``KEY=VALUE`` strings (VALUE as TOML).

The command line (:mod:`sweepmps.cli`) goes through the same functions: it loads the
job with :func:`load`, picks the output folder with :func:`default_out` and runs it
with :func:`sweepmps.runner.run_job`, which is :func:`sweepmps.runner.execute` (what
:func:`run` calls) with its errors printed as one line and an exit status.

A user mistake (a bad key or value, a missing or invalid job file, an output folder
holding another job, an unusable backend) raises :class:`sweepfiles.jobfile.JobError`
(``sweepmps.JobError``, a subclass of ValueError) with the one-line message the command
line prints after ``sweepmps: error:``; the messages name the command line's options
(``--set``, ``--out``, ``--backend``) for the mistakes made with them.

Importing this module (and :mod:`sweepmps`) imports neither the solver nor xarray;
each function imports what it needs.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = ["run", "open", "theory", "gather", "load", "default_out"]


def load(job_or_path, overrides=None):
    """The validated :class:`sweepfiles.jobfile.Job` of a job file, a job dict or a Job (with ``overrides``).

    Raises :class:`sweepfiles.jobfile.JobError` (one line) on a mistake.
    """
    from sweepfiles.jobfile import as_job

    return as_job(job_or_path, overrides)


def default_out(job_or_path) -> str:
    """The output folder of a job when none is given: ``runs/<the job file's name without .toml>``.

    A job given as a dict (or a Job read from a dict) has no file name: it needs ``out``.
    """
    from sweepfiles.jobfile import DICT_JOB_PATH, Job, JobError

    path = job_or_path.path if isinstance(job_or_path, Job) else job_or_path
    if not isinstance(path, (str, os.PathLike)) or str(path) == DICT_JOB_PATH:
        raise JobError("out: a job given as a dict has no default output folder; give out=DIR")
    return str(Path("runs") / Path(path).stem)


def run(job_or_path, out=None, *, backend: str = "auto", overrides=None, force: bool = False, stream=None,
        hooks=None, only=None):
    """Run (or resume) every case of a job into the folder ``out``; returns the gathered ``xarray.Dataset``.

    As ``sweepmps run JOB --out OUT --backend BACKEND --set ... [--force]``: the cases
    already done in ``out`` are skipped (unfinished ones resume from their checkpoint,
    ``force=True`` reruns them all), each case writes ``out/cases/<case_id>.nc``, and
    ``out/sweep.nc`` is gathered at the end.  Launched under ``mpiexec -n N`` (every
    rank calling this), the ranks share the cases; every rank returns the Dataset.

    ``out``: default :func:`default_out` (``runs/<job name>``; required for a dict job).
    ``backend``: ``"numpy"``, ``"cupy"`` or ``"auto"`` (the GPU when CuPy's backend passes
    its self-check, else NumPy).  ``stream``: where progress goes (default stderr).
    ``hooks``: test hooks (:class:`sweepmps.hooks.RunHooks`; none by default).  ``only``: ``KEY=VALUE``
    selectors of the cases to run (``--only``); the Dataset holds every case, the others as they are.

    A user mistake raises :class:`sweepfiles.jobfile.JobError` before anything is written.
    Cases that fail do not raise: their ``status`` says ``failed: <why>`` (and a
    :class:`RuntimeWarning` says how many failed).  If gathering fails, RuntimeError.

    Unlike the command line, this does not limit NumPy's BLAS threads (it loads before this is
    called): where several runs share the cores, set ``OPENBLAS_NUM_THREADS=1`` before importing
    NumPy (docs/performance.md, "One BLAS thread per run").
    """
    import warnings

    from .hooks import NO_HOOKS
    from .mpi import world
    from .runner import execute

    from sweepfiles.jobfile import select_cases

    job = load(job_or_path, overrides)
    out = out if out is not None else default_out(job)
    chosen = [c.case_id for c in select_cases(job, only)] if only else None
    outcome = execute(job, out, backend=backend, force=force, comm=world(), stream=stream or sys.stderr,
                      hooks=hooks or NO_HOOKS, only=chosen)
    if outcome.gather_error:
        raise RuntimeError(outcome.gather_error)
    if outcome.n_failed:
        warnings.warn(f"sweepmps.run: {outcome.n_failed} of {outcome.n_cases} case(s) failed "
                      f"(their status in the Dataset says why; rerunning into {out} reruns them)",
                      RuntimeWarning, stacklevel=2)
    from .dataset import open_netcdf

    return open_netcdf(outcome.sweep_file)


def open(dir):  # noqa: A001  (sweepmps.open, as xarray.open_dataset: the name says what it does)
    """The gathered ``xarray.Dataset`` of a result folder (or of a ``sweep.nc`` file itself).

    ``DIR/sweep.nc`` if it is there and no case file is newer; otherwise the case files
    there are gathered afresh (cases without one: status ``unfinished``), as
    ``sweepmps gather DIR`` would, without writing into the folder.
    Raises :class:`sweepfiles.jobfile.JobError` if ``dir`` is not a result folder.
    """
    import tempfile

    from .dataset import open_netcdf
    from .errors import UserError
    from .folder import OutputFolder

    path = Path(dir)
    if path.is_file():
        return open_netcdf(path)
    d = OutputFolder(path)
    if d.sweep_file.is_file() and not _stale(d):
        return open_netcdf(d.sweep_file)
    if not d.has_job():
        raise UserError(f"{d.root}: not a sweepmps output folder (no {d.job_file.name})")
    with tempfile.TemporaryDirectory(prefix="sweepmps-open-") as tmp:
        return open_netcdf(_gather(d, Path(tmp) / d.sweep_file.name))


def _stale(d) -> bool:
    """Whether a case file or job.json of the folder is newer than its sweep.nc."""
    t = d.sweep_file.stat().st_mtime_ns
    files = [d.job_file, *(d.cases_dir.glob("*.nc") if d.cases_dir.is_dir() else ())]
    return any(f.is_file() and f.stat().st_mtime_ns > t for f in files)


def _gather(d, path=None) -> Path:
    from .errors import UserError

    try:
        return d.gather(path)
    except (OSError, ValueError) as exc:
        raise UserError(f"gather {d.root}: {exc}") from exc


def gather(dir, output=None) -> Path:
    """(Re)build ``DIR/sweep.nc`` (or ``output``) from the case files in ``dir``; returns its path.

    ``sweepmps gather DIR [--output FILE]``.  Raises :class:`sweepfiles.jobfile.JobError`
    if ``dir`` is not a result folder or cannot be gathered.
    """
    from .errors import UserError
    from .folder import OutputFolder

    d = OutputFolder(dir)
    if not d.has_job():
        raise UserError(f"{d.root}: not a sweepmps output folder (no {d.job_file.name})")
    return _gather(d, output)


def theory(job_or_path, overrides=None, *, modes: int = 4, resolution: int | None = None) -> dict:
    """What ``sweepmps theory JOB --set ... --json`` prints, as a dict.

    ``{"natural_frequencies_hz": [...], "cases": [{"frequency", "amplitude",
    "linear_force_amplitude_n"}, ...]}``: the first case's tank's ``modes`` lowest
    transverse natural frequencies (linear potential flow) and each case's steady linear
    sway-force amplitude [N] (None at a resonance); :func:`analysis.theory.job_theory`.
    """
    from analysis.theory import job_theory

    return job_theory(load(job_or_path, overrides), modes=modes, resolution=resolution).to_dict()

