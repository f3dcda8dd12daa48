"""Pressure Poisson equation: source terms by name, and the solve (eq. 7).

The PPE is written as A P = b with A = -<lap> (eq. 5), symmetric positive
definite once the free-surface particles are fixed at P = 0.  A source term
returns b = -(right-hand side of eq. 7) for the fluid and wall unknowns.
"""

from __future__ import annotations

from .registry import registry

PPE_SOURCES, register_source = registry()
# what the density term reads as the fluid rows' density, in number-density units (numerics.density_term_estimate):
# estimate(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support) -> (Nf,)
DENSITY_ESTIMATES, register_density_estimate = registry()


@register_density_estimate("number_density")
def number_density_estimate(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support):
    """Eq. 7 as written: the density term reads eq. 6's n* itself."""
    return n_star_fluid


@register_density_estimate("wendland")
def wendland_estimate(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support):
    """n_ref rho_W / rho_W,ref: the density from a smooth Wendland C2 sum over the same pairs
    (Backend.wendland_density, :func:`solver.operators.wendland_density`), in n* units.

    Eq. 6's kernel sum at a fixed density falls as the arrangement disorders, and a density term that holds it
    at a fixed reference compresses the liquid by as much; the smooth sum moves a fraction of that
    (measured in docs/accuracy.md).
    """
    return n_reference_fluid * backend.wendland_density(nb, support) / wendland_reference


# the rows whose ratio calibrates 'calibrated_number_density': n* >= CALIBRATION_ROWS n_ref (a full support)
CALIBRATION_ROWS = 0.97


@register_density_estimate("calibrated_number_density")
def calibrated_number_density_estimate(backend, nb, n_star_fluid, n_reference_fluid, wendland_reference, support):
    """n* / r, r = mean(n*) / mean(n_ref rho_W / rho_W,ref) over the rows with a full support (n* >=
    CALIBRATION_ROWS n_ref): eq. 6's n* in every row, the reference following the arrangement.

    The Wendland estimate's near-surface rows read another deficit than n* does; here each row keeps n*'s local
    deficit, and only the arrangement's drift of eq. 3's sum per density, one number for the whole liquid, is
    taken out.
    """
    xp = backend.xp
    smooth = n_reference_fluid * backend.wendland_density(nb, support) / wendland_reference
    full = n_star_fluid >= CALIBRATION_ROWS * n_reference_fluid
    smooth_sum = xp.sum(xp.where(full, smooth, 0.0))
    ratio = xp.where(smooth_sum > 0, xp.sum(xp.where(full, n_star_fluid, 0.0)) / xp.maximum(smooth_sum, 1e-300), 1.0)
    return n_star_fluid / ratio      # (no row with a full support: n* itself)


@register_source("mixed")
def mixed_source(divergence, number_density, n0, density, dt, gamma):
    """Eq. (7), Tanaka & Masunaga's mixed source in Lee et al.'s form  [Pa/m^2]:

    <lap P>_i = (1 - gamma) rho/dt <div u*>_i - gamma rho/dt^2 (n*_i - n0)/n0.
    Returns b = -rhs.
    """
    return -((1.0 - gamma) * density / dt * divergence
             - gamma * density / (dt * dt) * (number_density - n0) / n0)


@register_source("density")
def density_source(divergence, number_density, n0, density, dt, gamma):
    """Koshizuka & Oka's original source: <lap P> = -rho/dt^2 (n* - n0)/n0 (eq. 7 with gamma = 1)."""
    return density / (dt * dt) * (number_density - n0) / n0


@register_source("divergence")
def divergence_source(divergence, number_density, n0, density, dt, gamma):
    """Velocity-divergence source only: <lap P> = rho/dt <div u*> (eq. 7 with gamma = 0)."""
    return -(density / dt * divergence)


@register_source("ecs")
def error_compensating_source(divergence, number_density, n0, density, dt, gamma):
    """The mixed source with Khayyer & Gotoh's (2011) error-compensating weights:

    <lap P>_i = (1 + |eps_i|) rho/dt <div u*>_i - (gamma + |dt <div u*>_i|) rho/dt^2 eps_i,
    eps_i = (n*_i - n0)/n0: the density error is corrected in proportion to how fast it is changing
    and the divergence in proportion to how large the density error already is.  Returns b = -rhs.
    """
    eps = (number_density - n0) / n0          # abs() below: NumPy and CuPy arrays alike
    weight = gamma + abs(dt * divergence)
    return -((1.0 + abs(eps)) * density / dt * divergence - weight * density / (dt * dt) * eps)
