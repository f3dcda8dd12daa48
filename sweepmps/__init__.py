"""sweepmps: parameter sweeps of the MPS sloshing solver (job files, MPI distribution, netCDF output).

The Python API (:mod:`sweepmps.api`; the command line calls the same functions)::

    import sweepmps
    ds = sweepmps.run("jobs/kobayashi_2d.toml", out="runs/k2d", overrides={"numerics.t_end": 4.0})
    ds = sweepmps.open("runs/k2d")          # the gathered xarray.Dataset of a result folder
    sweepmps.theory("jobs/kobayashi_2d.toml")   # natural frequencies, linear force amplitudes

User mistakes raise :class:`sweepmps.JobError` (a ValueError) with the command line's
one-line message.  Importing :mod:`sweepmps` is cheap: the solver, SciPy and xarray are
imported by the first call that needs them.
"""

__version__ = "0.1.0"

from .api import default_out, gather, load, open, run, theory  # noqa: E402,A004  (api imports nothing heavy)

__all__ = ["run", "open", "theory", "gather", "load", "default_out", "JobError", "__version__"]


def __getattr__(name):
    """``sweepmps.JobError``, imported when first asked for (it lives beside the solver's config)."""
    if name == "JobError":
        from sweepfiles.jobfile import JobError

        return JobError
    raise AttributeError(f"module 'sweepmps' has no attribute {name!r}")
