"""Figures of a sweep (matplotlib): the paper's Fig. 3/5, Fig. 6 and Fig. 4.

Importing this module selects no matplotlib backend: whoever draws headless
chooses one first (``sweepmps analyze`` selects Agg, :func:`analysis.cli.analyze_main`).
Snapshots are read with :func:`sweepfiles.snapshots.read_snapshots`, the reader of
the schema the sweep writes.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from sweepfiles.snapshots import read_snapshots

from . import reference
from .peaks import lowpass

__all__ = ["force_histories", "peak_force_vs_frequency", "flow_snapshots"]

MAX_PANELS = 16


def force_histories(records, path, *, cutoff_factor=4.0):
    """One panel per case: F_y(t) raw (light) and low-pass filtered; returns the path or None."""
    recs = [r for r in records if np.isfinite(r.force_y).any()][:MAX_PANELS]
    if not recs:
        return None
    n = len(recs)
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.9 * n + 0.6), sharex=True, squeeze=False)
    for ax, r in zip(axes[:, 0], recs):
        ok = np.isfinite(r.force_y) & np.isfinite(r.time)
        t, f = r.time[ok], r.force_y[ok]
        ax.plot(t, f, color="0.75", lw=0.6, label="raw")
        if math.isfinite(r.frequency) and r.frequency > 0:
            ax.plot(t, lowpass(t, f, cutoff_factor * r.frequency), color="C0", lw=1.0,
                    label=f"low-pass {cutoff_factor:g} f")
        if r.stats is not None and math.isfinite(r.stats.mean):
            ax.axhline(r.stats.mean, color="C3", ls="--", lw=0.8, label=f"peak {r.stats.mean:.0f} N")
            ax.axhline(-r.stats.mean, color="C3", ls="--", lw=0.8)
        ax.set_ylabel("F_y [N]")
        ax.set_title(f"{r.label}" + (f"  ({r.status})" if r.status and r.status != "done" else ""), fontsize=9)
        ax.legend(fontsize=7, loc="upper right", ncol=3)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def peak_force_vs_frequency(records, path, *, natural_hz=None):
    """Peak force against frequency: this sweep, the paper's Fig. 6 and linear theory; path or None."""
    recs = [r for r in records if math.isfinite(r.frequency)]
    if not recs:
        return None
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    groups = {}
    for r in recs:
        key = tuple((k, v) for k, v in r.values.items() if k != "frequency")
        groups.setdefault(key, []).append(r)
    for i, (key, rs) in enumerate(groups.items()):
        rs = sorted(rs, key=lambda r: r.frequency)
        f = np.array([r.frequency for r in rs])
        peak = np.array([r.stats.mean if r.stats else np.nan for r in rs])
        spread = np.array([r.stats.std if r.stats else np.nan for r in rs])
        lab = "this sweep" + (" (" + ", ".join(f"{k}={v}" for k, v in key) + ")" if key else "")
        ax.errorbar(f, peak, yerr=spread, fmt="o-", color=f"C{i}", capsize=3, label=lab)
    fp, pp = reference.peak_force_table()
    ax.plot(fp, pp, "s--", color="k", mfc="none", label="Tian & Wan Fig. 6 (approx.)")
    # linear theory: a dense curve for each (config without the frequency)
    seen = set()
    fmin = min(min(r.frequency for r in recs), min(fp)) * 0.9
    fmax = max(max(r.frequency for r in recs), max(fp)) * 1.05
    fd = np.linspace(fmin, fmax, 400)
    for r in recs:
        if not r.config or not math.isfinite(r.amplitude):
            continue
        t = r.config.get("tank", {})
        key = (tuple(sorted(t.items())), r.config.get("fluid", {}).get("density"), r.amplitude)
        if key in seen:
            continue
        seen.add(key)
        try:
            from .linear import force_amplitude
            fl = np.asarray(force_amplitude(r.config, fd, r.amplitude), float)
        except Exception:   # noqa: BLE001
            continue
        ax.plot(fd, fl, color="C7", lw=1.0, label=f"linear theory (A={r.amplitude:g} m)" if len(seen) < 4 else None)
    for fn in (natural_hz or [])[:1]:
        ax.axvline(fn, color="C7", ls=":", lw=0.8, label=f"f1 = {fn:.3f} Hz")
    top = np.nanmax([np.nanmax(pp)] + [r.stats.mean for r in recs if r.stats and math.isfinite(r.stats.mean)])
    ax.set_ylim(0, 1.6 * top)
    ax.set_xlim(fmin, fmax)
    ax.set_xlabel("sway frequency f [Hz]")
    ax.set_ylabel("peak lateral force [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def flow_snapshots(records, folder, path):
    """Fig. 4: for each case with snapshots, the one nearest the largest |F_y| of the last periods; path or None.

    ``folder`` is the sweep's :class:`sweepfiles.layout.ResultFolder` (where the snapshot files are).
    """
    if not folder.snapshots_dir.is_dir():
        return None
    panels = []
    for r in records:
        if not r.case_id:
            continue
        snaps = read_snapshots(folder.snapshot_file(r.case_id))
        if not snaps:
            continue
        ok = np.isfinite(r.force_y)
        target = snaps[-1][0]
        if ok.any() and math.isfinite(r.frequency) and r.frequency > 0:
            t, f = r.time[ok], np.abs(r.force_y[ok])
            late = t >= t[-1] - 2.0 / r.frequency
            if late.any():
                target = float(t[late][np.argmax(f[late])])
        times = np.array([s[0] for s in snaps])
        k = int(np.nanargmin(np.abs(times - target))) if np.isfinite(times).any() else len(snaps) - 1
        panels.append((r, snaps[k]))
        if len(panels) >= MAX_PANELS:
            break
    if not panels:
        return None
    n = len(panels)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    pmax = max(float(np.nanmax(s[2])) if s[2].size else 1.0 for _, s in panels) or 1.0
    for ax in axes.ravel():
        ax.set_visible(False)
    for ax, (r, (t, pos, p, wall)) in zip(axes.ravel(), panels):
        ax.set_visible(True)
        y, z = pos[:, -2], pos[:, -1]
        if pos.shape[1] == 3:       # 3D: the particles of the mid slice |x| < 2 l0 (or all if none)
            l0 = float(r.config.get("numerics", {}).get("spacing", 0.01))
            m = np.abs(pos[:, 0]) < 2 * l0
            if m.any():
                y, z, p = y[m], z[m], p[m]
        if wall is not None and len(wall):
            ax.scatter(wall[:, -2], wall[:, -1], s=1, c="0.6", lw=0)
        sc = ax.scatter(y, z, s=float(np.clip(6000.0 / max(len(y), 1), 1.0, 40.0)), c=p, cmap="viridis",
                        vmin=0, vmax=pmax, lw=0)
        ax.set_aspect("equal")
        ax.set_title(f"{r.label}, t = {t:.2f} s", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label="pressure [Pa]")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
