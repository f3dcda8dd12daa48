"""Peak extraction, the theory CLI and the sweep report (analysis.*)."""

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

from analysis.peaks import double_peaks, lowpass, peak_force, period_peaks, phase_locked_noise, steady_onset


def _t(freq, periods, fs=200.0):
    return np.arange(0, periods / freq, 1 / fs)


def test_lowpass_zero_phase():
    t = _t(1.0, 10)
    rng = np.random.default_rng(0)
    clean = np.sin(2 * np.pi * t)
    out = lowpass(t, clean + 0.3 * rng.standard_normal(t.size), 4.0)
    mid = slice(100, -100)
    assert np.sqrt(np.mean((out[mid] - clean[mid]) ** 2)) < 0.08
    # zero phase: the peak of the filtered sinusoid is where the sinusoid's is
    k = np.argmax(lowpass(t, clean, 4.0)[mid])
    assert abs(t[mid][k] % 1.0 - 0.25) < 0.01


def test_lowpass_ends_do_not_worsen_with_finer_sampling():
    """The filtered force's ends: as close to the clean signal at 1-ms sampling as at 5-ms.

    A sway force (three harmonics of 1.2 Hz) with 10-40 Hz noise, cutoff 4 f; the error within 0.2 s
    of either end, averaged over ten noise draws.  With a pad of 15 samples (filtfilt's default) the
    1-ms error was 2.1 times the 5-ms one (42 against 20; the pad had shrunk to 15 ms); now 0.8 times.
    """
    from scipy import signal
    f, rng = 1.2, np.random.default_rng(3)
    err = {}
    for dt in (0.005, 0.001):
        t = np.arange(0.0, 10.0 + 1e-9, dt)
        end = (t < 0.2) | (t > t[-1] - 0.2)
        band = signal.butter(2, [10, 40], btype="band", fs=1 / dt, output="sos")
        worst = []
        for _ in range(10):
            ph = rng.uniform(0, 2 * np.pi, 3)
            clean = sum(a * np.sin(2 * np.pi * k * f * t + p) for a, k, p in zip((100, 30, 10), (1, 2, 3), ph))
            noise = signal.sosfilt(band, rng.standard_normal(t.size))
            out = lowpass(t, clean + 20 * noise / noise.std(), 4 * f)
            worst.append(np.abs(out - clean)[end].max())
        err[dt] = np.mean(worst)
    assert err[0.001] <= 1.25 * err[0.005], err


def test_peak_force_sinusoid_with_noise():
    f = 1.2
    t = _t(f, 20)
    rng = np.random.default_rng(1)
    y = 150.0 * np.sin(2 * np.pi * f * t) + 20 * rng.standard_normal(t.size)
    assert abs(peak_force(t, y, f) - 150.0) < 5.0
    assert abs(peak_force(t, y, f, skip_periods=3, cutoff_factor=4.0) - 150.0) < 5.0


def test_peak_force_skips_transient_and_short_series():
    f = 1.0
    t = _t(f, 10)
    y = 100 * np.sin(2 * np.pi * f * t)
    y[t < 3] *= 5                      # a big start-up transient in the first 3 periods
    assert abs(peak_force(t, y, f) - 100) < 3
    assert math.isnan(peak_force(t[t < 3.5], y[t < 3.5], f))
    assert math.isnan(peak_force(t, y, 0.0))


def _double_peak_signal(f, t, a1=280.0, a2=120.0):
    """Each half period: an impact (width 0.05 T) at 0.12 T then a fall-back at 0.35 T after the crossing."""
    T = 1 / f
    y = np.zeros_like(t)
    for k in range(int(t[-1] * f) + 2):
        for sgn, t0 in ((1, k * T), (-1, k * T + T / 2)):
            y += sgn * (a1 * np.exp(-((t - t0 - 0.12 * T) / (0.05 * T)) ** 2)
                        + a2 * np.exp(-((t - t0 - 0.35 * T) / (0.05 * T)) ** 2))
    return y


