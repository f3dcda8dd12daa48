"""The command line end to end, in one process: a tiny sweep, reproducibility and every kind of bad input."""

import json
import sys

import numpy as np
import pytest

from conftest import TINY, run_and_kill_when
from sweepmps.dataset import open_netcdf

SERIES = ["force", "force_momentum", "probe_pressure", "elevation", "kinetic_energy", "volume", "cg_iterations",
          "cg_residual", "dt", "tank_displacement", "n_surface"]
SCALARS = ["peak_force", "status", "backend", "device", "wall_time", "n_fluid", "n_particles", "case_id", "config"]
PEAKS = ["--set", "numerics.t_end=1.0", "--set", "excitation.frequency=[4.5, 5.0]", "--set", "excitation.amplitude=0.003"]


def test_tiny_sweep_end_to_end(run_cli, tmp_path):
    out = tmp_path / "out"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", *PEAKS)
    assert r.returncode == 0, r.stderr
    ds = open_netcdf(out / "sweep.nc")
    assert dict(ds.sizes)["frequency"] == 2 and ds.sizes["component"] == 3
    assert ds.sizes["time"] == 101
    np.testing.assert_allclose(ds["time"].values, np.arange(101) * 0.01)
    for v in SERIES:
        assert ds[v].dims[:2] == ("frequency", "time"), v
        assert "units" in ds[v].attrs and "long_name" in ds[v].attrs
    assert ds["force"].dims == ("frequency", "time", "component")
    for v in SCALARS:
        assert ds[v].dims == ("frequency",), v
    assert list(ds["status"].values) == ["ok", "ok"]
    assert np.isfinite(ds["peak_force"].values).all() and (ds["peak_force"].values > 0).all()
    assert ds["force"].attrs["units"] == "N"
    assert json.loads(str(ds["config"].values[0]))["excitation"]["frequency"] == 4.5
    assert "sweepmps_version" in ds.attrs and "created" in ds.attrs and "[tank]" in ds.attrs["job_text"]
    assert len(list((out / "cases").glob("*.nc"))) == 2 and not list((out / "checkpoints").iterdir())
    # gather again at any time
    r = run_cli("gather", out)
    assert r.returncode == 0, r.stderr
    ds2 = open_netcdf(out / "sweep.nc")
    np.testing.assert_array_equal(ds2["force"].values, ds["force"].values)


def test_same_job_twice_gives_identical_values(run_cli, tmp_path, tiny_baseline):
    _, a = tiny_baseline
    out = tmp_path / "again"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy")
    assert r.returncode == 0, r.stderr
    b = open_netcdf(out / "sweep.nc")
    for v in SERIES + ["peak_force", "n_fluid", "n_particles"]:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    assert list(a["case_id"].values) == list(b["case_id"].values)
    # and into the same folder: nothing to do
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()}
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy")
    assert r.returncode == 0 and "3 case(s) already done" in r.stderr
    assert {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()} == mtimes
    # --force reruns every case
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", "--force")
    assert r.returncode == 0 and "already done" not in r.stderr
    new = {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()}
    assert all(new[k] != mtimes[k] for k in mtimes)


def test_only_runs_part_of_the_job_into_its_folder(run_cli, tmp_path, tiny_baseline):
    """--only runs the chosen cases into the whole job's folder: the others are gathered as unfinished,
    and a later run without it does only those, with the same values as one run of the whole job."""
    _, whole = tiny_baseline
    out = tmp_path / "part"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", "--only", "excitation.frequency=1.2")
    assert r.returncode == 0, r.stderr
    assert "1/3 case(s) ok, 2 still to run" in r.stderr
    ds = open_netcdf(out / "sweep.nc")
    assert list(ds["status"].values) == ["unfinished", "ok", "unfinished"]
    assert len(list((out / "cases").glob("*.nc"))) == 1
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", "--dry-run",
                "--only", "excitation.frequency=1.0", "--only", "excitation.frequency=1.4")
    assert r.returncode == 0 and "2 case(s)" in r.stdout and "frequency=1.2_" not in r.stdout
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy")
    assert r.returncode == 0 and "1 case(s) already done" in r.stderr and "3/3 case(s) ok" in r.stderr
    ds = open_netcdf(out / "sweep.nc")
    for v in SERIES + ["peak_force"]:
        np.testing.assert_array_equal(ds[v].values, whole[v].values, err_msg=v)


