"""sweepmps: parameter sweeps of the MPS sloshing solver (job files, MPI distribution, netCDF output)."""

__version__ = "0.1.0"