def test_double_peaks_found():
    f = 1.2
    t = _t(f, 15, fs=400)
    y = _double_peak_signal(f, t)
    st = period_peaks(t, y, f, cutoff_factor=10.0)
    assert st.n_periods == 11          # 14 complete periods in 12.5 s, 3 skipped
    assert abs(st.mean - 280) < 0.05 * 280        # the 10 f low-pass blunts the 0.05 T wide impact a little
    assert st.double_fraction > 0.9
    assert abs(st.first_peak - 280) < 15 and abs(st.second_peak - 120) < 15
    # a plain sinusoid has no double peak
    st1 = period_peaks(t, 100 * np.sin(2 * np.pi * f * t), f)
    assert st1.n_double == 0 and math.isnan(st1.first_peak)
    assert double_peaks(t, 100 * np.sin(2 * np.pi * f * t), f) == []


def test_steady_onset():
    maxima = np.array([10, 50, 80, 95, 99, 100, 101, 100, 99, 100, 100, 101.0])
    assert steady_onset(maxima, 0.1) == 3
    assert steady_onset(np.full(6, 5.0)) == 0
    f = 1.0
    t = _t(f, 30)
    y = 100 * (1 - np.exp(-t / 3.0)) * np.sin(2 * np.pi * f * t)
    st = period_peaks(t, y, f)
    assert st.steady_onset_period is not None and 5 <= st.steady_onset_period <= 9
    assert st.spread > 0 and st.std > 0


# ---------------------------------------------------------------- theory CLI
def _theory_args(job, *extra):
    from analysis.cli import add_theory_arguments

    p = argparse.ArgumentParser()
    add_theory_arguments(p)
    return p.parse_args([str(job), *extra])


def _dimension(job) -> int:
    from sweepfiles.jobfile import as_job
    return as_job(job, []).cases[0].config.numerics.dimension


def test_theory_json(tmp_path, capsys):
    pytest.importorskip("sweepmps.jobfile", reason="sweepmps.jobfile (the sweep engineer's) is not there yet")
    from analysis.cli import theory_main

    job = tmp_path / "job.toml"
    job.write_text("[tank]\nfill = 0.5\n[excitation]\nfrequency = [1.0, 1.4]\namplitude = 0.015\n"
                   "[numerics]\nspacing = 0.02\n")
    assert theory_main(_theory_args(job, "--json")) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"natural_frequencies_hz", "boundary_layer_damping_ratio", "cases"}
    assert abs(out["natural_frequencies_hz"][0] - 1.197) < 3e-3
    # the first sway mode's viscous damping: 0.060 % in the 2D section, 0.087 % with the 3D tank's end caps
    assert out["boundary_layer_damping_ratio"] == pytest.approx(8.75e-4 if _dimension(job) == 3 else 6.0e-4, rel=0.01)
    assert [c["frequency"] for c in out["cases"]] == [1.0, 1.4]
    assert all(set(c) == {"frequency", "amplitude", "linear_force_amplitude_n"} for c in out["cases"])
    assert 80 < out["cases"][0]["linear_force_amplitude_n"] < 150
    # --set changes the tank
    assert theory_main(_theory_args(job, "--json", "--set", "tank.fill=0.3")) == 0
    out3 = json.loads(capsys.readouterr().out)
    assert out3["natural_frequencies_hz"][0] < out["natural_frequencies_hz"][0]
    # a user mistake: one line, status 2
    assert theory_main(_theory_args(job, "--set", "tank.fill=2")) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "tank.fill" in err[0]
    assert theory_main(_theory_args(tmp_path / "missing.toml")) == 2


