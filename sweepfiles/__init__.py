"""sweepfiles: the files of a sweep -- job files in, result folders out.

The one layer that both the sweep framework (:mod:`sweepmps`, which writes
result folders) and :mod:`analysis` (which reads them) build on, so that
neither needs the other's internals and the folder format is spelled once:

* :mod:`sweepfiles.jobfile`   -- job files (TOML), sweep expansion, case ids, cases to/from JSON
* :mod:`sweepfiles.layout`    -- :class:`~sweepfiles.layout.ResultFolder`: every path of a result folder
* :mod:`sweepfiles.snapshots` -- the HDF5 particle-snapshot schema (writer and reader)
* :mod:`sweepfiles.netcdf`    -- the netCDF engines and their fallback (writing and reading)

It imports only the standard library, NumPy, h5py, xarray and :mod:`solver.config`
(never :mod:`sweepmps` or :mod:`analysis`).
"""
