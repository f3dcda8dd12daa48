"""The output folder of a run: :class:`OutputFolder` owns everything a run writes there.

The layout (which file is where) is :class:`sweepfiles.layout.ResultFolder`'s,
the read-only view that :mod:`analysis` shares; this class adds the writing
side and the files only the sweep reads:

* ``job.json`` -- the job (fingerprint, sweep keys and values, cases with their
  resolved configs): written before the first case runs; a folder holding
  another job's results (another fingerprint) is refused.
* ``cases/<case_id>.nc`` -- a case's dataset (:func:`sweepmps.dataset.case_dataset`);
  a case is done when its file says status 'ok'.
* ``checkpoints/<case_id>.h5`` -- the latest state of a running case, so that a
  killed run resumes; schema below (:meth:`OutputFolder.write_checkpoint` and
  the two readers).
* ``snapshots/<case_id>.h5`` -- particle snapshots (:mod:`sweepfiles.snapshots`,
  the schema :mod:`analysis.figures` reads with the same reader), and beside it
  ``snapshots/<case_id>.xdmf``, their XDMF index for ParaView, rewritten after each snapshot.
* ``sweep.nc`` -- :meth:`OutputFolder.gather`: every case on the sweep grid.

Checkpoint schema (HDF5)::

    /           attrs: case_id, config (canonical JSON of the case's config), wall_time [s] so far
    /state      Simulation.state(): arrays as datasets, scalars as attributes
    /series     one dataset per recorded Series column

A checkpoint is used only by a case of the same configuration; anything else
(another config, an unreadable file) is ignored and the case starts over.
"""

from __future__ import annotations

import json
import os

import numpy as np

from sweepfiles import snapshots
from sweepfiles.jobfile import Job, canonical_json, case_from_dict, case_to_dict
from sweepfiles.layout import ResultFolder
from sweepfiles.netcdf import write_netcdf

from .dataset import case_dataset, open_netcdf, sweep_dataset
from .errors import UserError