# -------------------------------------------------------------------- report
def _synthetic_sweep(directory, with_snapshots=True, layout="wall_position"):
    """A sweep.nc of two cases; the first with two snapshots in the file ``layout`` of the HDF5 schema:
    'wall_position' (the oldest: fluid positions, walls apart), 'type' (fluid and wall rows with type codes,
    as written before number_density, free_surface and the XDMF file) or 'current' (the writer of now)."""
    import xarray as xr
    from solver import config_from_dict

    freqs = [1.0, 1.2]
    time = np.arange(0, 8.0, 0.01)
    nf, nt = len(freqs), time.size
    force = np.zeros((nf, nt, 3))
    cfgs, ids = [], []
    rng = np.random.default_rng(2)
    for i, f in enumerate(freqs):
        force[i, :, 1] = (100 + 100 * i) * np.sin(2 * np.pi * f * time) + 5 * rng.standard_normal(nt)
        cfg = config_from_dict({"excitation": {"frequency": f}, "numerics": {"spacing": 0.02, "t_end": 8.0}})
        cfgs.append(json.dumps(cfg.to_dict()))
        ids.append(f"frequency={f:g}_abc{i}")
    force[1, -100:, :] = np.nan                        # a case that stopped early
    ds = xr.Dataset(
        {"force": (("frequency", "time", "component"), force),
         "force_momentum": (("frequency", "time", "component"), force),
         "peak_force": (("frequency",), [100.0, 200.0]),
         "probe_pressure": (("frequency", "time", "probe"), np.zeros((nf, nt, 2))),
         "elevation": (("frequency", "time", "gauge"), np.zeros((nf, nt, 3))),
         "kinetic_energy": (("frequency", "time"), np.zeros((nf, nt))),
         "status": (("frequency",), ["done", "unstable"]),
         "backend": (("frequency",), ["numpy", "numpy"]),
         "device": (("frequency",), ["cpu", "cpu"]),
         "wall_time": (("frequency",), [12.5, 13.0]),
         "n_fluid": (("frequency",), [216, 216]),
         "case_id": (("frequency",), ids),
         "config": (("frequency",), cfgs)},
        coords={"frequency": freqs, "time": time, "component": ["x", "y", "z"]})
    ds.to_netcdf(directory / "sweep.nc", engine="h5netcdf")
    if with_snapshots:
        import h5py
        (directory / "snapshots").mkdir()
        from sweepfiles.snapshots import write_snapshot, write_xdmf

        path = directory / "snapshots" / f"{ids[0]}.h5"
        for k, ts in enumerate((7.0, 7.5)):
            fluid, wall = rng.uniform(-0.2, 0, (50, 2)), rng.uniform(-0.24, 0.24, (30, 2))
            p_fluid, p_wall = rng.uniform(0, 2000, 50), rng.uniform(0, 2000, 30)
            if layout == "current":
                write_snapshot(path, k, {"time": ts, "position": fluid, "velocity": np.zeros((50, 2)),
                                         "pressure": p_fluid, "wall_position": wall, "wall_pressure": p_wall,
                                         "number_density": np.full(80, 5.0), "surface_fluid": p_fluid < 100})
                write_xdmf(path, path.with_suffix(".xdmf"))
                continue
            with h5py.File(path, "a") as h:
                g = h.create_group(f"{k:06d}")
                g.attrs["time"] = ts
                if layout == "wall_position":
                    g.create_dataset("position", data=fluid)
                    g.create_dataset("velocity", data=np.zeros((50, 2)))
                    g.create_dataset("pressure", data=p_fluid)
                    g.create_dataset("wall_position", data=wall)
                else:
                    g.create_dataset("position", data=np.concatenate([fluid, wall]))
                    g.create_dataset("velocity", data=np.zeros((80, 2)))
                    g.create_dataset("pressure", data=np.concatenate([p_fluid, p_wall]))
                    g.create_dataset("type", data=np.repeat(np.int8([0, 1]), [50, 30]))
                    h.attrs["types"] = "0: fluid, 1: wall"
    return ids


@pytest.mark.parametrize("layout", ["wall_position", "type", "current"])
def test_snapshot_reader_takes_every_layout(tmp_path, layout):
    from sweepfiles.snapshots import read_snapshots

    ids = _synthetic_sweep(tmp_path, layout=layout)
    snaps = read_snapshots(tmp_path / "snapshots" / f"{ids[0]}.h5")
    assert [s.time for s in snaps] == [7.0, 7.5]
    for s in snaps:
        assert s.position.shape == (50, 2) and s.pressure.shape == (50,) and s.wall_position.shape == (30, 2)


