"""Read a sweep's dataset, compute the per-case statistics and write ``DIR/analysis/report.md``.

``build_report(DIR)`` is what ``sweepmps analyze DIR`` runs: it reads
``DIR/sweep.nc`` (xarray), turns every case of the sweep grid into a
:class:`CaseRecord` (force history, peak statistics, linear-theory force), draws
the figures of :mod:`analysis.figures` into ``DIR/analysis/`` and writes the
Markdown report beside them.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from solver.scenes import SCENES, Scene
from sweepfiles.layout import ResultFolder
from sweepfiles.netcdf import open_netcdf

from . import reference
from .peaks import PeakStats, period_peaks

__all__ = ["AnalysisError", "CaseRecord", "load_sweep", "case_records", "build_report"]


class AnalysisError(ValueError):
    """A user mistake (missing folder, no dataset, unreadable dataset): one line, exit status 2."""


@dataclass
class CaseRecord:
    case_id: str
    values: dict                     # swept coordinate -> value
    config: dict                     # resolved config (nested dict), {} if unknown
    frequency: float
    amplitude: float
    time: np.ndarray
    force_y: np.ndarray
    status: str = ""
    backend: str = ""
    device: str = ""
    wall_time: float = float("nan")
    n_fluid: float = float("nan")
    peak_force_dataset: float = float("nan")
    stats: PeakStats | None = None
    linear_force: float = float("nan")
    extra: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        if self.values:
            return ", ".join(f"{k}={_fmt(v)}" for k, v in self.values.items())
        return self.case_id or "case"


def _fmt(v) -> str:
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.4g}"
    return str(v)


def _scalar(da, default=None):
    try:
        v = da.values
    except AttributeError:
        return default
    v = np.asarray(v)
    if v.size != 1:
        return default
    v = v.reshape(())[()]
    if isinstance(v, bytes):
        v = v.decode()
    return v


def open_dataset(path):
    """A netCDF dataset, read with the sweep's engine fallback (:func:`sweepfiles.netcdf.open_netcdf`)."""
    try:
        return open_netcdf(path)
    except OSError as exc:
        raise AnalysisError(f"{path}: cannot read the dataset ({exc})") from None


def load_sweep(directory):
    """The sweep's dataset (xarray.Dataset); AnalysisError on a missing folder or file."""
    d = Path(directory)
    if not d.exists():
        raise AnalysisError(f"{directory}: no such folder")
    if not d.is_dir():
        raise AnalysisError(f"{directory}: not a folder (give the sweep's output folder)")
    path = ResultFolder(d).sweep_file
    if not path.exists():
        raise AnalysisError(f"{directory}: no {path.name} here (run the sweep first, or give its output folder)")
    return open_dataset(path)


def _sweep_dims(ds) -> list:
    for name in ("peak_force", "status", "case_id", "wall_time"):
        if name in ds:
            return list(ds[name].dims)
    if "force" in ds:
        return [d for d in ds["force"].dims if d not in ("time", "component")]
    return []


def case_records(ds, *, skip_periods=3, cutoff_factor=4.0, with_linear=True) -> list[CaseRecord]:
    """One :class:`CaseRecord` per point of the sweep grid."""
    if "force" not in ds:
        raise AnalysisError("the dataset has no 'force' variable: is this a sweep.nc written by sweepmps?")
    dims = _sweep_dims(ds)
    shape = tuple(ds.sizes[d] for d in dims)
    time_all = np.asarray(ds["time"].values, float) if "time" in ds.coords or "time" in ds else None
    out = []
    for idx in np.ndindex(*shape) if shape else [()]:
        sel = dict(zip(dims, idx))
        c = ds.isel(sel) if sel else ds
        values = {d: _scalar(c[d]) if d in c.coords else int(i) for d, i in zip(dims, idx)}
        cfg = {}
        raw = _scalar(c["config"], "") if "config" in c else ""
        if raw:
            try:
                cfg = json.loads(raw)
            except (TypeError, ValueError):
                cfg = {}
        exc = cfg.get("excitation", {})
        freq = exc.get("frequency", values.get("frequency", float("nan")))
        amp = exc.get("amplitude", values.get("amplitude", float("nan")))
        f = c["force"]
        fy = f.sel(component="y").values if "component" in f.dims and "component" in c.coords else f.values[..., 1]
        fy = np.asarray(fy, float).ravel()
        t = time_all if time_all is not None else np.arange(fy.size, dtype=float)
        if "sample_time" in c:          # the actual sample times (the time coordinate is the nominal grid)
            st = np.asarray(c["sample_time"].values, float).ravel()
            if st.size == fy.size and np.isfinite(st).sum() > 1:
                t = np.where(np.isfinite(st), st, t if t.size == st.size else np.nan)
        rec = CaseRecord(case_id=str(_scalar(c["case_id"], "")) if "case_id" in c else "", values=values,
                         config=cfg, frequency=float(freq), amplitude=float(amp), time=t, force_y=fy)
        for name in ("status", "backend", "device"):
            if name in c:
                setattr(rec, name, str(_scalar(c[name], "")))
        for name in ("wall_time", "n_fluid"):
            if name in c:
                try:
                    setattr(rec, name, float(_scalar(c[name], float("nan"))))
                except (TypeError, ValueError):
                    pass
        if "peak_force" in c:
            try:
                rec.peak_force_dataset = float(_scalar(c["peak_force"], float("nan")))
            except (TypeError, ValueError):
                pass
        if math.isfinite(rec.frequency) and rec.frequency > 0:
            rec.stats = period_peaks(t, fy, rec.frequency, skip_periods=skip_periods, cutoff_factor=cutoff_factor)
        if with_linear and cfg and math.isfinite(rec.frequency) and math.isfinite(rec.amplitude):
            try:
                from .linear import force_amplitude
                rec.linear_force = float(force_amplitude(cfg, rec.frequency, rec.amplitude))
            except Exception:   # noqa: BLE001 - linear theory covers only some tanks
                pass
        out.append(rec)
    return out


