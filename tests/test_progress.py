"""The progress lines of a run whose stderr is not a terminal (a batch job's log)."""

import io
import types

import pytest

from sweepmps.progress import Reporter


class _Clock:
    """A settable stand-in for time.perf_counter."""

    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


@pytest.fixture
def clock(monkeypatch):
    c = _Clock()
    monkeypatch.setattr("sweepmps.progress.time.perf_counter", c)
    return c


def test_a_log_gets_progress_lines_at_the_interval_with_the_time_left(clock):
    case = types.SimpleNamespace(case_id="frequency=1.2_abc")
    log = io.StringIO()
    rep = Reporter(types.SimpleNamespace(rank=0, size=1), "cpu", [case], {case.case_id: {"cost": 1.0}},
                   stream=log, log_interval=60.0)
    rep.started(0, case)
    rep.progress(case, 0.0, 5.0)          # the first sample starts the case's clock
    clock.now += 30.0
    rep.progress(case, 0.5, 5.0)          # before the interval: nothing
    assert log.getvalue().count("\n") == 1
    clock.now += 30.0
    rep.progress(case, 1.0, 5.0)          # 1 s simulated in 60 s of wall: 4 s left take 240 s
    lines = log.getvalue().splitlines()
    assert len(lines) == 2
    assert lines[1] == "[rank 0 cpu] frequency=1.2_abc t = 1.000/5 s (20.0 %), about 4m00s left for this case"
    assert "\r" not in log.getvalue()     # no bar in a file


def test_a_resumed_case_counts_its_rate_from_where_it_resumed(clock):
    case = types.SimpleNamespace(case_id="c")
    log = io.StringIO()
    rep = Reporter(types.SimpleNamespace(rank=1, size=2), "gpu1", [case], {"c": {"cost": 1.0}},
                   stream=log, log_interval=10.0)
    rep.started(0, case, resumed_at=4.0)
    rep.progress(case, 4.0, 6.0)
    clock.now += 100.0
    rep.progress(case, 5.0, 6.0)
    assert log.getvalue().splitlines()[-1].endswith("t = 5.000/6 s (83.3 %), about 1m40s left for this case")
