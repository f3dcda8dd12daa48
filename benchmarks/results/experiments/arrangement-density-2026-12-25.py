"""(Experiment record, 2026-12-25, fifteenth session.)  Does the 3D liquid at rest sink because its arrangement's
kernel sum per particle density keeps falling?  The box of rest-history-2026-12-25.py (0.2 m x 0.2 m, half full,
dt = 0.1 l0, NumPy, the defaults or NUMERICS).  Every SAMPLE_S seconds, over the interior fluid particles (farther
than 4 l0 from every wall and from the mean free surface):
  - n / n_ref: the solver's kernel sum (weight function, r_e, fluid neighbours only: the interior has no others) over
    the density reference the solver uses,
  - rho_s l0^dim: the particle density by a smooth, normalised Wendland C2 kernel of support 4 l0 (its sum is the
    number density to within 1e-4 on any arrangement that is uniform on the scale of 4 l0), relative to the lattice's,
  - n / (n0_lattice rho_s l0^dim): the kernel sum per density, the quantity the density term holds at the reference,
  - the same for Wendland C2 densities of support 2.1 and 3.1 l0 (each over its lattice's sum, self included):
    smooth_sum_per_density, the candidates for a density term that an arrangement's order does not move,
  - the mean nearest-neighbour distance [l0],
and the centroid's error relative to depth / 2.
With SMOOTH_DENSITY_TERM=<support in l0> the density term reads the Wendland sum (smooth_density_term_prototype.py);
with WENDLAND_NEIGHBOURS=1 density_term_estimate = 'wendland' leaves the particle's own term out (in-process).
usage (repository root): [BOX_HEIGHT=...] [SMOOTH_DENSITY_TERM=...] [SAMPLE_S=0.25] python arrangement-density-2026-12-25.py OUT.json DIM L0 SEED T_END [NUMERICS_JSON]"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from solver import Simulation, config_from_dict, make_backend  # noqa: E402
from solver.driver import EverySample, Run  # noqa: E402
from solver.operators import KERNELS, lattice_constants  # noqa: E402

out, dim, l0, seed, t_end = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
extra = json.loads(sys.argv[6]) if len(sys.argv) > 6 else {}
every = float(os.environ.get("SAMPLE_S", 0.25))
tank = {"shape": "box", "length": 0.2, "width": 0.2, "height": float(os.environ.get("BOX_HEIGHT", 0.2)), "fill": 0.5}
cfg = config_from_dict({"tank": tank, "excitation": {"amplitude": 0.0},
                        "numerics": {"dimension": dim, "spacing": l0, "dt": 0.1 * l0, "t_end": t_end, "seed": seed,
                                     **extra},
                        "output": {"interval": 0.005}})
sim = Simulation(cfg, make_backend("numpy", quiet=True))
prototype = None
if os.environ.get("WENDLAND_NEIGHBOURS") == "1":   # the Wendland estimate without the particle's own term (in-process)
    def neighbours_only(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support):
        return n_reference_fluid * (backend.wendland_density(nb, support) - 1.0) / (wendland_reference - 1.0)
    assert sim.cfg.numerics.density_term_estimate == "wendland"
    sim.density_estimate = neighbours_only
if os.environ.get("SMOOTH_DENSITY_TERM"):     # the density term from a Wendland sum: smooth_density_term_prototype.py
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from smooth_density_term_prototype import install
    prototype = install(sim, float(os.environ["SMOOTH_DENSITY_TERM"]))
depth = sim.scene.fill_depth
z_bottom = sim.scene.z_fill - depth
nm = cfg.numerics
re = nm.re_number_density * l0
n0_lattice = lattice_constants(nm.kernel, re, l0, dim)[0]
n_ref = float(sim.n_reference_fluid)
H = 4.0 * l0
walls_hi = [0.2, 0.2][: dim - 1]


def lattice_sum(f):
    """f summed over a cubic (square) lattice of spacing l0, the origin included."""
    m = 6
    g = np.arange(-m, m + 1) * l0
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    return f(np.linalg.norm(pts, axis=1)).sum()


SMOOTH_SUPPORTS = (2.1, 3.1)        # [l0] Wendland C2 densities at the solver's pair cutoff and a wider one


def wendland(r, h):
    q = np.clip(r / h, 0, 1)
    c = 7.0 / (np.pi * h * h) if dim == 2 else 21.0 / (2.0 * np.pi * h ** 3)
    return c * (1 - q) ** 4 * (1 + 4 * q)


smooth_lattice = [lattice_sum(lambda r, h=h: wendland(r, h * l0)) for h in SMOOTH_SUPPORTS]
rows = []
next_t = [0.0]


def sample(s, _series):
    if s.t < next_t[0] - 1e-9:
        return
    next_t[0] += every
    x = np.asarray(s.pos[:s.nf])
    zc = x[:, dim - 1] - z_bottom
    surface = 2 * zc.mean()                   # the level of a flat layer from its centroid
    inner = (zc > H) & (zc < surface - H)
    for a in range(dim - 1):
        inner &= (x[:, a] > x[:, a].min() + H) & (x[:, a] < x[:, a].max() - H)
    tree = cKDTree(x)
    idx = np.nonzero(inner)[0]
    d, _ = tree.query(x[idx], k=2)
    nb = tree.query_ball_point(x[idx], H)
    rho, nsum = np.empty(len(idx)), np.empty(len(idx))
    smooth = np.empty((len(SMOOTH_SUPPORTS), len(idx)))
    for k, (i, js) in enumerate(zip(idx, nb)):
        r = np.linalg.norm(x[js] - x[i], axis=1)
        rho[k] = wendland(r, H).sum()
        rr = r[(r > 0) & (r < re)]
        nsum[k] = KERNELS[nm.kernel](rr, re).sum()
        for m, h in enumerate(SMOOTH_SUPPORTS):
            smooth[m, k] = wendland(r[r < h * l0], h * l0).sum() / smooth_lattice[m]
    rho_rel = rho * l0 ** dim
    row = dict(t=float(s.t), centroid_error=float(zc.mean() / (depth / 2) - 1), interior=int(len(idx)),
               n_over_n_ref=float(nsum.mean() / n_ref), density_rel=float(rho_rel.mean()),
               kernel_sum_per_density=float((nsum / n0_lattice / rho_rel).mean()),
               smooth_sum_per_density={f"{h:g}": float((smooth[m] / rho_rel).mean())
                                       for m, h in enumerate(SMOOTH_SUPPORTS)},
               nearest_l0=float(d[:, 1].mean() / l0), nearest_min_l0=float(d[:, 1].min() / l0))
    rows.append(row)
    print(json.dumps(row), flush=True)


Run(sim).add(sample, EverySample()).advance(t_end)
json.dump({"experiment": "arrangement-density", "dimension": dim, "spacing": l0, "seed": seed, "numerics": extra,
           "box_height": tank["height"], "smooth_density_term": prototype, "n_fluid": sim.nf, "rows": rows}, open(out, "w"), indent=1)
