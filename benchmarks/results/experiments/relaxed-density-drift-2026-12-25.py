"""(Experiment record, 2026-12-25, fourteenth session.)  Does the relaxed arrangement's kernel sum keep falling as
shifting goes on?  solver.operators._relaxed_density_ratio's periodic box (the lattice jittered by 0.25 l0, the
defaults' shifting every iteration, no pressure), with n / n0 recorded after each of several iteration counts,
for the defaults' kernel and radius in 2D and 3D.  The solver's table takes the value after 500 iterations
(RELAXATION_ITERATIONS).  The 3D box at rest loses volume steadily at l0 = 0.00625 (rest-history-2026-12-25.py),
which a kernel sum that keeps falling would explain: the density term would then compress the liquid to hold n*
at the fixed reference.
usage (repository root): python relaxed-density-drift-2026-12-25.py OUT.json [ITERATIONS,...]"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
from solver import operators as op  # noqa: E402

out = sys.argv[1]
marks = [int(x) for x in (sys.argv[2] if len(sys.argv) > 2 else "0,250,500,1000,2000,4000,8000").split(",")]
rows = []
for dim in (2, 3):
    ratios = op.relaxation_history("tian_wan", 2.1, dim, marks)
    for it, v in ratios.items():
        print(dim, it, "%.5f" % v, flush=True)
    rows.append(dict(dimension=dim, box_sites=op.RELAXATION_BOX[dim], n_over_n0_by_iterations=ratios))
json.dump({"experiment": "relaxed-density-drift", "rows": rows}, open(out, "w"), indent=1)
