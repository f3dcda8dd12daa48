"""The particle-snapshot files (``snapshots/<case_id>.h5`` and its ``.xdmf``): schema, writers and reader.

One HDF5 group per snapshot, named by its index ``k`` (``%06d``, the snapshot
at t = k * output.snapshot_interval), holding fluid and wall particles together,
in the tank's frame (the frame the solver works in: the walls never move)::

    /<index>            attrs: time [s]
        position        (n, dim)  fluid particles first, then the wall particles [m]
        velocity        (n, dim)  [m/s] (zero for wall particles)
        pressure        (n,)      [Pa]
        type            (n,) int8 TYPE_FLUID or TYPE_WALL
        number_density  (n,)      n* of the step that led to the snapshot (the one the PPE and the
                                  free-surface detection used) [-]; NaN before the first step
        free_surface    (n,) int8 1: a fluid particle on the free surface, 0: not (wall particles: 0),
                                  -1: not known yet (before the first step)
        position_xyz    (n, 3)    2D only: position as 3D points, x = 0 in front (2D is the (y, z) plane)
        velocity_xyz    (n, 3)    2D only: velocity likewise
        position_inertial (n, dim)  output.snapshot_inertial only: position in the inertial frame (which
                                  coincides with the tank frame at rest; solver.motion.inertial_points) [m]
        velocity_inertial (n, dim)  likewise, the velocity in the inertial frame (walls: the tank's) [m/s]
        position_inertial_xyz, velocity_inertial_xyz   2D only, as *_xyz
    /particle_id        (n,) int32 0 .. n-1, the same rows in every snapshot of the file
    /                   attrs: types = "0: fluid, 1: wall", free_surface = "1: ..., 0: ..., -1: ..."

``number_density``, ``free_surface``, the ``*_xyz`` and ``*_inertial`` datasets and ``/particle_id`` came
later: every older reader still reads the newer files (it never looks at them), and
:func:`read_snapshots` reads the older ones.

Beside the HDF5 file, :func:`write_xdmf` keeps an XDMF 3 file (``snapshots/<case_id>.xdmf``,
:meth:`sweepfiles.layout.ResultFolder.snapshot_xdmf_file`) that ParaView opens as a time
series without a converter: a Temporal collection of Uniform grids, one per snapshot in time
order, each a Polyvertex topology (``/particle_id``) on XYZ points (``position`` in 3D,
``position_xyz`` in 2D) with the point arrays velocity (vector), pressure, number_density,
type, free_surface and particle_id.  Every DataItem points into the HDF5 file
(``<case_id>.h5:/<index>/<dataset>``, a path relative to the XDMF file), so nothing is copied.
It is rewritten (temp file and rename) after each snapshot: a run that crashed still leaves
one that opens, listing every snapshot the HDF5 file holds.  With ``output.snapshot_inertial`` a
second one, ``snapshots/<case_id>_inertial.xdmf`` (``write_xdmf(..., frame="inertial")``), puts the
same grids on the inertial-frame points and velocities: the tank moves in it.

The sweep writes them (:func:`write_snapshot` from :meth:`solver.Simulation.snapshot`,
then :func:`write_xdmf`); :mod:`analysis.figures` reads the HDF5 file (:func:`read_snapshots`).
The reader also takes the older variants: groups with a separate ``wall_position`` dataset
and no ``type``, and type code 2 (dummy particles, skipped).
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple

import numpy as np

TYPE_FLUID, TYPE_WALL = 0, 1
TYPES = "0: fluid, 1: wall"
SURFACE_UNKNOWN = -1
FREE_SURFACE = "1: fluid particle on the free surface, 0: not (wall particles: 0), -1: not known (no step yet)"
PARTICLE_ID = "particle_id"
# the point arrays of the XDMF file: (name in it and in each group, XDMF AttributeType)
XDMF_ARRAYS = (("velocity", "Vector"), ("pressure", "Scalar"), ("number_density", "Scalar"),
               ("type", "Scalar"), ("free_surface", "Scalar"))


class Snapshot(NamedTuple):
    """One snapshot as read back: fluid particles (positions, pressure) and the wall particles' positions."""

    time: float
    position: np.ndarray           # fluid particles
    pressure: np.ndarray           # fluid particles
    wall_position: np.ndarray | None


def _xyz(a: np.ndarray) -> np.ndarray:
    """(n, dim) -> (n, 3): zero components in front (2D is the (y, z) plane of the 3D axes)."""
    return np.concatenate([np.zeros((a.shape[0], 3 - a.shape[1]), a.dtype), a], axis=1)