def test_dry_run_writes_nothing(run_cli, tmp_path):
    out = tmp_path / "dry"
    r = run_cli("run", TINY, "--out", out, "--dry-run")
    assert r.returncode == 0, r.stderr
    assert "frequency=1.2_" in r.stdout and "235" in r.stdout and "cost" in r.stdout
    assert not out.exists()


def _bad(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def _tiny_with(tmp_path, old, new):
    return _bad(tmp_path, "job.toml", TINY.read_text().replace(old, new))


@pytest.mark.parametrize("make,extra,needle", [
    (lambda d: _tiny_with(d, "spacing = 0.03", "spacng = 0.03"), (), "numerics.spacng"),
    (lambda d: _bad(d, "job.toml", TINY.read_text() + "\n[extras]\na = 1\n"), (), "extras"),
    (lambda d: _tiny_with(d, "spacing = 0.03", 'spacing = "fine"'), (), "numerics.spacing"),
    (lambda d: _tiny_with(d, "spacing = 0.03", "spacing = -1"), (), "numerics.spacing"),
    (lambda d: _tiny_with(d, "frequency = [1.0, 1.2, 1.4]", "frequency = [1.0, 1.2, -1.4]"), (), "excitation.frequency"),
    (lambda d: _bad(d, "job.toml", "this is [not toml"), (), "not a valid TOML"),
    (lambda d: d / "missing.toml", (), "missing.toml"),
    (lambda d: TINY, ("--set", "numerics.dt"), "KEY=VALUE"),
    (lambda d: TINY, ("--set", "numerics.dt=-1e-3"), "numerics.dt"),
    (lambda d: TINY, ("--set", "output.interval=1e-4"), "output.interval"),
    (lambda d: TINY, ("--set", "output.probes=[[0.1, 0.2, 0.3]]"), "output.probes"),
    (lambda d: TINY, ("--only", "excitation.frequency"), "KEY=VALUE"),
    (lambda d: TINY, ("--only", "excitation.amplitude=0.01"), "not a swept key"),
    (lambda d: TINY, ("--only", "excitation.frequency=9.9"), "no case of the job matches"),
])
def test_bad_input_one_line_exit_2_nothing_written(run_cli, tmp_path, make, extra, needle):
    out = tmp_path / "out"
    r = run_cli("run", make(tmp_path), "--out", out, *extra)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert needle in lines[0] and "Traceback" not in r.stderr
    assert not out.exists()


def test_unwritable_output_folder(run_cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a regular file")
    r = run_cli("run", TINY, "--out", blocker / "sub" / "out")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "not a folder" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("run", TINY, "--out", blocker)
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_folder_of_another_job_is_refused(run_cli, tmp_path, tiny_baseline):
    import shutil

    src, _ = tiny_baseline
    out = tmp_path / "other"
    shutil.copytree(src, out)
    before = sorted((p.name, p.stat().st_mtime_ns) for p in out.rglob("*"))
    r = run_cli("run", TINY, "--out", out, "--set", "numerics.t_end=0.2")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "different job" in r.stderr
    assert sorted((p.name, p.stat().st_mtime_ns) for p in out.rglob("*")) == before


def test_gather_errors(run_cli, tmp_path):
    r = run_cli("gather", tmp_path)
    assert r.returncode == 2 and "no job.json" in r.stderr and "Traceback" not in r.stderr


def test_checkpoint_resume_equals_uninterrupted(run_cli, tmp_path, tiny_baseline):
    """Every case crashes after its first checkpoint (test hook); the rerun resumes from it."""
    _, base = tiny_baseline
    out = tmp_path / "resume"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy",
                env={"SWEEPMPS_FAIL_CASE": "*", "SWEEPMPS_FAIL_AT": "16"})
    assert r.returncode == 1
    ds = open_netcdf(out / "sweep.nc")
    assert all(s.startswith("failed: RuntimeError: injected failure") for s in ds["status"].values)
    assert len(list((out / "checkpoints").glob("*.h5"))) == 3
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy")
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("resuming at t = 0.100 s") == 3
    ds = open_netcdf(out / "sweep.nc")
    assert list(ds["status"].values) == ["ok"] * 3
    for v in SERIES:
        np.testing.assert_array_equal(ds[v].values, base[v].values, err_msg=v)
    assert not list((out / "checkpoints").iterdir())


def test_periodic_stop_and_snapshots(run_cli, tmp_path):
    import h5py

    out = tmp_path / "per"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", "--set", "excitation.frequency=[5.0]",
                "--set", "excitation.amplitude=0.003", "--set", "numerics.t_end=3.0",
                "--set", "run.stop_when_periodic=true", "--set", "run.periodic_periods=2",
                "--set", "run.periodic_tolerance=0.5", "--set", "output.snapshot_interval=0.1")
    assert r.returncode == 0, r.stderr
    ds = open_netcdf(out / "sweep.nc")
    t_stop = float(ds["simulated_time"].values[0])
    assert 1.0 <= t_stop < 3.0 - 1e-9      # 3 warm-up + 2 compared periods = 1.0 s at 5 Hz
    (snap,) = (out / "snapshots").glob("*.h5")
    with h5py.File(snap) as h:
        assert len(h) >= 10
        g = h["000001"]
        assert set(g) == {"position", "velocity", "pressure", "type", "number_density", "free_surface",
                          "position_xyz", "velocity_xyz"}
        assert g["position"].shape[0] == g["type"].shape[0] == g["pressure"].shape[0]
    assert snap.with_suffix(".xdmf").is_file()


