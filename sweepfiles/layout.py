"""The layout of a result folder: the one place that names its files.

::

    DIR/job.json                   the job (fingerprint, cases, resolved configs)
    DIR/cases/<case_id>.nc         one file per finished (or failed) case
    DIR/checkpoints/<case_id>.h5   latest checkpoint of a running case (removed when it ends)
    DIR/snapshots/<case_id>.h5     particle snapshots (output.snapshot_interval > 0)
    DIR/snapshots/<case_id>.xdmf   their XDMF index (a time series for ParaView), beside the .h5 it points into
    DIR/snapshots/<case_id>_inertial.xdmf   the same on the inertial-frame points (output.snapshot_inertial)
    DIR/sweep.nc                   everything gathered (``sweepmps gather DIR``, or at the end of a run)
    DIR/analysis/                  figures and report.md (``sweepmps analyze DIR``)

:class:`ResultFolder` is the read-only view that :mod:`analysis` uses;
:class:`sweepmps.folder.OutputFolder` extends it with everything a run writes.
The names are those of every folder written so far: changing one would make
old result folders unreadable.
"""

from __future__ import annotations

from pathlib import Path

JOB_FILE = "job.json"
CASES_DIR = "cases"
CHECKPOINTS_DIR = "checkpoints"
SNAPSHOTS_DIR = "snapshots"
SWEEP_FILE = "sweep.nc"
ANALYSIS_DIR = "analysis"
CASE_SUFFIX = ".nc"       # cases/<case_id>.nc (netCDF)
HDF5_SUFFIX = ".h5"       # checkpoints/<case_id>.h5, snapshots/<case_id>.h5
XDMF_SUFFIX = ".xdmf"     # snapshots/<case_id>.xdmf (XML; its DataItems name the .h5 beside it)


class ResultFolder:
    """The paths of one result folder (nothing is read or created by building one)."""

    def __init__(self, root):
        self.root = Path(root)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({str(self.root)!r})"

    # ---------------------------------------------------------------------------------- paths
    @property
    def job_file(self) -> Path:
        return self.root / JOB_FILE

    @property
    def cases_dir(self) -> Path:
        return self.root / CASES_DIR

    @property
    def checkpoints_dir(self) -> Path:
        return self.root / CHECKPOINTS_DIR

    @property
    def snapshots_dir(self) -> Path:
        return self.root / SNAPSHOTS_DIR

    @property
    def sweep_file(self) -> Path:
        return self.root / SWEEP_FILE

    @property
    def analysis_dir(self) -> Path:
        return self.root / ANALYSIS_DIR

    def case_file(self, case_id: str) -> Path:
        return self.cases_dir / f"{case_id}{CASE_SUFFIX}"

    def checkpoint_file(self, case_id: str) -> Path:
        return self.checkpoints_dir / f"{case_id}{HDF5_SUFFIX}"

    def snapshot_file(self, case_id: str) -> Path:
        return self.snapshots_dir / f"{case_id}{HDF5_SUFFIX}"

    def snapshot_xdmf_file(self, case_id: str, frame: str = "tank") -> Path:
        """The XDMF file of a case's snapshots: in the same folder as :meth:`snapshot_file` (it names
        that file relative to itself, so the pair can be moved together); frame "inertial": the one on
        the inertial-frame points, ``<case_id>_inertial.xdmf``."""
        return self.snapshots_dir / f"{case_id}{'' if frame == 'tank' else '_' + frame}{XDMF_SUFFIX}"

    # ------------------------------------------------------------------------------ questions
    def has_job(self) -> bool:
        """Whether this is a sweepmps result folder (it holds job.json)."""
        return self.job_file.is_file()
