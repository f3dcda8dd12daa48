"""Linear sloshing theory (analysis.linear) against known values."""

import math

import numpy as np
import pytest

from analysis.linear import (HALF_FULL_CIRCLE_LAMBDA_R, TankParams, boundary_layer_damping, force_amplitude,
                             force_frequency_sensitivity,
                             natural_frequencies,
                             rectangular_frequencies, roll_force_amplitude, solve_modes, tank_params)

CYL = TankParams()   # D = 0.47, L = 0.94, half full


def test_half_full_circle_first_mode():
    f1 = natural_frequencies(CYL, 1)[0]
    lam_r = (2 * math.pi * f1) ** 2 * 0.235 / 9.81
    assert abs(lam_r / HALF_FULL_CIRCLE_LAMBDA_R - 1) < 5e-3
    assert abs(f1 - 1.197) < 2e-3


def test_half_full_circle_converges():
    errs = []
    for n in (4, 8, 16):
        m = solve_modes(CYL, n)
        errs.append(abs(m.omega[0] ** 2 * 0.235 / 9.81 / HALF_FULL_CIRCLE_LAMBDA_R - 1))
    assert errs[1] < errs[0] and errs[2] <= errs[1] * 1.01
    assert errs[-1] < 1e-3        # 0.1 % target (the literature value has 5 digits)


@pytest.mark.parametrize("fill", [0.3, 0.5, 0.7])
def test_rectangle_against_formula(fill):
    p = TankParams(shape="box", length=0.6, height=0.4, width=0.2, fill=fill)
    f = natural_frequencies(p, 4)
    exact = rectangular_frequencies(0.6, fill * 0.4, 9.81, 4)
    assert np.all(np.abs(f / exact - 1) < 5e-3)


@pytest.mark.parametrize("fill", [0.3, 0.5, 0.7])
def test_boundary_layer_damping_of_a_rectangle_against_its_integrals(fill):
    """The first sway mode of a box, psi = cos(k (y + a/2)) cosh(k (z + h)), k = pi / a: its slip integrated over
    the bottom and the side walls against its energy integral, in closed form, gives zeta = 1/2 sqrt(nu / 2 omega)
    4 k [a/2 + sinh(2 k h) / 2k - h] / (a sinh(2 k h)); it grows as sqrt(nu), and the end walls of a 3D tank of
    width W add 1/2 sqrt(nu / 2 omega) 2 / W."""
    a, nu = 0.6, 1.0e-6
    h = fill * 0.4
    p = TankParams(shape="box", length=a, height=0.4, width=0.2, fill=fill)
    k = math.pi / a
    w = math.sqrt(9.81 * k * math.tanh(k * h))
    exact = 0.5 * math.sqrt(nu / (2 * w)) * 4 * k * (a / 2 + math.sinh(2 * k * h) / (2 * k) - h) / (a * math.sinh(2 * k * h))
    zeta = boundary_layer_damping(p, nu)[0]
    assert zeta == pytest.approx(exact, rel=1e-3)
    assert boundary_layer_damping(p, 4 * nu)[0] == pytest.approx(2 * zeta, rel=1e-12)
    ends = boundary_layer_damping(p, nu, end_walls=True)[0] - zeta
    assert ends == pytest.approx(0.5 * math.sqrt(nu / (2 * w)) * 2 / 0.2, rel=1e-3)


def test_boundary_layer_damping_of_the_cylinder_converges_with_the_mesh():
    """The half-full cylinder's first sway mode: the wall slip's integral settles with the finite-element mesh
    (12 / 24 / 48 cells a side within 0.2 % of one another) at zeta = 0.060 % for water in the 2D section."""
    z = [boundary_layer_damping(CYL, 1.0e-6, resolution=n)[0] for n in (12, 24, 48)]
    assert abs(z[0] / z[2] - 1) < 2e-3 and abs(z[1] / z[2] - 1) < 2e-3
    assert z[2] == pytest.approx(6.0e-4, rel=0.01)
    with pytest.raises(ValueError, match="viscosity"):
        boundary_layer_damping(CYL, -1.0)


def test_mass_identity_and_first_mode_mass():
    m = solve_modes(CYL)
    assert m.mass_identity_error < 1e-8
    assert abs(m.exact_liquid_mass - 1000 * 0.94 * math.pi * 0.235 ** 2 / 2) < 1e-9
    anti = m.effective_mass[m.antisymmetric]
    assert anti[0] > 0.9 * anti.sum()          # the first mode carries most of the sloshing mass
    assert not m.antisymmetric[1]              # the second mode is symmetric, not excited


