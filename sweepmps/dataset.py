"""netCDF output: one file per case (``DIR/cases/<case_id>.nc``) and the gathered ``DIR/sweep.nc``.

Engines, in order of preference: h5netcdf (netCDF4/HDF5 format), netCDF4,
scipy (netCDF3, for machines without netCDF/HDF5 Python packages).  Reading
tries whichever engine can open the file.  Files are written under a temporary
name and renamed (atomic on POSIX file systems).
"""

from __future__ import annotations

import datetime
import importlib
import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from .jobfile import case_from_dict, dim_names

COMPONENTS = ["x", "y", "z"]

# name -> (dims after time, units, long_name)
SERIES_VARS = {
    "force": (("component",), "N", "force of the liquid on the tank walls (pressure + viscous), "
                                   "mean over each output interval of the per-step force"),
    "force_momentum": (("component",), "N", "force on the tank from the liquid's momentum balance, "
                                            "mean over each output interval"),
    "probe_pressure": (("probe",), "Pa", "wall pressure at the probes"),
    "elevation": (("gauge",), "m", "free-surface elevation above the rest level at the gauges"),
    "kinetic_energy": ((), "J", "kinetic energy of the liquid"),
    "volume": ((), "m^3", "liquid volume estimated from the number density"),
    "n_surface": ((), "1", "number of free-surface fluid particles"),
    "cg_iterations": ((), "1", "mean PPE conjugate-gradient iterations per step over the output interval"),
    "cg_residual": ((), "1", "largest relative PPE residual over the output interval"),
    "dt": ((), "s", "time step at the sample"),
    "tank_displacement": ((), "m", "tank sway displacement y(t)"),
    "sample_time": ((), "s", "simulated time of the sample (first step reaching the nominal time)"),
}
SCALAR_VARS = {
    "peak_force": ("N", "mean of the per-period maxima of the filtered |F_y| after the first 3 periods"),
    "wall_time": ("s", "wall-clock time of the case (all runs of it)"),
    "simulated_time": ("s", "simulated time reached"),
    "n_fluid": ("1", "number of fluid particles"),
    "n_wall": ("1", "number of wall particles"),
    "n_dummy": ("1", "number of dummy particles"),
    "n_particles": ("1", "total number of particles"),
}
STRING_VARS = {
    "status": "ok, failed: <message>, or unfinished",
    "backend": "array backend of the case (numpy or cupy)",
    "device": "device the case ran on",
    "case_id": "case identifier (readable part + hash of the resolved configuration)",
    "config": "resolved configuration of the case (JSON)",
}


# ------------------------------------------------------------------------------------------ engines
def available_engines() -> list[str]:
    out = []
    for engine, module in (("h5netcdf", "h5netcdf"), ("netcdf4", "netCDF4"), ("scipy", "scipy.io")):
        try:
            importlib.import_module(module)
            out.append(engine)
        except ImportError:
            pass
    return out


def write_engine() -> str:
    forced = os.environ.get("SWEEPMPS_NETCDF_ENGINE")
    engines = available_engines()
    if forced:
        return forced
    if not engines:
        raise RuntimeError("no netCDF engine: install h5netcdf (or netCDF4, or scipy)")
    return engines[0]


def _sanitize_attrs(attrs: dict) -> dict:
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


def open_netcdf(path) -> xr.Dataset:
    """Load a file written by :func:`write_netcdf` with whichever engine can read it (in memory, file closed)."""
    errors = []
    for engine in available_engines():
        try:
            ds = xr.load_dataset(path, engine=engine)
        except Exception as exc:  # wrong format for this engine
            errors.append(f"{engine}: {exc}")
            continue
        for name in list(STRING_VARS):
            if name in ds and ds[name].dtype.kind == "S":
                ds[name] = ds[name].astype(str)
        return ds
    raise OSError(f"{path}: cannot read ({'; '.join(errors) or 'no netCDF engine'})")


# --------------------------------------------------------------------------------------- case files
def case_dataset(case, arrays: dict, *, status: str, backend: str = "", device: str = "", wall_time=np.nan,
                 counts=None, probes=None, gauges=None, peak_force=np.nan) -> xr.Dataset:
    """The dataset of one case: its time series (dimension ``time``, nominal k * output.interval) and scalars."""
    cfg = case.config
    interval = cfg.output.interval
    n = len(arrays.get("time", ()))
    coords = {"time": ("time", np.arange(n) * interval, {"units": "s", "long_name": "nominal sample time k * output.interval"}),
              "component": ("component", COMPONENTS)}
    data = {}
    for name, (dims, units, long) in SERIES_VARS.items():
        src = "time" if name == "sample_time" else name
        if src not in arrays:
            continue
        a = np.asarray(arrays[src], dtype=float)
        if a.ndim == 1 and dims:
            a = a.reshape(n, -1) if a.size else np.zeros((n, 0))
        data[name] = (("time",) + dims, a, {"units": units, "long_name": long})
    counts = counts or {}
    scalars = {"peak_force": peak_force, "wall_time": wall_time,
               "simulated_time": float(arrays["time"][-1]) if n else np.nan,
               "n_fluid": counts.get("n_fluid", np.nan), "n_wall": counts.get("n_wall", np.nan),
               "n_dummy": counts.get("n_dummy", np.nan), "n_particles": counts.get("n_particles", np.nan)}
    for name, v in scalars.items():
        units, long = SCALAR_VARS[name]
        data[name] = ((), float(v), {"units": units, "long_name": long})
    strings = {"status": status, "backend": backend, "device": device, "case_id": case.case_id,
               "config": json.dumps(cfg.to_dict(), sort_keys=True)}
    for name, v in strings.items():
        data[name] = ((), np.array(str(v), dtype=object), {"long_name": STRING_VARS[name]})
    if probes is not None and len(probes):
        p = np.asarray(probes, float)
        p3 = np.full((p.shape[0], 3), np.nan)
        p3[:, 3 - p.shape[1]:] = p
        data["probe_position"] = (("probe", "component"), p3, {"units": "m", "long_name": "probe position (x is NaN in 2D)"})
    if gauges is not None and len(gauges):
        data["gauge_position"] = (("gauge",), np.asarray(gauges, float).ravel(), {"units": "m", "long_name": "gauge y position"})
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = {"case_id": case.case_id, "values": json.dumps(case.values), "index": json.dumps(list(case.index)),
                "config": json.dumps(cfg.to_dict(), sort_keys=True), "sweepmps_version": _version()}
    return ds


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("sweepmps")
    except Exception:
        from . import __version__

        return __version__


