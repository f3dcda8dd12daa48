"""Shared fixtures of the sweepmps tests: running the CLI in a subprocess, finding mpiexec."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from sweepmps.cli import one_blas_thread

# as `sweepmps run`: one BLAS thread per test worker (-n auto runs one per core), set before NumPy loads
os.environ.update(one_blas_thread(os.environ))

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "jobs" / "tiny_2d.toml"


def cli_env(**extra) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    for k in ("SWEEPMPS_FAIL_CASE", "SWEEPMPS_FAIL_AT", "SWEEPMPS_SAMPLE_DELAY", "SWEEPMPS_MPI"):
        env.pop(k, None)
    env.update({k: str(v) for k, v in extra.items()})
    return env


def run_and_kill_when(cmd, ready, *, env=None, timeout=60.0, poll=0.005) -> bool:
    """Start ``cmd`` (in its own process group), SIGKILL the group as soon as ``ready()`` is true (or at
    ``timeout`` s, or when it ends by itself); returns whether ``ready()`` was seen before the kill."""
    import signal
    import time

    p = subprocess.Popen(cmd, cwd=ROOT, env=cli_env(**(env or {})), stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True)
    deadline, seen = time.time() + timeout, False
    try:
        while time.time() < deadline and p.poll() is None:
            if ready():
                seen = True
                break
            time.sleep(poll)
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait(timeout=30)
    assert p.returncode != 0, "the run ended before it could be killed"
    return seen


def find_mpiexec() -> str | None:
    """mpiexec next to the interpreter (the mpich wheel's), else on PATH."""
    here = Path(sys.executable).parent / "mpiexec"
    if here.exists():
        return str(here)
    return shutil.which("mpiexec")


@pytest.fixture
def run_cli():
    """run_cli(*args, n=None, env={}, timeout=120) -> CompletedProcess of ``python -m sweepmps.cli``."""

    def run(*args, n=None, env=None, timeout=120):
        cmd = [sys.executable, "-m", "sweepmps.cli", *map(str, args)]
        if n is not None:
            mpiexec = find_mpiexec()
            if mpiexec is None:
                pytest.skip("mpiexec not found")
            cmd = [mpiexec, "-n", str(n), *cmd]
        return subprocess.run(cmd, cwd=ROOT, env=cli_env(**(env or {})), capture_output=True, text=True,
                              timeout=timeout)

    return run


@pytest.fixture
def mpiexec():
    m = find_mpiexec()
    if m is None:
        pytest.skip("mpiexec not found")
    return m


@pytest.fixture(scope="session")
def tiny_baseline(tmp_path_factory):
    """The tiny 2D sweep run once in one process: (output folder, loaded sweep.nc)."""
    from sweepmps.dataset import open_netcdf

    out = tmp_path_factory.mktemp("baseline") / "out"
    r = subprocess.run([sys.executable, "-m", "sweepmps.cli", "run", str(TINY), "--out", str(out),
                        "--backend", "numpy"], cwd=ROOT, env=cli_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return out, open_netcdf(out / "sweep.nc")
