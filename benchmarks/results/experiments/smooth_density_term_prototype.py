"""(Experiment record, 2026-12-25, sixteenth session.)  Prototype, NumPy backend only: the PPE source's density term
reads each fluid particle's density from a Wendland C2 sum of support RADIUS l0 (self included, over the step's
fluid and boundary pairs) instead of eq. 6's number density n*, expressed in n* units as n_ref rho_W / rho_W,ref.

Why: arrangement-density-2026-12-25 shows the 3D liquid at rest's arrangement disordering over seconds, its eq. 3
kernel sum per true density falling 0.988 -> 0.984, while the density term holds n* at a fixed reference; the
Wendland sum at the same support moves about a quarter as far, at 3.1 l0 not at all.  rho_W,ref is the sum on the
lattice in 2D and after the solver's periodic relaxation (operators.relaxation_history's box, 500 iterations) in
3D, as n_ref is.  install(sim, radius) hooks the step; wall rows keep n*."""
import numpy as np

from solver.operators import relaxed_wendland_ratio


def wendland(r, h):
    q = np.clip(r / h, 0.0, 1.0)
    return (1.0 - q) ** 4 * (1.0 + 4.0 * q) * (r < h)


def lattice_sum(h_over_l0, dim):
    m = int(np.ceil(h_over_l0)) + 1
    g = np.arange(-m, m + 1, dtype=float)
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    return float(wendland(np.linalg.norm(pts, axis=1), h_over_l0).sum())


def relaxed_sum(kernel, re_over_l0, h_over_l0, dim):
    """The Wendland sum (self included) over the periodic relaxation's arrangement, l0 = 1, as relaxed_density_ratio
    relaxes it.  (The run of 2026-12-25 had this loop here; it is now solver.operators.relaxed_wendland_ratio, which
    gives the same 1.0034748 in 3D.)"""
    return relaxed_wendland_ratio(kernel, re_over_l0, h_over_l0, dim, use_table=False) * lattice_sum(h_over_l0, dim)


def install(sim, radius):
    """Hook sim's step: the fluid rows' density term from the Wendland sum of support radius l0."""
    be, nf, l0, dim = sim.backend, sim.nf, sim.l0, sim.dim
    h = radius * l0
    assert h <= be.r_max + 1e-12, "the pair list must reach the Wendland support"
    ref_per_lattice = 1.0 if dim == 2 else relaxed_sum(sim.cfg.numerics.kernel, sim.cfg.numerics.re_number_density,
                                                        radius, dim) / lattice_sum(radius, dim)
    rho_ref = ref_per_lattice * lattice_sum(radius, dim)
    stash = {}
    number_density, source = be.number_density, sim.source

    def number_density_and_smooth(nb):
        w, wb = wendland(nb.ff.r, h), wendland(nb.fb.r, h)
        stash["rho"] = (1.0 + np.bincount(nb.ff.i, w, minlength=nf) + np.bincount(nb.ff.j, w, minlength=nf)
                        + np.bincount(nb.fb.i, wb, minlength=nf))
        return number_density(nb)

    def smooth_source(div, n_source, n_reference, rho, dt, gamma):
        n_source = n_source.copy()
        n_ref = sim.n_reference_fluid
        held = n_source[:nf] == n_ref                  # density_term_limit's rows keep n_ref
        n_source[:nf] = np.where(held, n_ref, n_ref * stash["rho"] / rho_ref)
        return source(div, n_source, n_reference, rho, dt, gamma)

    be.number_density, sim.source = number_density_and_smooth, smooth_source
    return {"radius": radius, "rho_ref_per_lattice": ref_per_lattice}