def test_snapshots_open_as_an_xdmf_time_series(run_cli, tmp_path):
    """snapshots/<case>.xdmf, read with meshio, is the time series of the HDF5 snapshots beside it."""
    import h5py
    import meshio

    out = tmp_path / "xdmf"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", "--set", "excitation.frequency=[1.2]",
                "--set", "numerics.t_end=0.3", "--set", "output.snapshot_interval=0.1")
    assert r.returncode == 0, r.stderr
    ds = open_netcdf(out / "sweep.nc")
    cid = str(ds["case_id"].values[0])
    nf, nw = int(ds["n_fluid"].values[0]), int(ds["n_wall"].values[0])
    xdmf = out / "snapshots" / f"{cid}.xdmf"
    assert xdmf.is_file() and not list((out / "snapshots").glob(".*"))     # no temp file left behind
    with h5py.File(out / "snapshots" / f"{cid}.h5") as h, meshio.xdmf.TimeSeriesReader(xdmf) as reader:
        names = sorted(k for k in h if isinstance(h[k], h5py.Group))
        assert names == ["000000", "000001", "000002", "000003"] and reader.num_steps == 4
        arrays = {"velocity": 3, "pressure": 1, "number_density": 1, "type": 1, "free_surface": 1, "particle_id": 1}
        for k, name in enumerate(names):
            g = h[name]
            # meshio reads the points of one grid only (a fixed mesh): point it at step k's grid
            reader.mesh_grid = reader.collection[k]
            points, cells = reader.read_points_cells()
            t, point_data, _ = reader.read_data(k)
            assert t == g.attrs["time"] and abs(t - 0.1 * k) < 1e-9
            assert points.shape == (nf + nw, 3) and len(cells) == 1 and cells[0].type == "vertex"
            assert len(cells[0].data) == nf + nw
            np.testing.assert_array_equal(points[:, 0], 0.0)                # 2D: the (y, z) plane at x = 0
            np.testing.assert_array_equal(points[:, 1:], g["position"][()])
            if k == 0:
                walls = points[nf:]
            np.testing.assert_array_equal(points[nf:], walls)                # the tank's frame: walls at rest
            assert set(point_data) == set(arrays)
            for a, width in arrays.items():
                assert point_data[a].shape == ((nf + nw, 3) if width == 3 else (nf + nw,)), a
            np.testing.assert_array_equal(point_data["velocity"][:, 0], 0.0)
            np.testing.assert_array_equal(point_data["velocity"][:, 1:], g["velocity"][()])
            for a in ("pressure", "number_density", "type", "free_surface"):
                np.testing.assert_array_equal(point_data[a], g[a][()], err_msg=a)
            np.testing.assert_array_equal(point_data["particle_id"], np.arange(nf + nw))
            kind, surface = point_data["type"], point_data["free_surface"]
            assert (kind[:nf] == 0).all() and (kind[nf:] == 1).all()
            assert np.isin(surface[:nf], [0, 1]).all() and (surface[nf:] == 0).all() and surface.sum() > 0
            assert np.isfinite(point_data["number_density"]).all() and (point_data["number_density"][:nf] > 0).all()
            assert (point_data["velocity"][nf:] == 0).all()
    # Fig. 4 is drawn from these files
    r = run_cli("analyze", out)
    assert r.returncode == 0, r.stderr
    assert (out / "analysis" / "snapshots.png").stat().st_size > 1000