def test_snapshot_files_before_the_first_step_in_3d(tmp_path):
    """3D points go to the XDMF file as they are; a snapshot with no step before it has n* NaN and
    free_surface -1; groups of an older layout in the same file are left out of the XDMF file."""
    import h5py
    import meshio

    from sweepfiles.snapshots import read_snapshots, write_snapshot, write_xdmf

    rng = np.random.default_rng(4)
    path, xdmf = tmp_path / "case.h5", tmp_path / "case.xdmf"
    with h5py.File(path, "w") as h:                      # an older group: no type codes, walls apart
        g = h.create_group("000009")
        g.attrs["time"] = 0.9
        g.create_dataset("position", data=rng.uniform(size=(6, 3)))
        g.create_dataset("wall_position", data=rng.uniform(size=(4, 3)))
    snap = {"time": 0.0, "position": rng.uniform(size=(6, 3)), "velocity": rng.uniform(size=(6, 3)),
            "pressure": rng.uniform(size=6), "wall_position": rng.uniform(size=(4, 3)), "wall_pressure": np.ones(4),
            "number_density": None, "surface_fluid": None}
    write_snapshot(path, 0, snap)
    write_snapshot(path, 1, dict(snap, time=0.1, number_density=np.arange(10.0), surface_fluid=np.arange(6) < 2))
    assert write_xdmf(path, xdmf) == 2
    with h5py.File(path) as h:
        assert "position_xyz" not in h["000000"] and h["particle_id"][()].tolist() == list(range(10))
        np.testing.assert_array_equal(h["000000/number_density"][()], np.nan)
        assert h["000000/free_surface"][()].tolist() == [-1] * 6 + [0] * 4
        assert h["000001/free_surface"][()].tolist() == [1, 1] + [0] * 8
    with meshio.xdmf.TimeSeriesReader(xdmf) as reader:
        assert reader.num_steps == 2
        points, _ = reader.read_points_cells()
        np.testing.assert_array_equal(points, np.concatenate([snap["position"], snap["wall_position"]]))
        t, data, _ = reader.read_data(1)
        assert t == 0.1 and data["velocity"].shape == (10, 3)
        np.testing.assert_array_equal(data["number_density"], np.arange(10.0))
    assert [s.time for s in read_snapshots(path)] == [0.0, 0.1, 0.9]


@pytest.mark.parametrize("layout", ["wall_position", "type"])
def test_report_from_synthetic_dataset(tmp_path, capsys, layout):
    """The report, Fig. 4 included, from the snapshot files of older layouts (the current one: test_cli)."""
    from analysis.cli import add_analyze_arguments, analyze_main

    ids = _synthetic_sweep(tmp_path, layout=layout)
    p = argparse.ArgumentParser()
    add_analyze_arguments(p)
    assert analyze_main(p.parse_args([str(tmp_path)])) == 0
    out = tmp_path / "analysis"
    for name in ("force_histories.png", "peak_force.png", "snapshots.png", "report.md"):
        assert (out / name).exists() and (out / name).stat().st_size > 1000 if name.endswith(".png") \
            else (out / name).stat().st_size > 0, name
    text = (out / "report.md").read_text()
    assert ids[0] in text and "unstable" in text and "numpy" in text
    # the recomputed mean of the per-period maxima of the 1.0 Hz case (amplitude 100 N) is in the table
    from analysis.report import case_records, load_sweep
    ds = load_sweep(tmp_path)
    recs = case_records(ds)
    ds.close()
    assert abs(recs[0].stats.mean - 100) < 5 and abs(recs[1].stats.mean - 200) < 8
    assert 80 < recs[0].linear_force < 150       # linear theory at 1.0 Hz, A = 15 mm
    assert f"{recs[0].stats.mean:.1f}" in text


def test_analyze_user_mistakes(tmp_path, capsys):
    from analysis.cli import add_analyze_arguments, analyze_main

    p = argparse.ArgumentParser()
    add_analyze_arguments(p)
    assert analyze_main(p.parse_args([str(tmp_path / "nope")])) == 2
    assert analyze_main(p.parse_args([str(tmp_path)])) == 2          # a folder without sweep.nc
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "sweep.nc" in err[1]
    assert not (tmp_path / "analysis").exists()