def test_force_limits_and_resonance():
    m = solve_modes(CYL)
    A = 0.015
    f_low = 0.01
    rigid = (2 * math.pi * f_low) ** 2 * A * m.exact_liquid_mass
    assert abs(force_amplitude(CYL, f_low, A) / rigid - 1) < 1e-3
    f_high = 200.0
    frozen = (2 * math.pi * f_high) ** 2 * A * (m.exact_liquid_mass - m.effective_mass.sum())
    assert abs(force_amplitude(CYL, f_high, A) / frozen - 1) < 1e-2
    f1 = m.frequency_hz[0]
    near = force_amplitude(CYL, [0.9 * f1, 0.97 * f1, 0.99 * f1], A)
    assert near[0] < near[1] < near[2] and near[2] > 1000
    assert abs(force_amplitude(CYL, 0.99 * f1, 2 * A) / near[2] - 2) < 1e-9   # linear in A
    damped = force_amplitude(CYL, f1, A, damping_ratio=0.05)
    assert math.isfinite(damped) and damped > near[0]


def test_force_sensitivity_to_the_first_frequency_is_its_derivative():
    """kappa = d ln|F| / d ln omega_1 against a central difference of the modal sum with omega_1 moved."""
    m = solve_modes(CYL)
    wn, mn = m.omega[m.antisymmetric].copy(), m.effective_mass[m.antisymmetric]

    def amplitude(f, scale):
        w = 2 * math.pi * f
        wk = wn.copy()
        wk[0] *= scale
        return w * w * abs(m.exact_liquid_mass + (mn * w * w / (wk ** 2 - w * w)).sum())

    freqs = np.array([0.8, 1.0, 1.5, 1.8])
    kappa = force_frequency_sensitivity(CYL, freqs)
    h = 1e-5
    numeric = [(math.log(amplitude(f, 1 + h)) - math.log(amplitude(f, 1 - h))) / (2 * h) for f in freqs]
    np.testing.assert_allclose(kappa, numeric, rtol=1e-5)
    assert kappa[0] < 0 and kappa[1] < kappa[0] and kappa[2] > 5   # grows toward resonance; flips sign above it
    assert force_frequency_sensitivity(CYL, 1.5) == pytest.approx(kappa[2])


def test_fill_dependence_and_config_input():
    from solver import config_from_dict

    cfg = config_from_dict({"tank": {"fill": 0.3}})
    p = tank_params(cfg)
    assert p.fill == 0.3
    f03 = natural_frequencies(cfg, 1)[0]
    f05 = natural_frequencies(CYL, 1)[0]
    f08 = natural_frequencies(TankParams(fill=0.8), 1)[0]
    assert f03 < f05 < f08
    with pytest.raises(ValueError):
        tank_params({"tank": {"shape": "dam_break"}})


def test_roll_of_a_cylinder_about_its_axis_moves_no_liquid():
    """A circular wall rolling about its own axis has no normal velocity: inviscid liquid stays at rest,
    so the inertial-frame force vanishes at every frequency (the Stokes-Joukowski part and the modal sum
    cancel), and the tank-frame force is the weight's component -M g theta."""
    f = np.array([0.3, 0.9, 1.1, 1.5, 3.0])
    theta = 0.05
    m = solve_modes(CYL)
    weight = m.exact_liquid_mass * 9.81
    inertial = roll_force_amplitude(CYL, f, theta)
    assert np.all(inertial < 1e-3 * weight * theta), inertial
    tank = roll_force_amplitude(CYL, f, theta, frame="tank", signed=True)
    np.testing.assert_allclose(tank, -weight * theta, rtol=1e-3)


def test_roll_of_a_box_in_the_slow_limit_and_its_rigid_momentum():
    """A box rolled slowly about (0, z_c): the liquid stays level in the inertial frame, so its centroid
    moves by -(z_G - z_c) theta (the tank's rotation) - L^2 / (12 h) theta (the surface tilting in the tank):
    F_y = -M y_G'' -> -M omega^2 theta_0 [(z_G - z_c) + L^2 / (12 h)] sin(omega t).  I_y is the rigid liquid's momentum."""
    box = TankParams(shape="box", length=0.4, height=0.3, fill=0.5, width=1.0)
    m = solve_modes(box)
    h, zc = 0.15, 0.3 * 0.37
    assert m.roll_momentum + zc * m.area == pytest.approx(-m.area * (h / 2 - zc), rel=1e-9)
    f, theta = 0.01, 0.02
    w2 = (2 * math.pi * f) ** 2
    slow = -m.exact_liquid_mass * w2 * theta * ((h / 2 - zc) + 0.4 ** 2 / (12 * h))
    assert roll_force_amplitude(box, f, theta, centre=(0.0, zc), signed=True) == pytest.approx(slow, rel=1e-3)
    # the response is resonant at the first antisymmetric mode, linear in theta, and y_c drops out
    f1 = rectangular_frequencies(0.4, h, n_modes=1)[0]
    near = roll_force_amplitude(box, [0.9 * f1, 0.99 * f1], theta)
    assert near[1] > 5 * near[0]
    assert roll_force_amplitude(box, 0.7, 2 * theta) == pytest.approx(2 * roll_force_amplitude(box, 0.7, theta))
    assert roll_force_amplitude(box, 0.7, theta, centre=(0.05, 0.15)) == pytest.approx(
        roll_force_amplitude(box, 0.7, theta, centre=(0.0, 0.15)))
    with pytest.raises(ValueError):
        roll_force_amplitude(box, 0.7, theta, frame="ship")
