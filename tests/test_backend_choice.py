"""Choosing the backend: 'auto' takes the GPU only when the CuPy backend agrees with the NumPy reference."""

import io

import pytest

import solver.backend as backend_mod
from conftest import TINY
from solver import make_backend
from solver.backend_numpy import NumpyBackend


@pytest.fixture(autouse=True)
def fresh_self_check():
    backend_mod.cupy_self_check.cache_clear()
    yield
    backend_mod.cupy_self_check.cache_clear()


def test_self_check_fails_cleanly_without_a_gpu():
    if backend_mod.gpu_available()[0]:
        pytest.skip("a GPU is present: tests/test_gpu_backend.py checks the CuPy backend")
    passed, why = backend_mod.cupy_self_check(None)
    assert not passed and "cupy" in why.lower()


def test_auto_falls_back_to_numpy_when_the_self_check_fails(monkeypatch, capsys):
    monkeypatch.setattr(backend_mod, "gpu_available", lambda: (True, "ok"))
    monkeypatch.setattr(backend_mod, "cupy_self_check", lambda device=None: (False, "kernels disagree"))
    be = make_backend("auto")
    assert isinstance(be, NumpyBackend)
    assert "self-check" in capsys.readouterr().err


def test_sweep_on_auto_runs_on_numpy_when_the_gpu_backend_fails_its_check(monkeypatch, tmp_path):
    from sweepmps import runner
    from sweepmps.dataset import open_netcdf
    from sweepmps.jobfile import load_job

    monkeypatch.setattr(runner, "pick_device", lambda backend, local_rank: ("cupy", 0))
    monkeypatch.setattr(backend_mod, "cupy_self_check", lambda device=None: (False, "kernels disagree"))
    job = load_job(TINY, ["numerics.t_end=0.05", "excitation.frequency=[1.0]"])
    log = io.StringIO()
    assert runner.run_job(job, tmp_path / "out", backend="auto", stream=log) == 0
    assert "failed its self-check" in log.getvalue()
    ds = open_netcdf(tmp_path / "out" / "sweep.nc")
    assert list(ds["backend"].values) == ["numpy"] and list(ds["status"].values) == ["ok"]
