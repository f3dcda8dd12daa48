"""The loop that drives a model: time stepping to t_end, the sampled time series, and callbacks on
their own schedules (as Oceananigans' ``Simulation`` drives its ``Model``).

:class:`solver.simulation.Simulation` is the model: its state, one step, checks, diagnostics and
state I/O.  :class:`Run` advances it and owns every cadence:

* the time series (:class:`Series`): the per-step force, CG statistics and dt averaged over each
  ``output.interval``, with the model's diagnostics, one sample per interval (sample 0 is the
  initial state);
* callbacks, each with a schedule: :class:`EverySample` (after every sample but the initial one),
  :class:`SampleInterval` (every k-th sample, as checkpoints: they fall on samples, so a resumed run
  continues the same interval means), :class:`TimeInterval` (every so many seconds of simulated
  time, and at the start of a new series, as particle snapshots);
* stop conditions, checked after every sample (``stop_when_periodic`` of the sweep framework).

    run = Run(sim)
    run.add(lambda sim, series: print(sim.t), EverySample())
    series = run.advance()          # to numerics.t_end

On an instability the :class:`solver.simulation.InstabilityError` carries the series so far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InstabilityError

EPS = 1e-9   # [s] tolerance of the time comparisons
AVERAGED = ("force", "force_momentum", "force_inertial", "moment")   # step results averaged over each interval


@dataclass
class Series:
    """Time series recorded every output interval (host arrays once finished)."""

    columns: dict = field(default_factory=dict)

    def append(self, **values):
        for k, v in values.items():
            self.columns.setdefault(k, []).append(v)

    def arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in self.columns.items()}

    def __len__(self):
        return len(self.columns.get("time", ()))


@dataclass(frozen=True)
class EverySample:
    """After every recorded sample (not the initial state)."""


@dataclass(frozen=True)
class SampleInterval:
    """After every ``every``-th sample (counted from the initial one), not at the run's last step."""

    every: int


@dataclass(frozen=True)
class TimeInterval:
    """Every ``interval`` seconds of simulated time, checked after each step; also once when a new
    series starts (the initial state)."""

    interval: float


class Run:
    """Advance a :class:`solver.simulation.Simulation` to t_end with its series and scheduled callbacks."""

    def __init__(self, sim, series: Series | None = None):
        self.sim = sim
        self.series = series if series is not None else Series()
        self._callbacks: list = []    # (schedule, fn(sim, series)), in the order added
        self._stops: list = []        # predicates(series) -> bool

    def add(self, fn, schedule) -> "Run":
        """Call ``fn(sim, series)`` on ``schedule``; callbacks of one kind run in the order added."""
        if isinstance(schedule, SampleInterval) and schedule.every < 1:
            raise ValueError("SampleInterval.every must be >= 1")
        self._callbacks.append((schedule, fn))
        return self

    def stop_when(self, predicate) -> "Run":
        """End the run after the first sample at which ``predicate(series)`` is true."""
        self._stops.append(predicate)
        return self

    def _of(self, kind):
        return [(s, fn) for s, fn in self._callbacks if isinstance(s, kind)]

    def advance(self, t_end: float | None = None) -> Series:
        """Step to ``t_end`` (default numerics.t_end); returns the series (also ``self.series``)."""
        sim, series = self.sim, self.series
        cfg = sim.cfg
        t_end = cfg.numerics.t_end if t_end is None else t_end
        interval = cfg.output.interval
        timed = self._of(TimeInterval)
        every = self._of(EverySample)
        sampled = self._of(SampleInterval)
        if len(series) == 0 and not sim.settled and cfg.numerics.settle_time > 0:
            sim.settle()
        if len(series) == 0:
            zero = {k: np.zeros(3) for k in AVERAGED}
            zero["moment"] = np.zeros(3)
            sim.record(series, zero, 0, 0.0, cfg.numerics.dt)
            for _, fn in timed:
                fn(sim, series)
        # sample k (k = 0 is the initial state) is taken at the first step reaching t = k interval
        next_sample = len(series) * interval
        next_time = [(math.floor(sim.t / s.interval + EPS) + 1) * s.interval for s, _ in timed]
        acc = None
        acc_n, acc_it, max_res = 0, 0, 0.0
        try:
            while sim.t < t_end - EPS:
                r = sim.step()
                acc = {k: r[k] for k in AVERAGED} if acc is None else {k: acc[k] + r[k] for k in AVERAGED}
                acc_n += 1
                acc_it += r["cg_iterations"]
                max_res = max(max_res, r["cg_residual"])
                if sim.steps % sim.backend.check_every == 0:
                    sim.check(r["dt"])
                if sim.t >= next_sample - EPS:
                    sim.check(r["dt"])
                    sim.record(series, {k: sim.backend.to_host(v / acc_n) for k, v in acc.items()},
                               acc_it / acc_n, max_res, r["dt"])
                    acc = None
                    acc_n, acc_it, max_res = 0, 0, 0.0
                    next_sample += interval
                    for _, fn in every:
                        fn(sim, series)
                    if sim.t < t_end - EPS:
                        for s, fn in sampled:
                            if (len(series) - 1) % s.every == 0:
                                fn(sim, series)
                    if any(stop(series) for stop in self._stops):
                        break
                for k, (s, fn) in enumerate(timed):
                    if sim.t >= next_time[k] - EPS:
                        fn(sim, series)
                        next_time[k] += s.interval
        except InstabilityError as exc:
            exc.series = series
            raise
        return series


def run(sim, t_end: float | None = None, *, on_sample=None) -> Series:
    """Advance ``sim`` to ``t_end`` with only its time series (and ``on_sample(sim, series)`` after
    each sample): the common case of tests and benchmarks."""
    r = Run(sim)
    if on_sample is not None:
        r.add(on_sample, EverySample())
    return r.advance(t_end)
