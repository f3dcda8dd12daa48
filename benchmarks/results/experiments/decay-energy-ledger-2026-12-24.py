"""(Experiment record, 2026-12-24, eighth session.)  Where a free decay's energy goes, step by step: the free decay of
benchmarks.convergence.decay (half-full 2D cylinder, tilt 0.05 rad, 8 s, dt = K l0) with benchmarks.energy's
EnergyLedger (collision, shifting's potential energy, viscous, hard wall; the rest = what the pressure projection
and the time integration do).  Prints per period the sloshing energy
E - E_rest [mJ/m] (E_rest: the liquid's potential energy at the end of a 2-s run at rest, the same seed), and the
run's total of each piece [mJ/m].
usage (repository root): python decay-energy-ledger-2026-12-24.py OUT.json L0 SEED K '{numerics overrides}'"""
import json, os, sys
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
from sweepmps.cli import one_blas_thread
os.environ.update(one_blas_thread(os.environ))
import numpy as np
from benchmarks.convergence import CYL, _cfg, _linear_f1
from benchmarks.energy import PIECES, EnergyLedger
from solver import Simulation, make_backend, run

out, spacing, seed, k, opt = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), json.loads(sys.argv[5])
os.environ["SWEEPMPS_BENCH_DT_PER_SPACING"] = repr(k)


def simulate(tilt, t_end):
    cfg = _cfg({**CYL, "fill": 0.5}, {"spacing": spacing, "dt": k * spacing, "t_end": t_end, "seed": seed, **opt},
               {"initial_tilt": tilt}, False, interval=0.005)
    sim = Simulation(cfg, make_backend("numpy", quiet=True))
    ledger = EnergyLedger(sim)
    run(sim)
    return sim, ledger


sim_rest, ledger_rest = simulate(0.0, 2.0)
e_rest = float(np.mean(np.array(ledger_rest.rows)[-200:, -1]))
sim, ledger = simulate(0.05, 8.0)
r = np.array(ledger.rows)
t, energy = r[:, 0], r[:, -1] - e_rest
period = 1 / _linear_f1(0.5)
per = [float(energy[(t >= n * period) & (t < (n + 1) * period)].mean()) for n in range(int(8 / period))]
totals = {p: float(r[:, 1 + i].sum()) for i, p in enumerate(PIECES)}
totals["energy_change"] = float(r[-1, -1] - r[0, -1])
totals["rest"] = totals["energy_change"] - sum(totals[p] for p in PIECES)
row = dict(spacing=spacing, seed=seed, dt_per_spacing=k, option=opt, sloshing_energy_per_period_j_per_m=per, totals_j_per_m=totals)
json.dump(row, open(out, "w"), indent=1)
print(spacing, seed, k, opt, "E per period [mJ/m]:", " ".join("%.1f" % (1e3 * e) for e in per))
print("  totals [mJ/m]:", " ".join("%s %+.1f" % (p, 1e3 * v) for p, v in totals.items()))
