"""(Experiment record, 2026-12-25, sixteenth session.)  The 2D free decay (benchmarks.convergence.decay: the
half-full cylinder, 0.05 rad, dt = 0.1 l0, 8 s) at l0 = 0.01, seeds 12345 / 1 / 2, with the density term's Wendland
estimate (numerics.density_term_estimate = 'wendland') confined to some rows, to find where it moves f1:
  interior  - the Wendland estimate only in the fluid rows with n* >= 0.97 n_ref, eq. 6's n* in the rest (first run
              as an in-process variant of solver.ppe.DENSITY_ESTIMATES['wendland']; since then the option
              numerics.density_term_estimate_limit = 0.97, INTERIOR_OPTION=1, which gives the same rows),
  no-near   - the Wendland estimate with density_term_limit = 0.97 (no density term in the rows n* < 0.97 n_ref),
  near      - eq. 6's n* with density_term_limit = 0.97 (the existing option alone, the comparison for no-near),
  calibrated - 'calibrated_number_density': eq. 6's n* in every row over one ratio, the full-support rows' mean n*
              over their mean Wendland estimate (the reference following the arrangement),
  neighbours - the Wendland estimate without the particle's own term, n_ref (rho_W - 1) / (rho_W,ref - 1) (an
              in-process variant of solver.ppe.DENSITY_ESTIMATES['wendland'], not an option): the near-surface
              rows' deficit then a larger share of the sum, as eq. 3's is.
usage (repository root): python density-term-estimate-variants-2026-12-25.py OUT.json VARIANT [SEEDS...]"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402

from benchmarks import convergence  # noqa: E402
from solver import ppe  # noqa: E402

out, variant = sys.argv[1], sys.argv[2]
seeds = [int(s) for s in sys.argv[3:]] or [12345, 1, 2]
LIMIT = 0.97
OPTION = os.environ.get("INTERIOR_OPTION") == "1"
numerics = {"interior": {"density_term_estimate": "wendland",
                         **({"density_term_estimate_limit": LIMIT} if OPTION else {})},
            "no-near": {"density_term_estimate": "wendland", "density_term_limit": LIMIT},
            "near": {"density_term_limit": LIMIT},
            "calibrated": {"density_term_estimate": "calibrated_number_density"},
            "neighbours": {"density_term_estimate": "wendland"}}[variant]
os.environ[convergence.SET_ENV] = json.dumps(numerics)
if variant == "interior" and not OPTION:
    wendland = ppe.DENSITY_ESTIMATES["wendland"]

    def interior_only(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support):
        smooth = wendland(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support)
        return np.where(n_star_fluid < LIMIT * n_reference_fluid, n_star_fluid, smooth)
    ppe.DENSITY_ESTIMATES["wendland"] = interior_only

if variant == "neighbours":
    def neighbours_only(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support):
        return n_reference_fluid * (backend.wendland_density(nb, support) - 1.0) / (wendland_reference - 1.0)
    ppe.DENSITY_ESTIMATES["wendland"] = neighbours_only

rows = []
for seed in seeds:
    row = convergence.decay(0.01, seed, 0.5, False, 8.0)
    row["variant"] = variant
    rows.append(row)
    print(json.dumps(row), flush=True)
json.dump({"experiment": "density-term-estimate-variants", "variant": variant, "numerics": numerics,
           "rows": rows}, open(out, "w"), indent=1)
