"""Peak extraction from sloshing force histories.

Definitions (all on the zero-phase low-pass filtered force):

* **Filter** -- :func:`lowpass`: 4th-order Butterworth, applied forwards and
  backwards with ``scipy.signal.filtfilt`` (zero phase, effective order 8,
  amplitude response |H|^2).  The MPS pressure force is noisy at the time-step
  scale; the filter removes that noise without shifting the peaks in time.
  The cutoff is ``cutoff_factor * frequency`` (default 4 f: keeps the first
  three harmonics of the sway, which carry the impact shape of the double peaks).
* **Period** -- the excitation period T = 1/f; period k covers
  [k T, (k+1) T).  The first ``skip_periods`` periods (start-up transient) are
  not counted.
* **Per-period maximum** -- max |F_y| within one complete period.
* **Peak force** -- the mean of the per-period maxima (:func:`peak_force`).
* **Double peak** -- within each half period of the same sign (F_y > 0 or
  F_y < 0, the lobe between two zero crossings of the filtered F_y; a crossing
  counts only once |F_y| leaves a dead band of 10 % of max |F_y|), the local
  maxima of |F_y| that are separated by at least ``min_separation`` of a period
  and whose prominence exceeds ``min_prominence`` of the lobe's maximum.  The
  *first* peak is the earlier of the two largest such maxima (the impact when
  the liquid runs up the wall), the *second* the later one (the fall-back).  A
  lobe with a single maximum is not double-peaked.
* **Steady-state onset** -- the first period index k such that every
  per-period maximum from k on lies within ``tolerance`` (default 10 %) of the
  mean of the last third of the per-period maxima.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy import signal

__all__ = ["lowpass", "period_maxima", "peak_force", "period_peaks", "PeakStats", "steady_onset", "double_peaks",
           "phase_locked_noise", "band_rms", "coarser_means"]


PAD_CUTOFF_PERIODS = 1.0 / 3.0   # lowpass's end padding, in periods of the cutoff frequency


def lowpass(time, sig, cutoff_hz):
    """Zero-phase low-pass filter of ``sig`` sampled at ``time`` [s].

    Butterworth of order 4 (``scipy.signal.butter``) run forwards and backwards
    (``scipy.signal.filtfilt``), so there is no phase lag.  The sampling rate
    is taken from the median time step.  Works along the first axis.  The ends
    are padded (odd extension) by a third of the cutoff period, at least
    ``filtfilt``'s 15 samples: a pad of a fixed number of samples would shrink
    in time with finer sampling and leave a start-up transient at the ends (at
    1-ms sampling it doubled the end error of 5-ms sampling).  If the cutoff is
    at or above the Nyquist frequency, or the series is too short for the
    padding, the signal is returned unchanged (a copy).
    """
    t = np.asarray(time, float)
    x = np.asarray(sig, float)
    if t.size < 2:
        return x.copy()
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        return x.copy()
    nyq = 0.5 / dt
    if not (0 < cutoff_hz < nyq):
        return x.copy()
    b, a = signal.butter(4, cutoff_hz / nyq)
    padlen = max(3 * max(len(a), len(b)), int(round(PAD_CUTOFF_PERIODS / (cutoff_hz * dt))))
    if x.shape[0] <= padlen:
        return x.copy()
    good = np.isfinite(x)
    if not good.all():
        # fill gaps (NaN samples) by interpolation so that one bad sample does not spoil the series
        if x.ndim != 1 or good.sum() < 2:
            return x.copy()
        x = np.interp(t, t[good], x[good])
    return signal.filtfilt(b, a, x, axis=0, padlen=padlen)


def _clean(time, force):
    t = np.asarray(time, float).ravel()
    f = np.asarray(force, float).ravel()
    n = min(t.size, f.size)
    t, f = t[:n], f[:n]
    ok = np.isfinite(t) & np.isfinite(f)
    return t[ok], f[ok]


def _period_maxima(t, f_abs, frequency, skip_periods):
    period = 1.0 / frequency
    t0 = t[0]
    n_complete = int(math.floor((t[-1] - t0) / period + 1e-9))
    out = []
    for k in range(int(skip_periods), n_complete):
        m = (t >= t0 + k * period) & (t < t0 + (k + 1) * period)
        if m.sum() >= 2:
            out.append(float(f_abs[m].max()))
        else:
            out.append(float("nan"))
    return np.asarray(out)


def period_maxima(time, force_y, frequency, skip_periods=0, cutoff_factor=4.0) -> np.ndarray:
    """Per-period maxima of the filtered |F_y| [N], one per complete period from ``skip_periods`` on.

    The force is low-pass filtered (:func:`lowpass`, cutoff ``cutoff_factor * frequency``);
    period k covers [t0 + k T, t0 + (k+1) T) with t0 the first sample's time; a period with
    fewer than two samples gives NaN.  The samples are taken as they are (no NaN removal:
    :func:`peak_force` cleans the series first).  :func:`peak_force` is the mean of these
    maxima; the sweep's ``stop_when_periodic`` test watches their spread.
    """
    t = np.asarray(time, float)
    f = lowpass(t, np.asarray(force_y, float), cutoff_factor * frequency)
    return _period_maxima(t, np.abs(f), frequency, skip_periods)


def peak_force(time, force_y, frequency, skip_periods=3, cutoff_factor=4.0) -> float:
    """Mean of the per-period maxima of |F_y| [N] after the first ``skip_periods`` periods.

    The force is low-pass filtered (:func:`lowpass`, cutoff ``cutoff_factor * frequency``)
    first.  Returns NaN when fewer than one complete period remains after the skipped ones,
    or when the frequency is not positive.
    """
    if not (frequency and frequency > 0 and math.isfinite(frequency)):
        return float("nan")
    t, f = _clean(time, force_y)
    if t.size < 4:
        return float("nan")
    maxima = period_maxima(t, f, frequency, skip_periods, cutoff_factor)
    maxima = maxima[np.isfinite(maxima)]
    if maxima.size == 0:
        return float("nan")
    return float(maxima.mean())


def steady_onset(maxima, tolerance=0.1) -> int | None:
    """First index k from which every value of ``maxima`` lies within ``tolerance`` of the final mean.

    The final mean is the mean of the last third (at least one) of the values.
    Returns None for an empty input or when not even the last value qualifies.
    """
    m = np.asarray(maxima, float)
    m = m[np.isfinite(m)]
    if m.size == 0:
        return None
    final = m[-max(1, m.size // 3):].mean()
    if final == 0:
        return 0
    inside = np.abs(m - final) <= tolerance * abs(final)
    if not inside[-1]:
        return None
    # last index that is outside, plus one
    bad = np.nonzero(~inside)[0]
    return int(bad[-1] + 1) if bad.size else 0


def double_peaks(t, f, frequency, min_separation=0.08, min_prominence=0.05, t_start=None, hysteresis=0.1):
    """First and second peaks of the double-peaked half periods.

    ``f`` is the (filtered) force; lobes are the stretches between sign changes of f, where a
    sign change needs |f| to exceed ``hysteresis`` times max |f| (a dead band about zero).
    Returns a list of (t_first, first, t_second, second) with the peak values of |f| [N], one per
    double-peaked lobe that starts after ``t_start``.  See the module docstring for the definition.
    """
    t = np.asarray(t, float)
    f = np.asarray(f, float)
    period = 1.0 / frequency
    # the sign with a dead band of +-hysteresis max|f|: small excursions across zero (filter ringing
    # between two peaks of one lobe) do not end a lobe; a zero stretch keeps the previous sign
    band = hysteresis * float(np.max(np.abs(f))) if f.size else 0.0
    sgn = np.where(f > band, 1, np.where(f < -band, -1, 0))
    nz = np.nonzero(sgn)[0]
    if nz.size == 0:
        return []
    fill = np.maximum.accumulate(np.where(sgn != 0, np.arange(f.size), -1))
    sgn = np.where(fill >= 0, sgn[np.maximum(fill, 0)], 0)
    cross = np.nonzero(sgn[1:] * sgn[:-1] < 0)[0] + 1
    edges = np.concatenate([[0], cross, [f.size]])
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    dist = max(1, int(round(min_separation * period / dt)))
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        # only complete lobes (bounded by two crossings)
        if a == 0 or b == f.size or b - a < 3:
            continue
        if t_start is not None and t[a] < t_start:
            continue
        lobe = np.maximum(sgn[a] * f[a:b], 0.0)     # |f| where f has the lobe's sign
        top = lobe.max()
        if top <= 0:
            continue
        padded = np.concatenate([[0.0], lobe, [0.0]])
        idx, _ = signal.find_peaks(padded, distance=dist, prominence=min_prominence * top)
        idx = idx - 1
        if idx.size < 2:
            continue
        two = np.sort(idx[np.argsort(lobe[idx])[-2:]])
        i1, i2 = a + two[0], a + two[1]
        out.append((float(t[i1]), float(abs(f[i1])), float(t[i2]), float(abs(f[i2]))))
    return out


@dataclass
class PeakStats:
    """Per-period statistics of one force history (all forces in N, times in s)."""

    frequency: float
    n_periods: int = 0
    maxima: list = field(default_factory=list)      # per-period maxima of |F_y| after the skipped periods
    mean: float = float("nan")                      # = peak_force(...)
    std: float = float("nan")                       # standard deviation of the per-period maxima
    spread: float = float("nan")                    # (max - min) / mean of the per-period maxima
    n_double: int = 0                               # double-peaked half periods (after the skipped periods)
    double_fraction: float = float("nan")           # n_double over the half periods counted
    first_peak: float = float("nan")                # mean first (impact) peak of the double-peaked half periods
    second_peak: float = float("nan")               # mean second (fall-back) peak
    steady_onset_period: int | None = None          # period index (counted from t = 0) of the steady state
    steady_onset_time: float = float("nan")

    def to_dict(self) -> dict:
        return asdict(self)


def period_peaks(time, force_y, frequency, skip_periods=3, cutoff_factor=4.0, tolerance=0.1,
                 min_separation=0.08, min_prominence=0.05) -> PeakStats:
    """Per-period maxima, their mean and spread, double peaks and the steady-state onset.

    ``tolerance`` sets the steady-state band (fraction of the final mean);
    ``min_separation`` (fraction of a period) and ``min_prominence`` (fraction of the
    half period's maximum) define two distinct peaks of one half period.
    """
    st = PeakStats(frequency=float(frequency))
    if not (frequency and frequency > 0):
        return st
    t, f = _clean(time, force_y)
    if t.size < 4:
        return st
    ff = lowpass(t, f, cutoff_factor * frequency)
    all_max = _period_maxima(t, np.abs(ff), frequency, 0)
    onset = steady_onset(all_max)
    st.steady_onset_period = onset
    if onset is not None:
        st.steady_onset_time = float(t[0] + onset / frequency)
    m = all_max[int(skip_periods):]
    m = m[np.isfinite(m)]
    st.n_periods = int(m.size)
    st.maxima = [float(v) for v in m]
    if m.size == 0:
        return st
    st.mean = float(m.mean())
    st.std = float(m.std())
    st.spread = float((m.max() - m.min()) / m.mean()) if m.mean() > 0 else float("nan")
    t_start = t[0] + skip_periods / frequency
    dp = double_peaks(t, ff, frequency, min_separation, min_prominence, t_start=t_start)
    n_half = max(1, 2 * m.size)
    st.n_double = len(dp)
    st.double_fraction = len(dp) / n_half
    if dp:
        arr = np.asarray(dp)
        st.first_peak = float(arr[:, 1].mean())
        st.second_peak = float(arr[:, 3].mean())
    return st


def harmonic_components(time, signal, frequency, free_frequency, *, t_start=0.0, search=0.05):
    """(a, b) of the ``frequency`` [Hz] component a sin(wt) + b cos(wt) of a forced response with a free
    oscillation beside it.

    A weakly damped tank keeps ringing at its own natural frequency after the start, so a single
    sine fit at the forcing frequency is biased.  Least squares on
    [sin wt, cos wt, sin w1 t, cos w1 t, 1] over t >= ``t_start``, with w1 searched within
    +-``search`` of 2 pi ``free_frequency`` (41 values); the sign of a says the phase against sin(wt).
    """
    t, x = np.asarray(time, float), np.asarray(signal, float)
    m = (t >= t_start) & np.isfinite(x)
    t, x = t[m], x[m]
    w = 2 * np.pi * frequency
    best = None
    for w1 in 2 * np.pi * free_frequency * np.linspace(1 - search, 1 + search, 41):
        basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.sin(w1 * t), np.cos(w1 * t), np.ones_like(t)])
        coef = np.linalg.lstsq(basis, x, rcond=None)[0]
        r = float(np.sum((basis @ coef - x) ** 2))
        if best is None or r < best[0]:
            best = (r, coef)
    return float(best[1][0]), float(best[1][1])


def harmonic_amplitude(time, signal, frequency, free_frequency, *, t_start=0.0, search=0.05):
    """Amplitude of the ``frequency`` [Hz] component of a forced response with a free oscillation beside it
    (units of signal): the modulus of :func:`harmonic_components`."""
    a, b = harmonic_components(time, signal, frequency, free_frequency, t_start=t_start, search=search)
    return float(np.hypot(a, b))


def phase_locked_noise(time, force, frequency, *, cutoff_factor=4.0, t_start=0.0, bins=None) -> dict:
    """Split the force's content above the low-pass (the "noise") into a part that repeats every period
    and a part that does not.

    r = force - lowpass(force, cutoff_factor f) over the whole periods from ``t_start`` on.  Each sample
    goes to its phase bin (``bins`` per period, default one per sample period); the bin means over the
    N periods are the phase-locked residual.  A bin mean also holds 1/N_b of the rest's power, so the
    phase-locked power is estimated without that bias:  P_locked = mean_b (mean_b(r)^2 - var_b(r) / N_b).
    Returns the rms of r (``noise``), of its phase-locked part (``phase_locked``: impact loads that
    come back at the same phase each period, and the harmonics of the response above the cutoff), of
    the rest (``not_locked``: particle noise, and the impacts' cycle-to-cycle variation), and
    ``periods``.  All in the units of ``force``; nan where fewer than 3 whole periods are left.
    """
    t = np.asarray(time, float).ravel()
    x = np.asarray(force, float).ravel()
    r = x - lowpass(t, x, cutoff_factor * frequency)
    periods = int(math.floor((t[-1] - t_start) * frequency + 1e-9)) if t.size else 0
    nan = {"noise": math.nan, "phase_locked": math.nan, "not_locked": math.nan, "periods": periods}
    if periods < 3:
        return nan
    m = (t >= t_start) & (t < t_start + periods / frequency) & np.isfinite(r)
    t, r = t[m], r[m]
    if bins is None:
        bins = max(4, int(round(1.0 / (frequency * float(np.median(np.diff(t)))))))
    phase = ((t - t_start) * frequency) % 1.0
    b = np.minimum((phase * bins).astype(int), bins - 1)
    n_b = np.bincount(b, minlength=bins).astype(float)
    s1 = np.bincount(b, weights=r, minlength=bins)
    s2 = np.bincount(b, weights=r * r, minlength=bins)
    ok = n_b >= 2
    mean_b = s1[ok] / n_b[ok]
    var_b = (s2[ok] - n_b[ok] * mean_b ** 2) / (n_b[ok] - 1)
    # weight each bin by its share of the samples, as the rms of r over the window does
    w = n_b[ok] / n_b[ok].sum()
    locked = float(np.sum(w * (mean_b ** 2 - var_b / n_b[ok])))
    total = float(np.mean(r * r))
    locked = min(max(locked, 0.0), total)
    return {"noise": math.sqrt(total), "phase_locked": math.sqrt(locked), "not_locked": math.sqrt(total - locked),
            "periods": periods}


def phase_rms(time, signal, frequency, *, bins=10, t_start=0.0) -> list[float]:
    """The rms of ``signal`` [its units] in each of ``bins`` equal parts of the excitation's period, by the
    phase f t mod 1 (bin k holds k / bins <= f t mod 1 < (k + 1) / bins), over the samples from t_start on.

    For the noise residual (the force less its low-pass) this says where in the period the noise lies: the
    quiet parts of the period give the particle noise alone, the parts that hold an impact its load as
    well.  nan for a bin without samples.
    """
    t = np.asarray(time, float).ravel()
    x = np.asarray(signal, float).ravel()
    m = (t >= t_start) & np.isfinite(x)
    t, x = t[m], x[m]
    b = np.minimum(((t * frequency) % 1.0 * bins).astype(int), bins - 1)
    n = np.bincount(b, minlength=bins)
    s2 = np.bincount(b, weights=x * x, minlength=bins)
    return [float(math.sqrt(s2[k] / n[k])) if n[k] else math.nan for k in range(bins)]


def band_rms(time, signal, edges, *, t_start=0.0) -> list[float]:
    """The rms of ``signal`` [its units] in each frequency band [edges[k], edges[k+1]) [Hz], from t_start on.

    The samples (uniform in time, as the series' interval means are) from ``t_start`` on, less their
    mean, go through a real FFT; by Parseval the band's share of mean(x^2) is the sum of its
    one-sided power.  So the bands' squares add up to the variance of what they cover, and a sine of
    amplitude a at a frequency inside a band shows there as a / sqrt(2) (leaving the rest near zero
    when the window holds whole periods of it).  Bands above the Nyquist frequency are 0.
    """
    t = np.asarray(time, float).ravel()
    x = np.asarray(signal, float).ravel()
    m = (t >= t_start) & np.isfinite(x)
    t, x = t[m], x[m]
    if x.size < 4:
        return [math.nan] * (len(edges) - 1)
    x = x - x.mean()
    spec = np.fft.rfft(x)
    freq = np.fft.rfftfreq(x.size, float(np.median(np.diff(t))))
    power = np.abs(spec) ** 2 / x.size ** 2
    power[1:] *= 2.0                        # one-sided: the negative frequencies' half
    if x.size % 2 == 0:
        power[-1] /= 2.0                    # the Nyquist bin has no twin
    return [float(math.sqrt(power[(freq >= lo) & (freq < hi)].sum())) for lo, hi in zip(edges[:-1], edges[1:])]


def coarser_means(time, series, interval):
    """A series of interval means (the driver's samples: the first at t = 0, each later one the mean over
    the interval ending at its time) turned into the means over a whole multiple ``interval`` of its own
    interval: the mean of each block of k = interval / own-interval samples, which is the coarser mean
    exactly where the steps divide the intervals evenly (a fixed step; with an adaptive step, approximately).
    The first sample stays; a tail shorter than a block is dropped.  So a run recorded as 1-ms means gives
    the 5-ms means that the noise is defined on.  Returns (time, means); a series already at ``interval``
    or coarser comes back as it is."""
    t = np.asarray(time, float).ravel()
    x = np.asarray(series, float)
    if t.size < 3:
        return t, x
    k = int(round(interval / float(np.median(np.diff(t)))))
    if k <= 1:
        return t, x
    n = (t.size - 1) // k * k
    blocks = x[1:n + 1].reshape(n // k, k, *x.shape[1:]).mean(axis=1)
    return np.concatenate([t[:1], t[k:n + 1:k]]), np.concatenate([x[:1], blocks])


def impact_impulses(time, residual, frequency, *, half_width=0.01, t_start=0.0, t_end=None) -> dict:
    """The largest impact of each half period of the excitation in a force residual (the force less its low-pass,
    signed so that positive is along the low-pass: ``(f - low) * sign(low)``), and the impulse it carries.

    For each half period (k/(2f), (k+1)/(2f)] wholly inside [t_start, t_end] (closed at its end: an interval mean is
    stamped with the time its interval ends): the largest sample of ``residual``
    [N] (``peaks``), and the residual's integral over +-``half_width`` s about that sample, ``impulses`` [N s]
    (the samples are interval means, so their sum times the interval is the exact integral).  An impact that a
    liquid delivers in less than one sampling interval puts impulse / interval into one sample, whatever its
    duration, so ``impulse_only_rms`` = sqrt(sum impulses^2 / interval^2 / samples in the window) is the noise that
    the impacts' impulses alone give at this sampling [N]: how much of a residual's rms its impacts' impulses
    account for.  ``interval`` is the samples' spacing [s].
    """
    t = np.asarray(time, float).ravel()
    x = np.asarray(residual, float).ravel()
    interval = float(np.median(np.diff(t)))
    t_end = t[-1] if t_end is None else t_end
    half = 0.5 / frequency
    peaks, impulses, times = [], [], []
    for k in range(int(math.ceil(t_start / half - 1e-9)), int(math.floor(t_end / half + 1e-9))):
        m = (t > k * half) & (t <= (k + 1) * half)
        if m.sum() < 2:
            continue
        i = np.flatnonzero(m)[np.argmax(x[m])]
        w = (t > t[i] - half_width - 1e-12) & (t < t[i] + half_width + 1e-12)
        peaks.append(float(x[i]))
        impulses.append(float(np.sum(x[w]) * interval))
        times.append(float(t[i]))
    window = (t >= t_start) & (t <= t_end)
    j = np.asarray(impulses)
    only = float(math.sqrt(np.sum((j / interval) ** 2) / max(int(window.sum()), 1))) if j.size else math.nan
    return {"times": times, "peaks": peaks, "impulses": impulses, "interval": interval, "impulse_only_rms": only}
