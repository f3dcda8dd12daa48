"""Progress of a run on stderr: a line per case started or finished, and a bar on a terminal.

The time left is the cost (:mod:`sweepmps.costs`) of the cases not yet
finished times this rank's measured seconds per unit of cost, over the ranks.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np


def _fmt_s(s: float) -> str:
    """Seconds as ``12s``, ``3m05s`` or ``1h02m`` (``?`` when unknown)."""
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else (f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s")


class Reporter:
    """One line per case started/finished on stderr; a progress bar on rank 0 when stderr is a TTY.

    Where stderr is not a terminal (a batch job's log, ``nohup``) every rank instead writes a progress line
    at most every ``log_interval`` wall seconds: the case's simulated time, and its time left from the
    simulated seconds per wall second since the case (re)started.
    """

    def __init__(self, comm, device: str, todo: list, costs: dict, stream=None, log_interval: float = 60.0):
        self.comm, self.device = comm, device
        self.stream = stream or sys.stderr
        self.tty = comm.rank == 0 and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.n = len(todo)
        self.cum = np.cumsum([costs[c.case_id]["cost"] for c in todo]) if todo else np.zeros(0)
        self.total = float(self.cum[-1]) if self.n else 0.0
        self.t0 = time.perf_counter()
        self.my_cost = 0.0
        self.bar_shown = False
        self.log_interval = log_interval
        self._case_clock = None  # (wall, simulated t) at the case's first sample; started() clears it
        self._last_log = 0.0

    def _line(self, text):
        if self.bar_shown:
            self.stream.write("\r\033[K")
            self.bar_shown = False
        self.stream.write(f"[rank {self.comm.rank} {self.device}] {text}\n")
        self.stream.flush()

    def started(self, i, case, resumed_at=None):
        extra = f", resuming at t = {resumed_at:.3f} s" if resumed_at is not None else ""
        self._line(f"start {case.case_id} ({i + 1}/{self.n}){extra}")
        self._case_clock = None
        self._last_log = time.perf_counter()

    def finished(self, i, case, status, wall, cost):
        self.my_cost += cost
        elapsed = time.perf_counter() - self.t0
        rate = elapsed / self.my_cost if self.my_cost > 0 else math.nan
        left = (self.total - float(self.cum[i])) * rate / max(self.comm.size, 1)
        self._line(f"{'done' if status == 'ok' else status.split(':')[0]} {case.case_id} in {wall:.2f} s"
                   f"{'' if status == 'ok' else ' (' + status + ')'}; about {_fmt_s(left)} left")

    def progress(self, case, t, t_end):
        now = time.perf_counter()
        if self._case_clock is None:
            self._case_clock = (now, t)
        if not self.tty:
            if now - self._last_log >= self.log_interval and t < t_end:
                self._last_log = now
                wall0, t0 = self._case_clock
                rate = (t - t0) / (now - wall0) if now > wall0 else 0.0
                left = (t_end - t) / rate if rate > 0 else math.nan
                frac = min(max(t / t_end, 0.0), 1.0) if t_end > 0 else 1.0
                self._line(f"{case.case_id} t = {t:.3f}/{t_end:g} s ({100 * frac:.1f} %), "
                           f"about {_fmt_s(left)} left for this case")
            return
        if now - getattr(self, "_last_bar", 0.0) < 0.2 and t < t_end:
            return
        self._last_bar = now
        frac = min(max(t / t_end, 0.0), 1.0) if t_end > 0 else 1.0
        width = 30
        fill = int(frac * width)
        self.stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {100 * frac:5.1f}% {case.case_id} "
                          f"t = {t:.3f}/{t_end:g} s")
        self.stream.flush()
        self.bar_shown = True
