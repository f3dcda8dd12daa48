"""The Python API (sweepmps.run / open / theory): the same results and messages as the command line."""

import io
import json
import os
import subprocess
import sys
import tomllib

import numpy as np
import pytest

import sweepmps
from conftest import ROOT, TINY, cli_env

SERIES = ["force", "force_momentum", "probe_pressure", "elevation", "kinetic_energy", "volume", "cg_iterations",
          "cg_residual", "dt", "tank_displacement", "n_surface"]
FAST = {"numerics.t_end": 0.1, "excitation.frequency": [1.0, 1.4]}
FAST_SET = ["--set", "numerics.t_end=0.1", "--set", "excitation.frequency=[1.0, 1.4]"]


def _mtimes(folder):
    return {p.name: p.stat().st_mtime_ns for p in (folder / "cases").iterdir()}


@pytest.fixture(scope="module")
def api_run(tmp_path_factory):
    """The tiny job, as a dict with typed overrides, run through sweepmps.run: (folder, Dataset, progress)."""
    out = tmp_path_factory.mktemp("api") / "out"
    log = io.StringIO()
    ds = sweepmps.run(tomllib.loads(TINY.read_text()), out=out, backend="numpy", overrides=FAST, stream=log)
    return out, ds, log.getvalue()


def test_import_is_cheap():
    code = ("import sys, sweepmps; heavy = sorted({m.split('.')[0] for m in sys.modules} "
            "& {'solver', 'scipy', 'xarray', 'numpy', 'sweepfiles', 'analysis'}); print(heavy)")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=cli_env(), capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"
    assert issubclass(sweepmps.JobError, ValueError)


def test_run_returns_the_same_dataset_as_the_cli(api_run, run_cli, tmp_path):
    out, ds, log = api_run
    assert dict(ds.sizes)["frequency"] == 2 and list(ds["frequency"].values) == [1.0, 1.4]
    assert ds["force"].dims == ("frequency", "time", "component") and ds.sizes["time"] == 11
    assert list(ds["status"].values) == ["ok", "ok"] and "wrote" in log
    assert (out / "sweep.nc").is_file() and len(list((out / "cases").glob("*.nc"))) == 2
    # the dict job and typed overrides are the job file and --set: the same cases, ids and values
    cli_out = tmp_path / "cli"
    r = run_cli("run", TINY, "--out", cli_out, "--backend", "numpy", *FAST_SET)
    assert r.returncode == 0, r.stderr
    cli = sweepmps.open(cli_out)
    assert ds.attrs["job_fingerprint"] == cli.attrs["job_fingerprint"]
    assert json.loads(ds.attrs["overrides"]) == json.loads(cli.attrs["overrides"])
    assert list(ds["case_id"].values) == list(cli["case_id"].values)
    for v in SERIES + ["peak_force", "n_fluid", "n_particles", "config"]:
        np.testing.assert_array_equal(ds[v].values, cli[v].values, err_msg=v)
    # the dict's text is the job file's tables, as TOML
    assert tomllib.loads(ds.attrs["job_text"]) == tomllib.loads(TINY.read_text())
    assert ds.attrs["job_path"] == "<job dict>"


def test_run_again_resumes_and_force_reruns(api_run):
    out, ds, _ = api_run
    before = _mtimes(out)
    log = io.StringIO()
    again = sweepmps.run(TINY, out=out, backend="numpy", overrides=["numerics.t_end=0.1",
                                                                   "excitation.frequency=[1.0, 1.4]"], stream=log)
    assert "2 case(s) already done" in log.getvalue() and "start" not in log.getvalue()
    assert _mtimes(out) == before
    np.testing.assert_array_equal(again["force"].values, ds["force"].values)
    log = io.StringIO()
    sweepmps.run(TINY, out=out, backend="numpy", overrides=FAST, force=True, stream=log)
    assert "already done" not in log.getvalue()
    assert all(_mtimes(out)[k] != t for k, t in before.items())


def test_run_only_part_of_the_job(api_run, tmp_path):
    """only=[KEY=VALUE]: the chosen case runs, the Dataset holds the whole job with the other unfinished."""
    _, ds, _ = api_run
    part = sweepmps.run(TINY, out=tmp_path / "part", backend="numpy", overrides=FAST,
                        only=["excitation.frequency=1.4"], stream=io.StringIO())
    assert list(part["status"].values) == ["unfinished", "ok"]
    np.testing.assert_array_equal(part["force"].values[1], ds["force"].values[1])
    with pytest.raises(sweepmps.JobError, match="no case"):
        sweepmps.run(TINY, out=tmp_path / "none", backend="numpy", overrides=FAST, only=["excitation.frequency=1.2"])
    assert not (tmp_path / "none").exists()


