"""Peak force of a case and the ``stop_when_periodic`` test, both on :mod:`analysis.peaks`.

The definition lives in one place, :func:`analysis.peaks.peak_force`: zero-phase
Butterworth low-pass (order 4, filtfilt) at 4 x frequency, the first 3 periods
skipped, mean of the per-period maxima of |F_y|; NaN when no complete period remains.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.peaks import _period_maxima, lowpass
from analysis.peaks import peak_force as _peak_force


def peak_force(time, force_y, frequency) -> float:
    """Peak force [N] of one case (see :func:`analysis.peaks.peak_force`)."""
    return float(_peak_force(time, force_y, frequency))


def period_maxima(time, force_y, frequency, skip_periods=0) -> np.ndarray:
    """Per-period maxima of the filtered |F_y| (complete periods only, from ``skip_periods`` on)."""
    t = np.asarray(time, float)
    f = lowpass(t, np.asarray(force_y, float), 4.0 * frequency)
    return np.asarray(_period_maxima(t, np.abs(f), frequency, skip_periods))


class PeriodicStop:
    """``stop`` callback of ``numerics.stop_when_periodic``.

    True once the per-period |F_y| maxima of the last ``periods`` complete periods
    (after ``warmup`` periods) have a relative spread (max - min) / mean below ``tolerance``.
    Evaluated once per completed period.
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