def test_a_killed_run_leaves_an_xdmf_file_that_opens(tmp_path):
    """The XDMF file is rewritten (atomically) after every snapshot: a run killed mid-way leaves one listing
    the snapshots written so far."""
    import h5py
    import meshio

    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "sweepmps.cli", "run", str(TINY), "--out", str(out), "--backend", "numpy",
           "--set", "excitation.frequency=[1.2]", "--set", "numerics.t_end=1.0", "--set", "output.snapshot_interval=0.05"]

    def rewritten_three_times():
        found = list((out / "snapshots").glob("*.xdmf")) if (out / "snapshots").is_dir() else []
        # kill just after a rewrite (the next snapshot is 5 delayed samples away)
        return bool(found) and found[0].read_text().count('GridType="Uniform"') >= 3

    run_and_kill_when(cmd, rewritten_three_times, env={"SWEEPMPS_SAMPLE_DELAY": "0.03"})
    (xdmf,) = (out / "snapshots").glob("*.xdmf")
    with h5py.File(xdmf.with_suffix(".h5")) as h:
        groups = sorted(k for k in h if isinstance(h[k], h5py.Group))
        times = [float(h[k].attrs["time"]) for k in groups]
    with meshio.xdmf.TimeSeriesReader(xdmf) as reader:
        assert 3 <= reader.num_steps == len(groups) < 20
        points, _ = reader.read_points_cells()
        got = [reader.read_data(k) for k in range(reader.num_steps)]
    assert [t for t, _, _ in got] == times
    assert all(d["pressure"].shape == (points.shape[0],) for _, d, _ in got)


def test_analyze_dispatch_reports_missing_module_or_runs(run_cli, tmp_path):
    r = run_cli("theory", TINY)
    assert r.returncode in (0, 2)
    if r.returncode == 2:
        assert "Traceback" not in r.stderr


def test_netcdf3_fallback_engine(run_cli, tmp_path):
    """Without h5netcdf/netCDF4 the files are netCDF3 (scipy); reading works the same."""
    out = tmp_path / "nc3"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", "--set", "numerics.t_end=0.05",
                env={"SWEEPMPS_NETCDF_ENGINE": "scipy"})
    assert r.returncode == 0, r.stderr
    assert (out / "sweep.nc").read_bytes()[:3] == b"CDF"
    ds = open_netcdf(out / "sweep.nc")
    assert ds.attrs["netcdf_engine"] == "scipy"
    assert list(ds["status"].values) == ["ok"] * 3 and ds["force"].shape == (3, 6, 3)
    assert str(ds["case_id"].values[1]).startswith("frequency=1.2_")


