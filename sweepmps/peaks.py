"""Peak force: :func:`analysis.peaks.peak_force` when it is importable, else a local fallback.

The fallback has the same definition (and signature): zero-phase Butterworth
low-pass (order 4, filtfilt) at 4 x frequency, skip the first 3 periods, mean
of the per-period maxima of |F_y|; NaN when no complete period remains.
"""

from __future__ import annotations

import math

import numpy as np


def _fallback_period_maxima(time, force_y, frequency, skip_periods=3, cutoff_factor=4.0) -> np.ndarray:
    t = np.asarray(time, float).ravel()
    f = np.asarray(force_y, float).ravel()
    ok = np.isfinite(t) & np.isfinite(f)
    t, f = t[ok], f[ok]
    if t.size < 4 or not frequency > 0:
        return np.zeros(0)
    dt = float(np.median(np.diff(t)))
    nyq = 0.5 / dt if dt > 0 else 0.0
    cut = cutoff_factor * frequency
    if 0 < cut < nyq and t.size > 15:
        from scipy import signal

        b, a = signal.butter(4, cut / nyq)
        f = signal.filtfilt(b, a, f)
    period = 1.0 / frequency
    n_complete = int(math.floor(t[-1] / period + 1e-9))
    out = []
    for k in range(int(skip_periods), n_complete):
        m = (t >= k * period - 1e-12) & (t < (k + 1) * period - 1e-12)
        if m.any():
            out.append(float(np.abs(f[m]).max()))
    return np.asarray(out)


def fallback_peak_force(time, force_y, frequency, skip_periods=3, cutoff_factor=4.0) -> float:
    maxima = _fallback_period_maxima(time, force_y, frequency, skip_periods, cutoff_factor)
    return float(maxima.mean()) if maxima.size else float("nan")


def peak_force(time, force_y, frequency) -> float:
    """Peak force [N]: analysis.peaks.peak_force if available, else :func:`fallback_peak_force`."""
    try:
        from analysis.peaks import peak_force as pf
    except Exception:
        pf = fallback_peak_force
    try:
        return float(pf(time, force_y, frequency))
    except Exception:
        return float("nan")


def period_maxima(time, force_y, frequency, skip_periods=0) -> np.ndarray:
    """Per-period maxima of the filtered |F_y| (complete periods only, from ``skip_periods`` on)."""
    try:
        from analysis.peaks import _period_maxima, lowpass   # noqa: F401  (same filter as peak_force)
        t = np.asarray(time, float)
        f = lowpass(t, np.asarray(force_y, float), 4.0 * frequency)
        return np.asarray(_period_maxima(t, np.abs(f), frequency, skip_periods))
    except Exception:
        return _fallback_period_maxima(time, force_y, frequency, skip_periods)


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