def _n(v, fmt="{:.1f}") -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return "-"
    return fmt.format(v) if math.isfinite(v) else "-"


def _tank_text(cfg: dict) -> str:
    t = cfg.get("tank", {})
    n = cfg.get("numerics", {})
    shape = t.get("shape", "?")
    scene = SCENES.get(shape)   # a dataset's tank may be of a scene no longer registered: the plain sizes then
    s = f"{scene.title} {scene.dimensions_text(t)}" if scene else f"{shape} {Scene.dimensions_text(t)}"
    return (s + f", fill {t.get('fill')}; {n.get('dimension', '?')}D, l0 = {n.get('spacing')} m, "
            f"dt = {n.get('dt')} s, t_end = {n.get('t_end')} s")


def markdown(records: list[CaseRecord], figures: dict, directory, natural: list | None = None) -> str:
    lines = [f"# Sweep analysis: {directory}", ""]
    if records and records[0].config:
        lines += [f"Tank and numerics (first case): {_tank_text(records[0].config)}.", ""]
    if natural:
        lines += ["Linear theory (analysis.linear, P2 finite elements): first natural frequencies "
                  + ", ".join(f"{f:.4f}" for f in natural) + " Hz.", ""]
    lines += ["Peak force = mean of the per-period maxima of |F_y| of the zero-phase low-pass "
              "filtered force (Butterworth order 4, filtfilt, cutoff 4 f), the first 3 periods skipped. "
              "Double peak: a half period (F_y of one sign) with two local maxima of |F_y| at least 0.08 T apart "
              "and each of prominence >= 5 % of that half period's maximum; first = the earlier (impact), "
              "second = the later (fall-back). Steady onset: first period from which every per-period maximum "
              "stays within 10 % of the mean of the last third.", ""]
    lines += ["## Peak force", "",
              "| case | f [Hz] | A [m] | status | peak (dataset) [N] | mean of maxima [N] | std [N] | spread | "
              "periods | double-peaked half periods | first peak [N] | second peak [N] | steady from period | "
              "linear theory [N] | paper [N] |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        s = r.stats or PeakStats(frequency=r.frequency)
        paper = reference.PEAK_FORCE.get(round(r.frequency, 3)) if math.isfinite(r.frequency) else None
        onset = "-" if s.steady_onset_period is None else str(s.steady_onset_period)
        dbl = f"{s.n_double} ({_n(100 * s.double_fraction, '{:.0f}')} %)" if s.n_periods else "-"
        lines.append(f"| {r.label} | {_n(r.frequency, '{:.3g}')} | {_n(r.amplitude, '{:.4g}')} | {r.status or '-'} | "
                     f"{_n(r.peak_force_dataset)} | {_n(s.mean)} | {_n(s.std)} | {_n(s.spread, '{:.2f}')} | "
                     f"{s.n_periods} | {dbl} | {_n(s.first_peak)} | {_n(s.second_peak)} | {onset} | "
                     f"{_n(r.linear_force)} | {_n(paper, '{:.0f}') if paper else '-'} |")
    lines += ["", "## Runs", "", "| case | case id | status | backend | device | wall time [s] | fluid particles |",
              "|---|---|---|---|---|---|---|"]
    for r in records:
        lines.append(f"| {r.label} | `{r.case_id or '-'}` | {r.status or '-'} | {r.backend or '-'} | "
                     f"{r.device or '-'} | {_n(r.wall_time)} | {_n(r.n_fluid, '{:.0f}')} |")
    lines += ["", "## Figures", ""]
    for title, path in figures.items():
        if path:
            lines.append(f"![{title}]({os.path.basename(path)})")
            lines.append("")
        else:
            lines.append(f"- {title}: not drawn (no data)")
    lines += ["", "Paper values: Tian & Wan, Fig. 6 (approximate, read from the text): "
              + ", ".join(f"{k} Hz: {v:.0f} N" for k, v in sorted(reference.PEAK_FORCE.items()))
              + ". The linear force grows without bound at the natural frequency (no damping in the model).", ""]
    return "\n".join(lines)


def build_report(directory, *, skip_periods=3, cutoff_factor=4.0) -> Path:
    """Figures and report.md under DIR/analysis; returns the report's path."""
    from . import figures as fig

    ds = load_sweep(directory)
    try:
        records = case_records(ds, skip_periods=skip_periods, cutoff_factor=cutoff_factor)
    finally:
        ds.close()
    folder = ResultFolder(directory)
    out = folder.analysis_dir
    out.mkdir(parents=True, exist_ok=True)
    natural = None
    if records and records[0].config:
        try:
            from .linear import natural_frequencies
            natural = [float(x) for x in natural_frequencies(records[0].config, 4)]
        except Exception:   # noqa: BLE001
            natural = None
    figs = {
        "F_y time histories (paper Fig. 3/5)": fig.force_histories(records, out / "force_histories.png"),
        "Peak force against frequency (paper Fig. 6)": fig.peak_force_vs_frequency(
            records, out / "peak_force.png", natural_hz=natural),
        "Flow snapshots coloured by pressure (paper Fig. 4)": fig.flow_snapshots(
            records, folder, out / "snapshots.png"),
    }
    report = out / "report.md"
    report.write_text(markdown(records, {k: (str(v) if v else None) for k, v in figs.items()}, directory, natural))
    return report
