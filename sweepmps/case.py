"""The run loop of one case: build, resume from its checkpoint, step to the end, write its case file.

A case that fails (an instability, or any other exception) is recorded with
status ``failed: ...`` and the sweep goes on.  Its checkpoint is kept unless the
case ended ('ok') or went unstable (resuming would only repeat that), so that
the next run into the same folder resumes it.
"""

from __future__ import annotations

import math
import time

import numpy as np

from analysis.peaks import peak_force, period_maxima

from .dataset import case_dataset
from .folder import OutputFolder
from .hooks import NO_HOOKS, RunHooks
from .progress import Reporter


class PeriodicStop:
    """``stop`` callback of ``run.stop_when_periodic``.

    True once the per-period |F_y| maxima (:func:`analysis.peaks.period_maxima`) of the
    last ``periods`` complete periods (after ``warmup`` periods) have a relative spread
    (max - min) / mean below ``tolerance``.  Evaluated once per completed period.
    """

    def __init__(self, frequency, periods, tolerance, warmup=3):
        self.f, self.periods, self.tol, self.warmup = frequency, int(periods), tolerance, warmup
        self.checked = -1
        self.stopped_at = None

    def __call__(self, series) -> bool:
        cols = series.columns
        t_last = float(cols["time"][-1])
        n_complete = int(math.floor(t_last * self.f + 1e-9))
        if n_complete < self.warmup + self.periods or n_complete == self.checked:
            return False
        self.checked = n_complete
        t = np.asarray(cols["time"], float)
        fy = np.asarray(cols["force"], float)[:, 1]
        maxima = period_maxima(t, fy, self.f, skip_periods=self.warmup)
        if maxima.size < self.periods:
            return False
        last = maxima[-self.periods:]
        mean = float(np.mean(last))
        if mean > 0 and (float(last.max()) - float(last.min())) / mean < self.tol:
            self.stopped_at = t_last
            return True
        return False


def run_case(case, folder: OutputFolder, backend_name: str, device, costs: dict, reporter: Reporter, index: int,
             force: bool = False, hooks: RunHooks = NO_HOOKS) -> str:
    """Run (or resume) one case and write its case file; returns its status ('ok' or 'failed: ...').

    ``hooks`` are the test hooks (:mod:`sweepmps.hooks`) called at every sample.
    """
    from solver import EverySample, InstabilityError, Run, SampleInterval, Series, Simulation, TimeInterval, make_backend

    cid, cfg = case.case_id, case.config
    series = Series()
    wall_before, resumed_at = 0.0, None
    backend_label, device_label = backend_name, "cpu"
    t0 = time.perf_counter()
    status, sim = "ok", None
    on_sample = hooks.on_sample(cid)
    try:
        backend = make_backend(backend_name, device=device, quiet=True)
        backend_label, device_label = backend.name, str(getattr(backend, "device_name", "cpu"))
        sim = Simulation(cfg, backend)
        got = None
        if folder.has_checkpoint(cid):
            got = None if force else folder.read_checkpoint(case)
            if got is None:
                folder.remove_checkpoint(cid)
        if got is not None:
            state, columns, wall_before = got
            sim.load_state(state)
            series = Series(columns=columns)
            resumed_at = sim.t
        else:
            folder.remove_snapshots(cid)
        reporter.started(index, case, resumed_at)

        def on_checkpoint(sim_, s):
            folder.write_checkpoint(case, sim_.state(), s.columns, wall_before + time.perf_counter() - t0)

        def on_snapshot(sim_, s):
            folder.write_snapshot(cid, int(round(sim_.t / cfg.output.snapshot_interval)),
                                  sim_.snapshot(inertial=cfg.output.snapshot_inertial))

        n = cfg.numerics
        rc = cfg.run
        stop = PeriodicStop(cfg.excitation.frequency, rc.periodic_periods, rc.periodic_tolerance) \
            if rc.stop_when_periodic else None
        run = Run(sim, series)
        if on_sample is not None:
            run.add(lambda sim_, s: on_sample(s), EverySample())
        run.add(lambda sim_, s: reporter.progress(case, sim_.t, n.t_end), EverySample())
        if cfg.output.checkpoint_interval > 0:
            run.add(on_checkpoint, SampleInterval(max(1, round(cfg.output.checkpoint_interval / cfg.output.interval))))
        if cfg.output.snapshot_interval > 0:
            run.add(on_snapshot, TimeInterval(cfg.output.snapshot_interval))
        if stop is not None:
            run.stop_when(stop)
        run.advance()
    except InstabilityError as exc:
        status = f"failed: {exc}"
        if exc.series is not None:
            series = exc.series
    except Exception as exc:  # any other failure of this case: recorded, the sweep goes on
        msg = str(exc).splitlines()[0] if str(exc) else ""
        status = f"failed: {type(exc).__name__}: {msg}"
    wall = wall_before + time.perf_counter() - t0
    arrays = series.arrays()
    pk = np.nan
    if len(series) > 4:
        pk = peak_force(arrays["time"], np.asarray(arrays["force"])[:, 1], cfg.excitation.frequency)
    info = costs.get(cid, {})
    ds = case_dataset(case, arrays, status=status, backend=backend_label, device=device_label, wall_time=wall,
                      counts=info, probes=None if sim is None else sim.probes,
                      gauges=None if sim is None else sim.gauges, peak_force=pk)
    folder.write_case(cid, ds)
    if folder.has_checkpoint(cid) and (status == "ok" or status.startswith("failed: unstable")):
        folder.remove_checkpoint(cid)
    reporter.finished(index, case, status, wall, info.get("cost", 0.0))
    return status