class OutputFolder(ResultFolder):
    """A run's output folder: job.json, case files, checkpoints, snapshots and gathering."""

    # ------------------------------------------------------------------------------- job.json
    @staticmethod
    def job_metadata(job: Job) -> dict:
        """The content of job.json: what gathering needs to rebuild the sweep grid without the job file."""
        return {"fingerprint": job.fingerprint, "job_path": str(job.path), "job_text": job.text,
                "overrides": list(job.overrides), "sweep_keys": job.sweep_keys, "dims": job.dims,
                "sweep_values": {k: job.sweep_values[k] for k in job.sweep_keys},
                "base_config": job.base_config, "cases": [case_to_dict(c) for c in job.cases]}

    def read_job(self) -> dict:
        """job.json as a dict; FileNotFoundError if this is not a sweepmps output folder."""
        if not self.job_file.exists():
            raise FileNotFoundError(f"{self.root}: no job.json (not a sweepmps output folder)")
        return json.loads(self.job_file.read_text())

    def check(self, job: Job) -> None:
        """Refuse a folder that cannot be written or holds another job's results (writes nothing)."""
        out = self.root
        p = out
        while not p.exists():
            if p.parent == p:
                break
            p = p.parent
        if p.exists() and not p.is_dir():
            raise UserError(f"--out {out}: cannot create the output folder: {p} is not a folder")
        if p.exists() and not os.access(p, os.W_OK | os.X_OK):
            raise UserError(f"--out {out}: the folder {p} is not writable")
        meta = self.job_file
        if out.is_dir() and meta.exists():
            try:
                old = json.loads(meta.read_text())
                fp = old.get("fingerprint")
            except (OSError, ValueError):
                fp = None
            if fp != job.fingerprint:
                raise UserError(f"--out {out}: holds the results of a different job ({old.get('job_path', '?') if fp else 'unreadable job.json'}, "
                                f"fingerprint {fp}; this job: {job.fingerprint}); choose another --out folder or remove it")
        elif out.is_dir() and self.cases_dir.is_dir() and any(self.cases_dir.iterdir()):
            raise UserError(f"--out {out}: holds case files but no job.json; choose another --out folder")

    def prepare(self, job: Job) -> None:
        """Create the folders and write job.json (atomically); any OSError becomes a :class:`UserError`."""
        out = self.root
        try:
            for d in (self.cases_dir, self.checkpoints_dir):
                d.mkdir(parents=True, exist_ok=True)
            probe = out / f".write-test-{os.getpid()}"
            probe.write_text("")
            probe.unlink()
            tmp = out / f".{self.job_file.name}.tmp{os.getpid()}"
            tmp.write_text(json.dumps(self.job_metadata(job), indent=1, default=str))
            os.replace(tmp, self.job_file)
        except OSError as exc:
            raise UserError(f"--out {out}: cannot write the output folder ({exc.strerror or exc})") from None

    # ----------------------------------------------------------------------------- case files
    def case_status(self, case_id: str) -> str | None:
        """The status stored in the case's file, or None if it does not exist / cannot be read."""
        path = self.case_file(case_id)
        if not path.exists():
            return None
        try:
            ds = open_netcdf(path)
        except OSError:
            return None
        return str(ds["status"].values[()]) if "status" in ds else None

    def write_case(self, case_id: str, ds) -> None:
        """Write a case's dataset (:func:`sweepmps.dataset.case_dataset`) to its case file, atomically."""
        write_netcdf(ds, self.case_file(case_id))

    def pending(self, job: Job, costs: dict, force: bool) -> tuple[list, list]:
        """(to run, already done): cases without an 'ok' case file (all with ``force``), largest cost first."""
        todo, done = [], []
        for c in job.cases:
            st = None if force else self.case_status(c.case_id)
            (done if st == "ok" else todo).append(c)
        todo.sort(key=lambda c: (-costs[c.case_id]["cost"], c.case_id))
        return todo, done

    # ---------------------------------------------------------------------------- checkpoints
    def has_checkpoint(self, case_id: str) -> bool:
        return self.checkpoint_file(case_id).exists()

    def remove_checkpoint(self, case_id: str) -> None:
        self.checkpoint_file(case_id).unlink()

    def write_checkpoint(self, case, state: dict, columns: dict, wall: float) -> None:
        """Replace the case's checkpoint (atomically) by ``state`` (Simulation.state()) and the series so far."""
        import h5py

        path = self.checkpoint_file(case.case_id)
        tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
        with h5py.File(tmp, "w") as h:
            h.attrs["case_id"] = case.case_id
            h.attrs["config"] = canonical_json(case.config)
            h.attrs["wall_time"] = float(wall)
            g = h.create_group("state")
            for k, v in state.items():
                if np.ndim(v) == 0:
                    g.attrs[k] = v
                else:
                    g.create_dataset(k, data=np.asarray(v))
            s = h.create_group("series")
            for k, v in columns.items():
                s.create_dataset(k, data=np.asarray(v))
        os.replace(tmp, path)

    def read_checkpoint(self, case):
        """(state, series columns, wall time so far), or None if the file is unusable or of another config."""
        import h5py

        try:
            with h5py.File(self.checkpoint_file(case.case_id), "r") as h:
                if h.attrs.get("config") != canonical_json(case.config):
                    return None
                g = h["state"]
                state = {k: g[k][()] for k in g}
                state.update({k: g.attrs[k] for k in g.attrs})
                columns = {k: list(h["series"][k][()]) for k in h["series"]}
                wall = float(h.attrs.get("wall_time", 0.0))
            return state, columns, wall
        except Exception:
            return None

    def checkpoint_series(self, case_id: str) -> dict:
        """The series columns (arrays) of a case's checkpoint; {} without a readable one."""
        import h5py

        path = self.checkpoint_file(case_id)
        if not path.exists():
            return {}
        try:
            with h5py.File(path, "r") as h:
                return {k: h["series"][k][()] for k in h["series"]}
        except Exception:
            return {}

    # ------------------------------------------------------------------------------ snapshots
    def write_snapshot(self, case_id: str, index: int, snapshot: dict) -> None:
        """Add snapshot ``index`` (Simulation.snapshot()) to the case's snapshot file, then rewrite
        its XDMF file (atomically) so that it lists every snapshot written so far."""
        self.snapshots_dir.mkdir(exist_ok=True)
        snapshots.write_snapshot(self.snapshot_file(case_id), index, snapshot)
        snapshots.write_xdmf(self.snapshot_file(case_id), self.snapshot_xdmf_file(case_id))
        if snapshot.get("position_inertial") is not None:
            snapshots.write_xdmf(self.snapshot_file(case_id), self.snapshot_xdmf_file(case_id, "inertial"), "inertial")

    def remove_snapshots(self, case_id: str) -> None:
        """Delete the case's snapshot file and its XDMF file, if any (a case that starts over writes new ones)."""
        for path in (self.snapshot_xdmf_file(case_id), self.snapshot_xdmf_file(case_id, "inertial"),
                     self.snapshot_file(case_id)):
            if path.exists():
                path.unlink()

    # --------------------------------------------------------------------------------- gather
    def gather(self, path=None):
        """Build ``sweep.nc`` (or ``path``) from the case files that exist; returns its path.

        A case without a readable case file gets status 'unfinished' and the series of
        its checkpoint if there is one (NaN otherwise).
        """
        meta = self.read_job()
        keys = meta["sweep_keys"]
        cases = [case_from_dict(c) for c in meta["cases"]]
        per_case = {}
        for c in cases:
            f = self.case_file(c.case_id)
            ds = None
            if f.exists():
                try:
                    ds = open_netcdf(f)
                except OSError:
                    ds = None
            if ds is None:
                ds = case_dataset(c, self.checkpoint_series(c.case_id), status="unfinished")
            per_case[c.case_id] = ds
        job_attrs = {"job_path": meta.get("job_path", ""), "job_text": meta.get("job_text", ""),
                     "base_config": json.dumps(meta.get("base_config", {})), "sweep_keys": json.dumps(keys),
                     "overrides": json.dumps(meta.get("overrides", [])), "job_fingerprint": meta.get("fingerprint", "")}
        ds = sweep_dataset(cases, per_case, keys, meta["sweep_values"], job_attrs)
        return write_netcdf(ds, path or self.sweep_file)