def write_snapshot(path, index: int, snapshot: dict) -> None:
    """Add (or replace) snapshot ``index`` in the file at ``path``.

    ``snapshot`` is :meth:`solver.Simulation.snapshot`'s dict: time, position, velocity,
    pressure, wall_position, wall_pressure, and number_density (fluid and wall rows) and
    surface_fluid (fluid rows), each None or missing where not known.
    """
    import h5py

    s = snapshot
    nf, nw = len(s["position"]), len(s["wall_position"])
    n = nf + nw
    position = np.concatenate([s["position"], s["wall_position"]])
    velocity = np.concatenate([s["velocity"], np.zeros((nw, s["velocity"].shape[1]), s["velocity"].dtype)])
    n_star = s.get("number_density")
    n_star = np.full(n, np.nan) if n_star is None else np.asarray(n_star, float)
    surf = s.get("surface_fluid")
    surface = np.zeros(n, np.int8)
    if surf is None:
        surface[:nf] = SURFACE_UNKNOWN
    else:
        surface[:nf] = np.asarray(surf, bool)
    with h5py.File(path, "a") as h:
        name = f"{index:06d}"
        if name in h:
            del h[name]
        g = h.create_group(name)
        g.attrs["time"] = float(s["time"])
        g.create_dataset("position", data=position)
        g.create_dataset("velocity", data=velocity)
        g.create_dataset("pressure", data=np.concatenate([s["pressure"], s["wall_pressure"]]))
        g.create_dataset("type", data=np.concatenate([np.full(nf, TYPE_FLUID, np.int8),
                                                      np.full(nw, TYPE_WALL, np.int8)]))
        g.create_dataset("number_density", data=n_star)
        g.create_dataset("free_surface", data=surface)
        if position.shape[1] < 3:
            g.create_dataset("position_xyz", data=_xyz(position))
            g.create_dataset("velocity_xyz", data=_xyz(velocity))
        if s.get("position_inertial") is not None:
            pos_i = np.concatenate([s["position_inertial"], s["wall_position_inertial"]])
            vel_i = np.concatenate([s["velocity_inertial"], s["wall_velocity_inertial"]])
            g.create_dataset("position_inertial", data=pos_i)
            g.create_dataset("velocity_inertial", data=vel_i)
            if pos_i.shape[1] < 3:
                g.create_dataset("position_inertial_xyz", data=_xyz(pos_i))
                g.create_dataset("velocity_inertial_xyz", data=_xyz(vel_i))
        if PARTICLE_ID not in h or h[PARTICLE_ID].shape != (n,):
            if PARTICLE_ID in h:
                del h[PARTICLE_ID]
            h.create_dataset(PARTICLE_ID, data=np.arange(n, dtype=np.int32))
        h.attrs["types"] = TYPES
        h.attrs["free_surface"] = FREE_SURFACE


# ---------------------------------------------------------------------------------------- XDMF
_NUMBER_TYPES = {"f": "Float", "i": "Int", "u": "UInt"}


def _data_item(parent, ref: str, dset) -> None:
    """A DataItem pointing at HDF5 dataset ``dset`` (``file.h5:/path``), with its shape and number type."""
    dt = dset.dtype
    number = _NUMBER_TYPES[dt.kind]
    if dt.itemsize == 1:                       # XDMF's names of the 1-byte integers
        number = "Char" if dt.kind == "i" else "UChar"
    item = ET.SubElement(parent, "DataItem", Dimensions=" ".join(map(str, dset.shape)), NumberType=number,
                         Precision=str(dt.itemsize), Format="HDF")
    item.text = f"{ref}:{dset.name}"


FRAMES = ("tank", "inertial")