def test_theory_json_of_a_rolling_job(capsys):
    """A rolling job's cases get the roll's linear lateral force (inertial and tank frame) beside the sway's."""
    from analysis.cli import theory_main
    from analysis.linear import roll_force_amplitude
    from solver import config_from_dict

    job = Path(__file__).resolve().parent.parent / "jobs" / "roll_box_2d.toml"
    assert theory_main(_theory_args(job, "--json")) == 0
    out = json.loads(capsys.readouterr().out)
    assert [c["roll_frequency"] for c in out["cases"]] == [0.9, 1.0, 1.1]
    cfg = config_from_dict({"tank": {"shape": "box", "length": 0.6, "height": 0.4, "fill": 0.3}})
    for c in out["cases"]:
        assert c["linear_force_amplitude_n"] == 0.0          # no translation
        for frame in ("inertial", "tank"):
            want = roll_force_amplitude(cfg, c["roll_frequency"], 0.05, frame=frame)
            assert c[f"linear_roll_force_amplitude_{frame}_n"] == pytest.approx(want, rel=1e-12)


def test_phase_locked_noise_splits_impacts_from_noise():
    """A 10-ms impact at the same phase every period and white noise, on a sway force: the split finds each."""
    rng = np.random.default_rng(3)
    t = np.arange(1, 2001) * 0.005
    f = 1.2
    base = 200 * np.sin(2 * np.pi * f * t)
    pulse = 120 * np.exp(-((((t * f) % 1) - 0.3) / 0.012) ** 2)
    noise = 20 * rng.standard_normal(t.size)
    late = t >= 2.0

    def above(x):   # what the split should find: the rms of each part above the 4 f low-pass
        return float(np.sqrt(np.mean((x - lowpass(t, x, 4 * f))[late] ** 2)))

    both = phase_locked_noise(t, base + pulse + noise, f, t_start=2.0)
    assert both["periods"] == 9
    assert both["phase_locked"] == pytest.approx(above(pulse), rel=0.1)
    assert both["not_locked"] == pytest.approx(above(noise), rel=0.1)
    assert both["noise"] ** 2 == pytest.approx(both["phase_locked"] ** 2 + both["not_locked"] ** 2)
    only_noise = phase_locked_noise(t, base + noise, f, t_start=2.0)
    assert only_noise["phase_locked"] < 0.2 * only_noise["noise"]
    only_pulse = phase_locked_noise(t, base + pulse, f, t_start=2.0)
    assert only_pulse["not_locked"] < 0.2 * only_pulse["noise"]
    assert math.isnan(phase_locked_noise(t[:300], base[:300], f)["noise"])   # under 3 periods


def test_phase_rms_finds_the_part_of_the_period_that_holds_an_impact():
    """White noise everywhere and a pulse at phase 0.3 every period: the pulse's tenth carries it, the others the
    noise's rms alone."""
    from analysis.peaks import phase_rms
    rng = np.random.default_rng(5)
    f = 1.2
    t = np.arange(1, 20001) * 0.001
    noise = 4.0 * rng.standard_normal(t.size)
    pulse = 100.0 * np.exp(-((((t * f) % 1) - 0.35) / 0.01) ** 2)
    rms = phase_rms(t, noise + pulse, f, t_start=2.0)
    assert len(rms) == 10
    assert int(np.argmax(rms)) == 3 and rms[3] > 5 * 4.0
    quiet = [r for k, r in enumerate(rms) if k not in (2, 3, 4)]
    assert all(r == pytest.approx(4.0, rel=0.15) for r in quiet)
    # the bins' squares, weighted by their samples, give the whole window's mean square
    late = t >= 2.0
    b = ((t[late] * f) % 1 * 10).astype(int)
    w = np.bincount(b, minlength=10) / late.sum()
    assert float(np.sum(w * np.square(rms))) == pytest.approx(float(np.mean((noise + pulse)[late] ** 2)))
    assert all(math.isnan(r) for r in phase_rms(t[:5], noise[:5], f, bins=10000)[5000:5010])


