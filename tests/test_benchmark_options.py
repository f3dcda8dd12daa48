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


def test_stress_cases_take_the_step_per_spacing():
    """benchmarks.stress runs at the defaults' dt / l0 (0.1 s/m): the base step 1e-3 s at l0 = 0.01 (quick:
    2e-3 s at 0.02), the dt ladder at 2 and 4 times it, the fine case at K times its own spacing; K = 0.05 gives
    the base step of the suite before 2026-12-24 (5e-4 s at l0 = 0.01)."""
    from benchmarks.convergence import defaults_step_per_spacing
    from benchmarks.stress import stress_cases
    k = defaults_step_per_spacing()
    assert k == pytest.approx(0.1)
    for quick, base_l0, fine_l0 in ((False, 0.01, 0.0075), (True, 0.02, 0.0125)):
        steps = {name: (tab["numerics"]["spacing"], tab["numerics"]["dt"]) for name, tab in stress_cases(quick, k)}
        base = k * base_l0
        assert steps["resonance"] == (base_l0, pytest.approx(base))
        ladder = sorted(dt for name, (_, dt) in steps.items() if name.startswith("dt_"))
        assert ladder == [pytest.approx(2 * base), pytest.approx(4 * base)]
        assert steps["fine"] == (fine_l0, pytest.approx(k * fine_l0))
        assert steps["coarse"] == (0.03, pytest.approx(base))
    # every case runs the fixed step first (the solver's default step is adaptive since 2026-12-24)
    assert all(tab["numerics"]["adaptive_dt"] is False for _, tab in stress_cases(True, k))
    before = dict(stress_cases(False, 0.05))
    assert before["resonance"]["numerics"]["dt"] == pytest.approx(5e-4)
    assert before["fine"]["numerics"]["dt"] == pytest.approx(3.75e-4)


@pytest.mark.parametrize("module, argv, message", [
    ("stress", ["--step-per-spacing", "0"], "--step-per-spacing must be > 0"),
    ("accuracy", ["--step-per-spacing", "-1"], "--step-per-spacing must be > 0"),
    ("accuracy", ["--fixed-dt", "0"], "--fixed-dt must be > 0"),
    ("accuracy", ["--fixed-dt", "5e-4", "--step-per-spacing", "0.1"], "not allowed with argument"),
])
def test_stress_and_accuracy_step_options_reject_bad_input(module, argv, message, capsys):
    import importlib
    main = importlib.import_module(f"benchmarks.{module}").main
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_noise_sweeps_name_the_settings_in_which_the_runs_differ():
    """`noise --sweeps` compares runs of different defaults: the table and the labels must say which setting
    differs, or two runs at the same l0, dt and seed read as one configuration."""
    from benchmarks import noise
    base = {"spacing_m": 0.0025, "dt_s": 2.5e-4, "seed": 2, "n_fluid": 1, "device": "cpu", "t_end_s": 5.0,
            "peak_wall_n": 200.0, "noise_wall_n": 20.0, "noise_momentum_n": 20.0, "peak_wall_to_n": 200.0,
            "noise_wall_to_n": 20.0, "noise_quietest_tenth_to_n": 8.0, "band_rms_n": [1.0], "cg_iterations": 1.0,
            "wall_s": 1.0, "courant_max": 0.5, "adaptive_dt": True}
    rows = [dict(base, divergence_wall_velocity="body"), dict(base, divergence_wall_velocity="rest")]
    assert noise.sweep_settings(rows) == ["divergence_wall_velocity"]
    table = noise.summarise_sweeps(rows).splitlines()
    assert "| walls |" in table[0] and "| body |" in table[2] and "| rest |" in table[3]
    assert "| 8.0 (4.0 %) |" in table[2]
    assert all(line.count("|") == table[0].count("|") for line in table)
    # a row from before the key existed reads as its value then
    old = dict(base, divergence_wall_velocity="rest")
    del old["divergence_wall_velocity"]
    assert noise.sweep_settings([old, rows[1]]) == []
    # the collision model's reach: a run without the key ran at 0.5 l0
    assert noise.sweep_settings([dict(rows[0], collision_distance=0.4), rows[0]]) == ["collision_distance"]
    assert "| collision [l0] |" in noise.summarise_sweeps([dict(rows[0], collision_distance=0.4), rows[0]]).splitlines()[0]
    assert noise.sweep_settings([dict(rows[0], restitution=0.0), rows[0]]) == ["restitution"]
