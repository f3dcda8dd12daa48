"""MPI distribution: 2 ranks vs 1, kill and resume, failure isolation, more ranks than cases."""

import sys
import time

import numpy as np
import pytest

from conftest import TINY, run_and_kill_when
from sweepmps.dataset import open_netcdf

pytestmark = pytest.mark.mpi
SERIES = ["force", "force_momentum", "probe_pressure", "elevation", "kinetic_energy", "volume", "cg_iterations",
          "tank_displacement", "n_surface"]


def test_two_ranks_equal_one_rank(run_cli, tmp_path, tiny_baseline):
    _, base = tiny_baseline
    out = tmp_path / "mpi2"
    t0 = time.perf_counter()
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", n=2)
    wall = time.perf_counter() - t0
    assert r.returncode == 0, r.stderr
    assert "[rank 0 " in r.stderr and "[rank 1 " in r.stderr          # no idle master
    ds = open_netcdf(out / "sweep.nc")
    assert list(ds["status"].values) == ["ok"] * 3
    assert list(ds["case_id"].values) == list(base["case_id"].values)
    for v in SERIES:
        np.testing.assert_array_equal(ds[v].values, base[v].values, err_msg=v)
    print(f"2-rank tiny sweep: {wall:.2f} s")


def test_kill_and_resume(mpiexec, run_cli, tmp_path, tiny_baseline):
    _, base = tiny_baseline
    out = tmp_path / "killed"
    cmd = [mpiexec, "-n", "2", sys.executable, "-m", "sweepmps.cli", "run", str(TINY), "--out", str(out),
           "--backend", "numpy"]

    def case_and_checkpoint():
        cases = list((out / "cases").glob("*.nc")) if (out / "cases").is_dir() else []
        ckpts = list((out / "checkpoints").glob("*.h5")) if (out / "checkpoints").is_dir() else []
        return bool(cases and ckpts)

    had_checkpoint = run_and_kill_when(cmd, case_and_checkpoint, env={"SWEEPMPS_SAMPLE_DELAY": "0.03"}, poll=0.02)
    time.sleep(0.3)
    # a checkpoint seen before the kill may belong to a case that finished (and removed it) before the
    # kill landed: the resumed run must resume exactly the checkpoints left after it
    had_checkpoint = had_checkpoint and any((out / "checkpoints").glob("*.h5"))
    done = {f.name: f.stat().st_mtime_ns for f in (out / "cases").glob("*.nc")}
    assert 1 <= len(done) < 3
    r = run_cli("gather", out)                    # gather what exists: the rest is unfinished
    assert r.returncode == 0, r.stderr
    st = list(open_netcdf(out / "sweep.nc")["status"].values)
    assert st.count("ok") == len(done) and st.count("unfinished") == 3 - len(done)
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", n=2)
    assert r.returncode == 0, r.stderr
    assert f"{len(done)} case(s) already done" in r.stderr
    if had_checkpoint:
        assert "resuming at t =" in r.stderr
    for name, mt in done.items():
        assert (out / "cases" / name).stat().st_mtime_ns == mt, f"{name} was recomputed"
    ds = open_netcdf(out / "sweep.nc")
    assert list(ds["status"].values) == ["ok"] * 3
    for v in SERIES:
        np.testing.assert_array_equal(ds[v].values, base[v].values, err_msg=v)


def test_one_case_fails_others_finish(run_cli, tmp_path):
    out = tmp_path / "fail"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", n=2, env={"SWEEPMPS_FAIL_CASE": "frequency=1.2_"})
    assert r.returncode == 1
    ds = open_netcdf(out / "sweep.nc")
    st = list(ds["status"].values)
    assert st[0] == "ok" and st[2] == "ok"
    assert st[1].startswith("failed: RuntimeError: injected failure")
    f = ds["force"].values
    assert np.isfinite(f[0]).all() and np.isfinite(f[2]).all()
    n_ok = np.isfinite(f[1, :, 1]).sum()
    assert 3 <= n_ok < f.shape[1]           # the partial series up to the failure is kept
    # the rerun (hook off) only reruns the failed case
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", n=2)
    assert r.returncode == 0 and "2 case(s) already done" in r.stderr
    assert list(open_netcdf(out / "sweep.nc")["status"].values) == ["ok"] * 3


def test_more_ranks_than_cases(run_cli, tmp_path):
    out = tmp_path / "few"
    r = run_cli("run", TINY, "--out", out, "--backend", "numpy", "--set", "excitation.frequency=[1.0, 1.2]",
                "--set", "numerics.t_end=0.1", n=3)
    assert r.returncode == 0, r.stderr
    ds = open_netcdf(out / "sweep.nc")
    assert list(ds["status"].values) == ["ok", "ok"]


def test_bad_input_under_mpi_one_line(run_cli, tmp_path):
    out = tmp_path / "bad"
    r = run_cli("run", TINY, "--out", out, "--set", "numerics.spacing=-1", n=2)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "numerics.spacing" in r.stderr
    assert not out.exists()