def test_open_gathers_without_sweep_nc(api_run, tmp_path):
    import shutil

    src, ds, _ = api_run
    out = tmp_path / "copy"
    shutil.copytree(src, out)
    (out / "sweep.nc").unlink()
    got = sweepmps.open(out)
    assert not (out / "sweep.nc").exists()               # open() reads; it writes nothing
    for v in SERIES + ["peak_force", "status", "case_id"]:
        np.testing.assert_array_equal(got[v].values, ds[v].values, err_msg=v)
    # sweep.nc is read while it is current; a case file or job.json newer than it: gathered afresh
    sweepmps.gather(out)
    (case,) = [p for p in (out / "cases").iterdir() if p.name.startswith("frequency=1.4_")]
    case.unlink()
    assert list(sweepmps.open(out)["status"].values) == ["ok", "ok"]
    t = (out / "sweep.nc").stat().st_mtime
    os.utime(out / "job.json", (t + 1, t + 1))
    assert list(sweepmps.open(out)["status"].values) == ["ok", "unfinished"]
    assert list(sweepmps.open(out / "sweep.nc")["status"].values) == ["ok", "ok"]    # a file: as it is
    with pytest.raises(sweepmps.JobError, match="no job.json"):
        sweepmps.open(tmp_path / "nothing")


def test_theory_matches_the_cli_json(run_cli):
    r = run_cli("theory", TINY, "--json", "--set", "tank.fill=0.4", "--set", "excitation.frequency=[1.0, 1.3]")
    assert r.returncode == 0, r.stderr
    got = sweepmps.theory(TINY, overrides={"tank.fill": 0.4, "excitation.frequency": [1.0, 1.3]})
    assert got == json.loads(r.stdout)
    assert len(got["natural_frequencies_hz"]) == 4 and len(got["cases"]) == 2


@pytest.mark.parametrize("job,overrides,cli_args,needle", [
    (TINY, {"numerics.spacng": 0.02}, ["--set", "numerics.spacng=0.02"], "numerics.spacng"),
    (TINY, {"numerics.dt": -1e-3}, ["--set", "numerics.dt=-1e-3"], "numerics.dt"),
    (TINY, ["numerics.dt"], ["--set", "numerics.dt"], "KEY=VALUE"),
    (ROOT / "jobs" / "missing.toml", None, [], "missing.toml"),
])
def test_mistakes_raise_the_cli_message(run_cli, tmp_path, job, overrides, cli_args, needle):
    out = tmp_path / "out"
    with pytest.raises(ValueError) as e:
        sweepmps.run(job, out=out, backend="numpy", overrides=overrides)
    assert isinstance(e.value, sweepmps.JobError) and needle in str(e.value) and "\n" not in str(e.value)
    assert not out.exists()
    r = run_cli("run", job, "--out", out, "--backend", "numpy", *cli_args)
    assert r.returncode == 2 and r.stderr.strip() == f"sweepmps: error: {e.value}"
    with pytest.raises(sweepmps.JobError, match=needle.replace(".", r"\.")):
        sweepmps.theory(job, overrides=overrides)


def test_dict_job_mistakes(tmp_path):
    with pytest.raises(sweepmps.JobError, match=r"numerics\.spacng"):
        sweepmps.run({"numerics": {"spacng": 0.02}}, out=tmp_path / "a")
    with pytest.raises(sweepmps.JobError, match="give out=DIR"):
        sweepmps.run(tomllib.loads(TINY.read_text()))
    with pytest.raises(sweepmps.JobError, match=r"numerics\.t_end: None"):
        sweepmps.run(TINY, out=tmp_path / "b", overrides={"numerics.t_end": None})
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


@pytest.mark.mpi
def test_run_under_mpiexec(mpiexec, tmp_path):
    out = tmp_path / "mpi"
    code = ("import json, sys, sweepmps; from sweepmps.mpi import world; "
            "ds = sweepmps.run(sys.argv[1], out=sys.argv[2], backend='numpy', overrides={'numerics.t_end': 0.05}); "
            "open(f'{sys.argv[2]}.rank{world().rank}', 'w').write(json.dumps(ds['status'].values.tolist()))")
    r = subprocess.run([mpiexec, "-n", "2", sys.executable, "-c", code, str(TINY), str(out)], cwd=ROOT,
                       env=cli_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "[rank 0 " in r.stderr and "[rank 1 " in r.stderr
    for rank in (0, 1):                                                # every rank gets the Dataset
        assert json.loads((tmp_path / f"mpi.rank{rank}").read_text()) == ["ok"] * 3