def _grid(collection, ref: str, name: str, g, ids, frame: str = "tank") -> bool:
    """Append the Uniform grid of snapshot group ``g`` to ``collection``; False (nothing added) for a group
    that has no time, no 3D points (in ``frame``) or whose particles are not the rows of ``ids`` (an older layout)."""
    sfx = "" if frame == "tank" else "_inertial"
    geometry = next((g[k] for k in (f"position{sfx}", f"position{sfx}_xyz")
                     if k in g and g[k].ndim == 2 and g[k].shape[1] == 3), None)
    t = float(g.attrs.get("time", np.nan))
    if geometry is None or ids is None or geometry.shape[0] != ids.shape[0] or "type" not in g or not math.isfinite(t):
        return False
    n = geometry.shape[0]
    grid = ET.SubElement(collection, "Grid", Name=name, GridType="Uniform")
    ET.SubElement(grid, "Time", Value=repr(t))
    topo = ET.SubElement(grid, "Topology", TopologyType="Polyvertex", NumberOfElements=str(n), NodesPerElement="1")
    _data_item(topo, ref, ids)
    _data_item(ET.SubElement(grid, "Geometry", GeometryType="XYZ"), ref, geometry)
    for key, kind in XDMF_ARRAYS:
        d = g.get(f"{key}{sfx}") if kind == "Vector" else g.get(key)
        if kind == "Vector" and d is not None and d.shape[1:] != (3,):
            d = g.get(f"{key}{sfx}_xyz")     # 2D: the padded copy
        if d is not None and d.shape[0] == n:
            _data_item(ET.SubElement(grid, "Attribute", Name=key, AttributeType=kind, Center="Node"), ref, d)
    _data_item(ET.SubElement(grid, "Attribute", Name=PARTICLE_ID, AttributeType="Scalar", Center="Node"), ref, ids)
    return True


def write_xdmf(h5_path, xdmf_path, frame: str = "tank") -> int:
    """(Re)write the XDMF file of the snapshot file ``h5_path`` at ``xdmf_path``, atomically; returns the
    number of time steps in it.

    Every snapshot group of the current layout becomes one Uniform grid of the Temporal collection, in
    time order (groups of an older layout, or without the ``frame``'s points, are left out).  The
    DataItems name ``h5_path`` relative to the XDMF file's folder.  ``frame``: "tank" (``position``,
    ``velocity``) or "inertial" (``position_inertial``, ``velocity_inertial``).
    """
    import h5py

    if frame not in FRAMES:
        raise ValueError(f"frame: one of {', '.join(FRAMES)}, got {frame!r}")

    h5_path, xdmf_path = Path(h5_path), Path(xdmf_path)
    ref = Path(os.path.relpath(h5_path, xdmf_path.parent)).as_posix()
    root = ET.Element("Xdmf", Version="3.0")
    domain = ET.SubElement(root, "Domain")
    ET.SubElement(domain, "Information", Name="sweepmps",
                  Value=f"particle snapshots in the {frame} frame (2D: the (y, z) plane, x = 0); "
                        f"type {TYPES}; free_surface {FREE_SURFACE}")
    collection = ET.SubElement(domain, "Grid", Name="snapshots", GridType="Collection", CollectionType="Temporal")
    count = 0
    with h5py.File(h5_path, "r") as h:
        ids = h.get(PARTICLE_ID)
        ids = ids if isinstance(ids, h5py.Dataset) else None
        groups = [(float(g.attrs.get("time", np.nan)), name, g) for name, g in h.items() if isinstance(g, h5py.Group)]
        groups.sort(key=lambda x: (not math.isfinite(x[0]), x[0], x[1]))
        for _, name, g in groups:
            count += _grid(collection, ref, name, g, ids, frame)
    ET.indent(root)
    tmp = xdmf_path.with_name(f".{xdmf_path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(b'<?xml version="1.0" encoding="utf-8"?>\n')
            f.write(ET.tostring(root, encoding="utf-8"))
            f.write(b"\n")
        os.replace(tmp, xdmf_path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return count


def read_snapshots(path) -> list[Snapshot]:
    """Every snapshot of one case's file, in time order; [] if the file is missing or unreadable."""
    try:
        import h5py
    except ImportError:
        return []
    out = []
    try:
        with h5py.File(path, "r") as h:
            for name, g in h.items():
                if not hasattr(g, "keys") or "position" not in g:
                    continue
                t = float(g.attrs.get("time", np.nan))
                pos = np.asarray(g["position"])
                p = np.asarray(g["pressure"]) if "pressure" in g else np.zeros(len(pos))
                wall = np.asarray(g["wall_position"]) if "wall_position" in g else None
                if "type" in g:             # all particles with type codes (0 fluid, 1 wall, 2 dummy)
                    kind = np.asarray(g["type"])
                    if kind.shape[0] == pos.shape[0]:
                        if wall is None:
                            wall = pos[kind == TYPE_WALL]
                        fl = kind == TYPE_FLUID
                        pos = pos[fl]
                        p = p[fl] if p.shape[0] == fl.shape[0] else p[:pos.shape[0]]
                out.append(Snapshot(t, pos, p, wall))
    except (OSError, KeyError, ValueError):
        return []
    out.sort(key=lambda s: (not math.isfinite(s[0]), s[0]))
    return out
