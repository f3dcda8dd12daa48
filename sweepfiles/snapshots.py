"""The particle-snapshot file (``snapshots/<case_id>.h5``): its schema, writer and reader together.

One HDF5 group per snapshot, named by its index ``k`` (``%06d``, the snapshot
at t = k * output.snapshot_interval), holding fluid and wall particles together::

    /<index>            attrs: time [s]
        position        (n, dim)  fluid particles first, then the wall particles [m]
        velocity        (n, dim)  [m/s] (zero for wall particles)
        pressure        (n,)      [Pa]
        type            (n,) int8 TYPE_FLUID or TYPE_WALL
    /                   attrs: types = "0: fluid, 1: wall"

The sweep writes it (:func:`write_snapshot`, from :meth:`solver.Simulation.snapshot`);
:mod:`analysis.figures` reads it (:func:`read_snapshots`).  The reader also takes
the older variants: groups with a separate ``wall_position`` dataset and no
``type``, and type code 2 (dummy particles, skipped).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

TYPE_FLUID, TYPE_WALL = 0, 1
TYPES = "0: fluid, 1: wall"


class Snapshot(NamedTuple):
    """One snapshot as read back: fluid particles (positions, pressure) and the wall particles' positions."""

    time: float
    position: np.ndarray           # fluid particles
    pressure: np.ndarray           # fluid particles
    wall_position: np.ndarray | None


def write_snapshot(path, index: int, snapshot: dict) -> None:
    """Add (or replace) snapshot ``index`` in the file at ``path``.

    ``snapshot`` is :meth:`solver.Simulation.snapshot`'s dict: time, position, velocity,
    pressure, wall_position, wall_pressure.
    """
    import h5py

    s = snapshot
    nf, nw = len(s["position"]), len(s["wall_position"])
    with h5py.File(path, "a") as h:
        name = f"{index:06d}"
        if name in h:
            del h[name]
        g = h.create_group(name)
        g.attrs["time"] = float(s["time"])
        g.create_dataset("position", data=np.concatenate([s["position"], s["wall_position"]]))
        g.create_dataset("velocity", data=np.concatenate([s["velocity"], np.zeros((nw, s["velocity"].shape[1]))]))
        g.create_dataset("pressure", data=np.concatenate([s["pressure"], s["wall_pressure"]]))
        g.create_dataset("type", data=np.concatenate([np.full(nf, TYPE_FLUID, np.int8),
                                                      np.full(nw, TYPE_WALL, np.int8)]))
        h.attrs["types"] = TYPES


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