def case_status(path) -> str | None:
    """The status string stored in a case file, or None if it does not exist / cannot be read."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        ds = open_netcdf(path)
    except OSError:
        return None
    return str(ds["status"].values[()]) if "status" in ds else None


# ------------------------------------------------------------------------------------------- gather
def read_job_json(out_dir) -> dict:
    p = Path(out_dir) / "job.json"
    if not p.exists():
        raise FileNotFoundError(f"{out_dir}: no job.json (not a sweepmps output folder)")
    return json.loads(p.read_text())


def _checkpoint_arrays(path) -> dict:
    import h5py

    with h5py.File(path, "r") as h:
        return {k: h["series"][k][()] for k in h["series"]}


def gather(out_dir, path=None) -> Path:
    """Build ``DIR/sweep.nc`` from the case files that exist (others: status 'unfinished', data NaN)."""
    from .peaks import peak_force

    out_dir = Path(out_dir)
    meta = read_job_json(out_dir)
    keys = meta["sweep_keys"]
    dims = dim_names(keys)
    cases = [case_from_dict(c) for c in meta["cases"]]
    shape = tuple(len(meta["sweep_values"][k]) for k in keys)
    per_case = {}
    for c in cases:
        f = out_dir / "cases" / f"{c.case_id}.nc"
        ds = None
        if f.exists():
            try:
                ds = open_netcdf(f)
            except OSError:
                ds = None
        if ds is None:
            ck = out_dir / "checkpoints" / f"{c.case_id}.h5"
            arrays = {}
            if ck.exists():
                try:
                    arrays = _checkpoint_arrays(ck)
                except Exception:
                    arrays = {}
            ds = case_dataset(c, arrays, status="unfinished")
        per_case[c.case_id] = ds
    size = {d: max((per_case[c.case_id].sizes.get(d, 0) for c in cases), default=0) for d in ("time", "probe", "gauge")}
    size["component"] = 3
    coords = {}
    for k, d in zip(keys, dims):
        vals = [None] * len(meta["sweep_values"][k])
        for c in cases:
            vals[c.index[keys.index(k)]] = c.values[k]
        vals = [str(v).lower() if isinstance(v, bool) else v for v in vals]
        coords[d] = (d, np.asarray(vals), {"long_name": k, "units": _unit(k)})
    interval = cases[0].config.output.interval if cases else 1.0
    coords["time"] = ("time", np.arange(size["time"]) * interval,
                      {"units": "s", "long_name": "nominal sample time k * output.interval"})
    coords["component"] = ("component", COMPONENTS)
    names = []
    for c in cases:
        for name in per_case[c.case_id].data_vars:
            if name not in names:
                names.append(name)
    data = {}
    for name in names:
        proto = next(per_case[c.case_id][name] for c in cases if name in per_case[c.case_id])
        vdims = proto.dims
        if name in STRING_VARS:
            arr = np.full(shape, "", dtype=object)
        else:
            arr = np.full(shape + tuple(size[d] for d in vdims), np.nan)
        for c in cases:
            ds = per_case[c.case_id]
            if name in ds:
                v = ds[name].values
                if name in STRING_VARS:
                    arr[c.index] = str(v[()])
                else:
                    arr[c.index + tuple(slice(0, s) for s in v.shape)] = v
            elif name == "status":
                arr[c.index] = "unfinished"
        data[name] = (tuple(dims) + vdims, arr, dict(proto.attrs))
    ds = xr.Dataset(data, coords=coords)
    # peak force from the gathered force (analysis.peaks when available)
    if "force" in ds and "sample_time" in ds:
        pk = np.full(shape, np.nan)
        for c in cases:
            t = ds["sample_time"].values[c.index]
            fy = ds["force"].values[c.index][:, 1]
            ok = np.isfinite(t) & np.isfinite(fy)
            if ok.sum() > 4:
                pk[c.index] = peak_force(t[ok], fy[ok], c.config.excitation.frequency)
        units, long = SCALAR_VARS["peak_force"]
        ds["peak_force"] = (tuple(dims), pk, {"units": units, "long_name": long})
    ds.attrs = {"title": "sweepmps parameter sweep", "job_path": meta.get("job_path", ""),
                "job_text": meta.get("job_text", ""), "base_config": json.dumps(meta.get("base_config", {})),
                "sweep_keys": json.dumps(keys), "overrides": json.dumps(meta.get("overrides", [])),
                "job_fingerprint": meta.get("fingerprint", ""), "sweepmps_version": _version(),
                "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "n_cases": len(cases),
                "n_ok": int(sum(str(s) == "ok" for s in np.ravel(ds["status"].values))) if "status" in ds else 0}
    return write_netcdf(ds, path or out_dir / "sweep.nc")


def _unit(key: str) -> str:
    from solver.config import field_info

    try:
        return field_info(key).metadata.get("unit", "")
    except Exception:
        return ""