def test_band_rms_puts_each_sine_in_its_band():
    from analysis.peaks import band_rms
    t = np.arange(0.0, 10.0, 1e-3)
    rng = np.random.default_rng(3)
    x = 5.0 + 3.0 * np.sin(2 * np.pi * 7.0 * t) + 2.0 * np.sin(2 * np.pi * 30.0 * t + 1.0)
    low, mid, high = band_rms(t, x, [4.8, 10.0, 20.0, 50.0])
    assert low == pytest.approx(3.0 / math.sqrt(2), rel=1e-6)
    assert mid < 1e-9
    assert high == pytest.approx(2.0 / math.sqrt(2), rel=1e-6)
    # with noise: the bands' squares add up to the variance of the window (Parseval), whatever the content
    y = x + rng.standard_normal(t.size)
    edges = [0.0, 4.8, 20.0, 100.0, 600.0]
    parts = band_rms(t, y, edges, t_start=2.0)
    assert sum(p * p for p in parts) == pytest.approx(np.var(y[t >= 2.0]), rel=1e-9)
    assert band_rms(t, y, [600.0, 700.0]) == [0.0]          # above the Nyquist frequency


def test_coarser_means_are_the_means_over_the_longer_interval():
    """1-ms interval means of a fixed-step series, averaged by coarser_means, are its 5-ms interval means."""
    from analysis.peaks import coarser_means
    rng = np.random.default_rng(11)
    dt, steps = 1.25e-4, 8 * 1000 + 8 * 3                       # 1.003 s: a tail shorter than a 5-ms block
    step_t = dt * np.arange(1, steps + 1)
    step_f = np.sin(2 * np.pi * 1.2 * step_t)[:, None] * [1.0, -2.0] + rng.standard_normal((steps, 2))
    first = np.array([[0.3, 0.4]])                              # the t = 0 sample
    def means(per):                                             # the driver's samples: mean over each interval
        n = steps // per * per
        return (np.concatenate([[0.0], step_t[per - 1:n:per]]),
                np.concatenate([first, step_f[:n].reshape(-1, per, 2).mean(1)]))
    t1, f1 = means(8)                                           # 1-ms means
    t5, f5 = means(40)                                          # 5-ms means
    tc, fc = coarser_means(t1, f1, 5e-3)
    assert tc.shape == t5.shape and np.allclose(tc, t5, rtol=0, atol=1e-12)
    assert np.allclose(fc, f5, rtol=0, atol=1e-12)
    t_same, f_same = coarser_means(t5, f5, 5e-3)                # already at the interval: unchanged
    assert np.array_equal(t_same, t5) and np.array_equal(f_same, f5)


def test_impact_impulses_find_each_half_periods_impact_and_its_impulse():
    """Pulses of known impulse, one in each half period, narrower than a sample, on white noise: each is found at its
    time, its impulse recovered, and the impulses-only rms is what pulses of impulse / interval in one sample give."""
    from analysis.peaks import impact_impulses
    rng = np.random.default_rng(7)
    f, dt = 1.2, 0.005
    t = np.arange(1, 2001) * dt                       # 10 s of 5-ms means
    x = 2.0 * rng.standard_normal(t.size)
    half = 0.5 / f
    kicks = {k: 0.2 + 0.05 * (k % 3) for k in range(24)}    # [N s]
    at = {}
    for k, j in kicks.items():
        i = int(np.argmin(np.abs(t - (k * half + 0.37 * half))))
        x[i] += j / dt                                 # the whole impulse in one 5-ms mean
        at[k] = t[i]
    out = impact_impulses(t, x, f, t_start=2.0, t_end=8.0)
    ks = [k for k in kicks if k * half >= 2.0 - 1e-9 and (k + 1) * half <= 8.0 + 1e-9]
    assert out["times"] == pytest.approx([at[k] for k in ks])
    # five noise samples in each +-10 ms window: 3 standard deviations of their sum
    assert out["impulses"] == pytest.approx([kicks[k] for k in ks], abs=3 * 2.0 * math.sqrt(5) * dt)
    assert out["interval"] == pytest.approx(dt)
    window = (t >= 2.0) & (t <= 8.0)
    expected = math.sqrt(sum((kicks[k] / dt) ** 2 for k in ks) / window.sum())
    assert out["impulse_only_rms"] == pytest.approx(expected, rel=0.05)