def test_cupy_backend_without_gpu_is_a_usage_error(run_cli, tmp_path):
    from solver.backend import gpu_available

    if gpu_available()[0]:
        pytest.skip("a GPU is usable here")
    out = tmp_path / "gpu"
    r = run_cli("run", TINY, "--out", out, "--backend", "cupy")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "cupy" in r.stderr
    assert "Traceback" not in r.stderr and not out.exists()


def test_snapshots_in_the_inertial_frame(run_cli, tmp_path):
    """output.snapshot_inertial: a rolling and swaying box's snapshots also hold the inertial-frame points,
    where the walls move rigidly (X = c + d + R (r - c), V = d' + R (omega x (r - c))), and a second XDMF
    file puts the grids on them; the tank-frame file is unchanged."""
    import h5py
    import meshio

    from solver import config_from_dict
    from solver.motion import make_motion

    out = tmp_path / "inertial"
    sets = ["tank.shape=box", "tank.length=0.3", "tank.height=0.2", "tank.fill=0.4", "numerics.spacing=0.02",
            "excitation.frequency=[1.5]", "excitation.amplitude=0.01", "excitation.roll_amplitude=0.1",
            "excitation.rotation_centre=[0.02, 0.05]", "numerics.t_end=0.2", "output.snapshot_interval=0.1",
            "output.snapshot_inertial=true"]
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", *[a for s in sets for a in ("--set", s)])
    assert r.returncode == 0, r.stderr
    ds = open_netcdf(out / "sweep.nc")
    cid = str(ds["case_id"].values[0])
    nf = int(ds["n_fluid"].values[0])
    tank_x, inertial_x = out / "snapshots" / f"{cid}.xdmf", out / "snapshots" / f"{cid}_inertial.xdmf"
    assert tank_x.is_file() and inertial_x.is_file()
    motion = make_motion(config_from_dict({"excitation": {"frequency": 1.5, "amplitude": 0.01,
                                                          "roll_amplitude": 0.1}}).excitation)
    c = np.array([0.02, 0.05])
    with h5py.File(out / "snapshots" / f"{cid}.h5") as h, meshio.xdmf.TimeSeriesReader(inertial_x) as reader:
        assert reader.num_steps == 3
        for k, name in enumerate(["000000", "000001", "000002"]):
            g = h[name]
            kin = motion.at(float(g.attrs["time"]))
            rot = kin.rotation[1:, 1:]
            walls = g["position"][nf:]
            want_x = c + kin.displacement[1:] + (walls - c) @ rot.T
            arm = walls - c
            want_v = kin.velocity[1:] + np.stack([-kin.omega[0] * arm[:, 1], kin.omega[0] * arm[:, 0]], 1) @ rot.T
            np.testing.assert_allclose(g["position_inertial"][nf:], want_x, atol=1e-12)
            np.testing.assert_allclose(g["velocity_inertial"][nf:], want_v, atol=1e-12)
            reader.mesh_grid = reader.collection[k]
            points, _ = reader.read_points_cells()
            _, point_data, _ = reader.read_data(k)
            np.testing.assert_array_equal(points[:, 1:], g["position_inertial"][()])
            np.testing.assert_array_equal(point_data["velocity"][:, 1:], g["velocity_inertial"][()])
            if k == 2:   # the tank has moved in the inertial frame
                assert np.abs(points[nf:, 1:] - g["position"][nf:]).max() > 1e-3


def test_one_blas_thread_unless_the_user_set_one(monkeypatch, tmp_path):
    from sweepmps import cli

    assert cli.one_blas_thread({}) == {v: "1" for v in cli.BLAS_THREAD_VARIABLES}
    assert cli.one_blas_thread({"OMP_NUM_THREADS": "4"}) == {}     # a batch script's own setting stands
    for v in cli.BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(v, raising=False)
    assert cli.main(["gather", str(tmp_path / "none")]) == 2       # main sets them before anything loads
    assert all(cli.os.environ[v] == "1" for v in cli.BLAS_THREAD_VARIABLES)
