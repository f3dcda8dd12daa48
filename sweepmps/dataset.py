"""The netCDF schema of a sweep: one dataset per case (``cases/<case_id>.nc``) and the gathered sweep.

:func:`case_dataset` builds a case's dataset (its time series and scalars,
with units and long names); :func:`sweep_dataset` stacks the cases' datasets
on the sweep grid (one dimension per swept key).  Where the files lie is
:class:`sweepmps.folder.OutputFolder`'s business; which netCDF engine writes
and reads them is :mod:`sweepfiles.netcdf`'s.
"""

from __future__ import annotations

import datetime
import json

import numpy as np
import xarray as xr

from analysis import peaks
from sweepfiles import netcdf
from sweepfiles.jobfile import dim_names
# the engines are sweepfiles.netcdf's; these names stay importable from here, where they used to live
from sweepfiles.netcdf import available_engines, write_engine, write_netcdf  # noqa: F401

COMPONENTS = ["x", "y", "z"]

# name -> (dims after time, units, long_name)
SERIES_VARS = {
    "force": (("component",), "N", "force of the liquid on the tank walls (pressure + viscous), "
                                   "mean over each output interval of the per-step force"),
    "force_momentum": (("component",), "N", "force on the tank from the liquid's momentum balance, "
                                            "mean over each output interval"),
    "force_inertial": (("component",), "N", "force of the liquid on the tank (as force) in the inertial frame"),
    "moment": (("component",), "N m", "moment of the wall pressure force about the centre of rotation, tank frame "
                                      "(2D: about x; NaN for output.wall_force = pair_reaction)"),
    "probe_pressure": (("probe",), "Pa", "wall pressure at the probes"),
    "elevation": (("gauge",), "m", "free-surface elevation above the rest level at the gauges"),
    "kinetic_energy": ((), "J", "kinetic energy of the liquid"),
    "volume": ((), "m^3", "liquid volume estimated from the number density"),
    "n_surface": ((), "1", "number of free-surface fluid particles"),
    "cg_iterations": ((), "1", "mean PPE conjugate-gradient iterations per step over the output interval"),
    "cg_residual": ((), "1", "largest relative PPE residual over the output interval"),
    "dt": ((), "s", "time step at the sample"),
    "tank_displacement": ((), "m", "tank displacement along excitation.axis (y for a motion file)"),
    "tank_angles": (("component",), "rad", "tank roll, pitch, yaw (about x, y, z)"),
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


def open_netcdf(path) -> xr.Dataset:
    """Load a case file or ``sweep.nc`` (any engine, in memory, file closed; string variables as str)."""
    return netcdf.open_netcdf(path, strings=STRING_VARS)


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


# ------------------------------------------------------------------------------------------- sweep
def sweep_dataset(cases: list, per_case: dict, keys: list, sweep_values: dict, job_attrs: dict) -> xr.Dataset:
    """Stack the cases' datasets (``per_case``: case_id -> dataset) on the sweep grid.

    One dimension per swept key (``keys``, values ``sweep_values[key]``), then each
    variable's own dimensions padded with NaN to the longest case.  A case without a
    variable gets NaN (status: 'unfinished').  The peak force is recomputed from the
    gathered force (:func:`analysis.peaks.peak_force`, the one definition).  ``job_attrs``
    (job_path, job_text, base_config, sweep_keys, overrides, job_fingerprint) become
    global attributes beside the title, version, creation time and case counts.
    """
    dims = dim_names(keys)
    shape = tuple(len(sweep_values[k]) for k in keys)
    size = {d: max((per_case[c.case_id].sizes.get(d, 0) for c in cases), default=0) for d in ("time", "probe", "gauge")}
    size["component"] = 3
    coords = {}
    for k, d in zip(keys, dims):
        vals = [None] * len(sweep_values[k])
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
    # peak force from the gathered force
    if "force" in ds and "sample_time" in ds:
        pk = np.full(shape, np.nan)
        for c in cases:
            t = ds["sample_time"].values[c.index]
            fy = ds["force"].values[c.index][:, 1]
            ok = np.isfinite(t) & np.isfinite(fy)
            if ok.sum() > 4:
                pk[c.index] = peaks.peak_force(t[ok], fy[ok], c.config.excitation.frequency)
        units, long = SCALAR_VARS["peak_force"]
        ds["peak_force"] = (tuple(dims), pk, {"units": units, "long_name": long})
    ds.attrs = {"title": "sweepmps parameter sweep", **job_attrs, "sweepmps_version": _version(),
                "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "n_cases": len(cases),
                "n_ok": int(sum(str(s) == "ok" for s in np.ravel(ds["status"].values))) if "status" in ds else 0}
    return ds


def _unit(key: str) -> str:
    from solver.config import field_info

    try:
        return field_info(key).metadata.get("unit", "")
    except Exception:
        return ""
