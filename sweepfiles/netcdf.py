"""netCDF engines: which one writes, and the fallback that reads whatever was written.

Engines, in order of preference: h5netcdf (netCDF4/HDF5 format), netCDF4,
scipy (netCDF3, for machines without netCDF/HDF5 Python packages).
``SWEEPMPS_NETCDF_ENGINE=h5netcdf|netcdf4|scipy`` picks the writer (default:
the first installed).  Reading tries every installed engine in that order, so
a file written by any of them opens anywhere.  Files are written under a
temporary name and renamed (atomic on POSIX file systems).

Both the sweep (case files, ``sweep.nc``) and :mod:`analysis` (reading
``sweep.nc``) use this one fallback.
"""

from __future__ import annotations

import importlib
import json
import os
from pathlib import Path

import xarray as xr


def available_engines() -> list[str]:
    """The xarray netCDF engines that can be imported here, in order of preference."""
    out = []
    for engine, module in (("h5netcdf", "h5netcdf"), ("netcdf4", "netCDF4"), ("scipy", "scipy.io")):
        try:
            importlib.import_module(module)
            out.append(engine)
        except ImportError:
            pass
    return out


def write_engine() -> str:
    """The engine that writes: ``SWEEPMPS_NETCDF_ENGINE`` if set, else the first available."""
    forced = os.environ.get("SWEEPMPS_NETCDF_ENGINE")
    engines = available_engines()
    if forced:
        return forced
    if not engines:
        raise RuntimeError("no netCDF engine: install h5netcdf (or netCDF4, or scipy)")
    return engines[0]


def _sanitize_attrs(attrs: dict) -> dict:
    """Attributes every engine can store (netCDF3 has no bool, dict, list or None)."""
    out = {}
    for k, v in attrs.items():
        if isinstance(v, bool):
            v = int(v)
        elif isinstance(v, (dict, list, tuple)):
            v = json.dumps(v)
        elif v is None:
            v = ""
        out[k] = v
    return out


def write_netcdf(ds: xr.Dataset, path) -> Path:
    """Write ``ds`` to ``path`` atomically (temporary name, then os.replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    engine = write_engine()
    ds = ds.copy()
    ds.attrs = _sanitize_attrs(dict(ds.attrs, netcdf_engine=engine))
    for v in ds.variables.values():
        v.attrs = _sanitize_attrs(v.attrs)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        ds.to_netcdf(tmp, engine=engine)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def open_netcdf(path, strings=()) -> xr.Dataset:
    """Load ``path`` with whichever engine can read it (in memory, file closed); OSError if none can.

    ``strings`` names variables to turn from bytes into str (netCDF3 stores strings as characters).
    """
    errors = []
    for engine in available_engines():
        try:
            ds = xr.load_dataset(path, engine=engine)
        except Exception as exc:  # wrong format for this engine
            errors.append(f"{engine}: {exc}")
            continue
        for name in list(strings):
            if name in ds and ds[name].dtype.kind == "S":
                ds[name] = ds[name].astype(str)
        return ds
    raise OSError(f"{path}: cannot read ({'; '.join(errors) or 'no netCDF engine'})")
