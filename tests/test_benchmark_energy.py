"""benchmarks.energy's ledger reads every piece of the step it wraps, with the signs the physics gives them."""

import numpy as np

from benchmarks import energy


def test_energy_ledger_reads_each_step_and_its_sinks_take_energy():
    """The reference sway at l0 = 0.02 for 2.5 s, with the velocity filter on (every wrapped part of the step
    passes): over 2-2.5 s every piece's mean power is finite, the viscous term (nu and the filter: a symmetric
    Laplacian, walls at rest) and the collision model take energy and the hard wall's clamp adds none.  (The ledger once fell behind the viscous
    term's signature and stopped on the first step: this keeps it running.)"""
    row = energy.budget(0.02, 2e-3, {"velocity_filter": 0.05}, t_end=2.5)
    assert row["error"] is None, row["error"]
    p = row["power_w_per_m"]
    assert all(np.isfinite(v) for v in p.values()), p
    assert p["viscous"] < 0 and p["hard_wall"] <= 0, p
    assert p["collision_ff_surface"] + p["collision_ff_inside"] + p["collision_fb"] <= 0, p


def test_energy_ledger_rows_per_step():
    """One ledger row for each step after the settling phase (which runs first on a clock of its own), and in every
    step the viscous term takes kinetic energy and the hard wall adds none."""
    from benchmarks.convergence import CYL, _cfg
    from solver import Simulation, make_backend, run
    cfg = _cfg(CYL, {"spacing": 0.02, "dt": 2e-3, "t_end": 0.2, "velocity_filter": 0.05}, {"amplitude": 0.015,
               "frequency": 1.2}, False, interval=0.01)
    sim = Simulation(cfg, make_backend("numpy", quiet=True))
    ledger = energy.EnergyLedger(sim)
    run(sim)
    rows = np.array(ledger.rows)
    assert len(rows) == sim.steps > 0
    assert np.all(rows[:, 1 + energy.PIECES.index("viscous")] <= 0)
    assert np.all(rows[:, 1 + energy.PIECES.index("hard_wall")] <= 0)
