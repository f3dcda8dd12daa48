"""The benchmarks' study options that change what runs (benchmarks/convergence.py): each reaches every run's
configuration and the result's label, and a contradictory pair is a one-line error."""

import pytest

from benchmarks import convergence


def test_dt_per_spacing_sets_every_runs_step_and_the_label(monkeypatch):
    monkeypatch.delenv(convergence.SET_ENV, raising=False)
    monkeypatch.setenv(convergence.DT_ENV, "0.1")
    for spacing in (0.02, 0.01, 0.005):
        cfg = convergence._cfg(convergence.CYL, {"spacing": spacing, "dt": 5e-4, "t_end": 1.0}, {}, False)
        assert cfg.numerics.dt == pytest.approx(0.1 * spacing)
    assert convergence.set_suffix() == "-dt-0.1-l0"
    monkeypatch.delenv(convergence.DT_ENV)
    # without it: the current defaults' ratio dt / l0 (0.1) at every spacing, the study's own step with --old
    for spacing in (0.02, 0.01, 0.005):
        cfg = convergence._cfg(convergence.CYL, {"spacing": spacing, "dt": 5e-4, "t_end": 1.0}, {}, False)
        assert cfg.numerics.dt == pytest.approx(0.1 * spacing)
        cfg = convergence._cfg(convergence.CYL, {"spacing": spacing, "dt": 5e-4, "t_end": 1.0}, {}, True)
        assert cfg.numerics.dt == 5e-4
    assert convergence.set_suffix() == ""
    # --set dt=... fixes the step of every run
    monkeypatch.setenv(convergence.SET_ENV, '{"dt": 2.5e-4}')
    cfg = convergence._cfg(convergence.CYL, {"spacing": 0.02, "dt": 5e-4, "t_end": 1.0}, {}, False)
    assert cfg.numerics.dt == 2.5e-4


@pytest.mark.parametrize("argv, message", [(["--ensemble", "--dt-per-spacing", "0"], "must be positive"),
                                           (["--ensemble", "--dt-per-spacing", "0.1", "--set", "dt=1e-3"], "give one")])
def test_dt_per_spacing_rejects_bad_input_in_one_line(argv, message, capsys, monkeypatch):
    monkeypatch.delenv(convergence.DT_ENV, raising=False)
    with pytest.raises(SystemExit) as exc:
        convergence.main(argv)
    assert exc.value.code == 2 and message in capsys.readouterr().err
