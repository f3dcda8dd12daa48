"""One frozen, validated configuration per case.

The configuration maps one-to-one onto the TOML job file: each dataclass below
is one table (``[tank]``, ``[fluid]``, ``[excitation]``, ``[numerics]``, ``[run]``,
``[output]``) and each field is one key.  Every field documents its unit and
default in its metadata; :func:`config_from_dict` rejects unknown keys, wrong
types and out-of-range values with a :class:`ConfigError` that names the key.

The solver never reads files: turning a TOML file into the dictionary is the
job of :mod:`sweepmps.jobfile`.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any

from .errors import ConfigError  # noqa: F401  (re-exported: solver.config.ConfigError)

from .gradients import WALL_REPULSIONS
from .scenes import SCENES, make_scene


def _f(default, unit: str, doc: str, *, check=None, choices=None, sweepable=True):
    meta = {"unit": unit, "doc": doc, "check": check, "choices": choices, "sweepable": sweepable}
    if isinstance(default, (list, tuple)):
        return field(default_factory=lambda: tuple(default), metadata=meta)
    return field(default=default, metadata=meta)


def _one_of(names) -> str:
    """'a, b or c'."""
    names = list(names)
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


def positive(v):
    return v > 0 or "must be > 0"


def non_negative(v):
    return v >= 0 or "must be >= 0"


def open_unit(v):
    return 0 < v < 1 or "must lie in (0, 1)"


def closed_unit(v):
    return 0 <= v <= 1 or "must lie in [0, 1]"


@dataclass(frozen=True)
class TankConfig:
    """``[tank]``: the tank's shape and how full it is."""

    shape: str = _f("horizontal_cylinder", "-", f"Scene: {_one_of(SCENES)}.", choices=SCENES.keys())
    diameter: float = _f(0.47, "m", "Inner diameter of the horizontal cylinder.", check=positive)
    length: float = _f(0.94, "m",
                       "horizontal_cylinder: length along its axis x (2D force is reported per this length). "
                       "box/dam_break: inner length along the excitation axis y.", check=positive)
    width: float = _f(0.2, "m", "box/dam_break: inner width along x (3D only; 2D force is per this width).",
                      check=positive)
    height: float = _f(0.4, "m", "box/dam_break: inner height along z.", check=positive)
    fill: float = _f(0.5, "-", "Filling ratio: liquid depth over the diameter (cylinder) or height (box).",
                     check=open_unit)
    column_width: float = _f(0.05715, "m", "dam_break: width a of the initial water column (along y).",
                             check=positive)
    column_height: float = _f(0.1143, "m", "dam_break: height of the initial water column.", check=positive)


@dataclass(frozen=True)
class FluidConfig:
    """``[fluid]``: the liquid and gravity (the paper's water)."""

    density: float = _f(1000.0, "kg/m^3", "Liquid density rho.", check=positive)
    viscosity: float = _f(1.0e-6, "m^2/s", "Kinematic viscosity nu (0 skips the viscous term).",
                          check=non_negative)
    gravity: float = _f(9.81, "m/s^2", "Gravitational acceleration g, along -z.", check=positive)


@dataclass(frozen=True)
class ExcitationConfig:
    """``[excitation]``: the tank's rigid motion (solver.motion): by default the sway y(t) = A sin(2 pi f t + phase)
    of eq. 9; surge or heave instead, roll / pitch / yaw on top, or a motion file."""

    motion: str = _f("harmonic", "-", "Motion: 'harmonic' (the keys below) or 'file' (excitation.motion_file); "
                     "see solver.motion.MOTIONS.")
    amplitude: float = _f(0.015, "m", "Amplitude A of the translation (0: none).", check=non_negative)
    frequency: float = _f(1.2, "Hz", "Frequency f of the translation (and of rotations whose own frequency is 0).",
                          check=positive)
    phase: float = _f(0.0, "rad", "Phase of the translation: A sin(2 pi f t + phase) (pi/2: from rest at its extreme).")
    axis: str = _f("sway", "-", "Axis of the translation: sway (y), surge (x, 3D only) or heave (z).",
                   choices=("sway", "surge", "heave"))
    ramp_periods: float = _f(0.0, "periods", "Smooth (half-cosine) ramp-up of every harmonic amplitude over this many "
                             "periods of its own frequency.", check=non_negative)
    roll_amplitude: float = _f(0.0, "rad", "Roll (about x, the cylinder's axis) amplitude.")
    roll_frequency: float = _f(0.0, "Hz", "Roll frequency (0: excitation.frequency).", check=non_negative)
    roll_phase: float = _f(0.0, "rad", "Roll phase.")
    pitch_amplitude: float = _f(0.0, "rad", "Pitch (about y) amplitude (3D only).")
    pitch_frequency: float = _f(0.0, "Hz", "Pitch frequency (0: excitation.frequency).", check=non_negative)
    pitch_phase: float = _f(0.0, "rad", "Pitch phase.")
    yaw_amplitude: float = _f(0.0, "rad", "Yaw (about z) amplitude (3D only).")
    yaw_frequency: float = _f(0.0, "Hz", "Yaw frequency (0: excitation.frequency).", check=non_negative)
    yaw_phase: float = _f(0.0, "rad", "Yaw phase.")
    rotation_centre: tuple = _f((), "m", "Centre of rotation in the tank frame, [y, z] (2D) or [x, y, z] (3D); empty: "
                                "the tank's centre (the cylinder's axis).", sweepable=False)
    motion_file: str = _f("", "-", "motion = 'file': columns t, x, y, z[, roll, pitch, yaw] (s, m, rad), comma or "
                          "whitespace separated, relative to the current folder.")
    initial_tilt: float = _f(0.0, "rad",
                             "Free-decay start: the free surface is initially tilted by this angle about x "
                             "(0: flat). Used for natural-frequency tests.", check=lambda v: abs(v) < 0.5 or "must be below 0.5 rad")


@dataclass(frozen=True)
class NumericsConfig:
    """``[numerics]``: discretisation and the model choices of the improved MPS method."""

    dimension: int = _f(2, "-", "2 (the y-z cross-section, plane flow) or 3.", choices=(2, 3))
    spacing: float = _f(0.01, "m", "Initial particle spacing l0.", check=positive)
    dt: float = _f(1.0e-3, "s", "The largest time step (adaptive_dt, the default), or the fixed one.  The defaults are "
                   "measured at dt = 0.1 l0 (1e-3 s at l0 = 0.01; the reference paper's 5e-4 s is 0.05 l0): keep that "
                   "ratio at other spacings (docs/accuracy.md).", check=positive)
    t_end: float = _f(10.0, "s", "Simulated time.", check=positive)
    adaptive_dt: bool = _f(True, "-", "Adapt dt to the Courant limit (never above dt; the step stays dt until a "
                           "particle reaches it).  false: a fixed step that stops with a message above the limit.")
    courant_max: float = _f(0.5, "-", "Courant limit u_max dt / l0: adaptive dt keeps under it, fixed dt stops above it.",
                            check=positive)
    speed_limit: float = _f(0.0, "m/s", "Stop when a particle is faster than this (0: 10 sqrt(g * tank size)).",
                            check=non_negative)
    initial_jitter: float = _f(0.25, "l0", "Random displacement (uniform, fixed seed) of the initial fluid lattice "
                               "in each direction; breaks the lattice's order.", check=lambda v: 0 <= v < 0.5 or "must lie in [0, 0.5)")
    seed: int = _f(12345, "-", "Seed of the initial jitter's random generator (the same seed gives the same start).",
                   check=non_negative)
    settle_time: float = _f(0.1, "s", "Relaxation before t = 0: steps under gravity alone with the velocities zeroed "
                            "after each, so the disordered start settles to rest (0: none).", check=non_negative)
    kernel: str = _f("tian_wan", "-", "Weight function (eq. 3 is 'tian_wan'); see solver.kernels.KERNELS.")
    re_number_density: float = _f(2.1, "l0", "Effective radius of number density and free-surface detection.",
                                  check=positive)
    re_gradient: float = _f(2.1, "l0", "Effective radius of the pressure gradient (eq. 4).", check=positive)
    re_laplacian: float = _f(2.1, "l0", "Effective radius of the Laplacian (eq. 5-6), PPE and viscosity.",
                             check=positive)
    laplacian_normalisation: str = _f("local", "-", "Coefficient of the PPE's fluid rows: 'lattice' (eq. 5's "
                                      "2D / (lambda0 n0) for every particle, the reference) or 'local' (2D / S_i, "
                                      "S_i = sum_j W_ij r_ij^2 over the particle's own neighbours: the Laplacian of "
                                      "a quadratic is exact wherever the neighbourhood's first moment vanishes).",
                                      choices=("lattice", "local"))
    density_reference: str = _f("auto", "-", "The number density of a particle with a full neighbourhood, which the "
                                "PPE's density term holds n* at and the free-surface thresholds are fractions of: "
                                "'lattice' (eq. 6's n0 of the initial cubic lattice, the reference), 'relaxed' (the "
                                "kernel sum of the arrangement that particle shifting relaxes a jittered lattice to "
                                "at the same density, solver.operators.relaxed_density_ratio: 1.4 % below n0 in 3D), "
                                "or 'auto': 'relaxed' in 3D, where the liquid leaves the cubic lattice and 'lattice' "
                                "compresses it by 1.3 %, 'lattice' in 2D, where it keeps the square lattice's n0 "
                                "(measured in docs/accuracy.md).", choices=("auto", "lattice", "relaxed"))
    ppe_source: str = _f("mixed", "-", "PPE source term (eq. 7 is 'mixed'); see solver.ppe.PPE_SOURCES.")
    density_term_estimate: str = _f("number_density", "-", "The density that the PPE source's density term reads in "
                                    "the fluid rows: 'number_density' (eq. 6's n*, the reference), 'wendland' (a "
                                    "Wendland C2 sum of support re_density_term, the particle included, over its "
                                    "value on the density reference's arrangement, times n_ref: an arrangement's "
                                    "disorder moves it far less than n*) or 'calibrated_number_density' (n* over one "
                                    "ratio, the full-support rows' mean n* over their mean Wendland estimate: n*'s "
                                    "local deficits, the arrangement's drift taken out); see "
                                    "solver.ppe.DENSITY_ESTIMATES.  The surface thresholds and wall rows keep n*.")
    density_term_estimate_limit: float = _f(0.0, "-", "The density term's estimate (density_term_estimate) only in "
                                            "the fluid rows with n* >= this fraction of n_ref, eq. 6's n* in the rows "
                                            "the free surface cuts short (0: every fluid row).", check=closed_unit)
    re_density_term: float = _f(2.1, "l0", "Support of the density term's Wendland sum (density_term_estimate = "
                                "'wendland'); at most the largest effective radius, whose pairs it sums.",
                                check=positive)
    gamma: float = _f(0.01, "-", "Weight gamma of the number-density term in the mixed source (eq. 7), per step "
                      "(used when density_relaxation_time = 0).", check=closed_unit)
    density_relaxation_time: float = _f(0.0, "s", "Time scale of the number-density term: gamma = dt / this in every "
                                        "step (at most 1), so that the density correction's rate, and with it the "
                                        "liquid's stiffness, does not change with dt (0: gamma fixed per step, eq. 7 "
                                        "as written).", check=non_negative)
    density_term_limit: float = _f(0.0, "-", "The density term (gamma's) only in the fluid rows with n* >= this "
                                   "times n_ref; the others take n* = n_ref, the divergence term alone (0: every row, "
                                   "eq. 7).  The free surface cuts a near-surface row's kernel short, and the term reads "
                                   "that deficit as an expansion, which in 2D cancels most of a first-order f1 error "
                                   "(docs/accuracy.md, 'f1 in 2D converges by a cancellation'); an option for studies "
                                   "of that error.", check=closed_unit)
    hydrostatic_laplacian_limit: float = _f(0.0, "-", "The fluid rows with n* < this times n_ref take the body "
                                            "force's hydrostatic field out of eq. 5's Laplacian: the source less "
                                            "c rho b . M_i, M_i = sum_j W_ij (r_j - r_i) over the row's PPE neighbours "
                                            "(solver.operators.first_moment), which a support the free surface cuts "
                                            "short does not cancel; the hydrostatic pressure then solves such a row "
                                            "as it does a full one (0: off, eq. 5).  Meant with density_term_limit at "
                                            "the same value (docs/accuracy.md, 'The near-surface rows made exact for "
                                            "the liquid at rest').", check=closed_unit)
    sound_speed: float = _f(0.0, "sqrt(g h)", "Artificial sound speed of the PPE, in units of sqrt(g h), h the still "
                            "liquid's depth: the fluid rows solve (-lap + k) P = b + k P^n, k = 1/(c dt)^2, i.e. "
                            "DP/Dt = -rho c^2 div u (0: incompressible, eq. 7 as written).", check=non_negative)
    surface_detector: str = _f("density_and_f_vector", "-",
                               "Free-surface detector; see solver.surface.SURFACE_DETECTORS.")
    surface_pressure: str = _f("half_cell", "-", "Pressure of the free-surface particles; see "
                               "solver.surface.SURFACE_PRESSURES ('zero' is the reference's P = 0).")
    beta: float = _f(0.8, "-", "Number-density threshold: n* < beta n0 is free surface.", check=open_unit)
    alpha: float = _f(0.9, "-", "F-vector threshold (eq. 8): |F| > alpha |F|0 is free surface.", check=positive)
    f_vector_density_limit: float = _f(0.97, "-",
                                       "The F-vector test applies only to particles with n* < this times n0.",
                                       check=positive)
    surface_blend: float = _f(0.9, "-", "Fluid particles with beta n0 <= n* < this times n0 are held by a PPE "
                              "penalty k (P - target) that grows from 0 to a Dirichlet condition as n* falls to "
                              "beta n0 (k = c n* s/(1 - s), s = (this - n*/n0)/(this - beta), at most 0.98; the "
                              "target: numerics.surface_blend_target): a particle crossing the free-surface "
                              "threshold changes the pressure field continuously instead of in one step (0: off, "
                              "the reference's sharp switch; measured in docs/accuracy.md).",
                              check=lambda v: 0 <= v <= 1 or "must lie in [0, 1]")
    surface_blend_target: str = _f("previous", "-", "What numerics.surface_blend's penalty pulls a band particle's "
                                   "pressure towards; see solver.surface.SURFACE_BLEND_TARGETS ('previous': its own "
                                   "pressure of the previous step, so the penalty vanishes at rest; 'surface': its "
                                   "surface value P_s).")
    zero_pressure_fill: float = _f(0.0, "-", "Weight theta of zero-pressure virtual neighbours in the PPE: every kept "
                                   "fluid row adds c theta max(n_ref - n*, 0) (P_i - 0), the part of its neighbourhood "
                                   "that the free surface cuts off (or that an interior row lacks) taken at P = 0 (after "
                                   "Tsuruta, Khayyer & Gotoh's space potential particles, in the PPE only; 0: off).  "
                                   "Halves the CG iterations at fine spacings, but compresses the 3D liquid "
                                   "(docs/accuracy.md).",
                                   check=lambda v: v >= 0 or "must be >= 0")
    zero_pressure_fill_limit: float = _f(0.0, "-", "zero_pressure_fill's virtual neighbours only in the fluid rows "
                                         "with n* < this times n_ref, the rows the free surface cuts short (0: every "
                                         "kept row with n* < n_ref, the interior's arrangement deficits too, which pulls "
                                         "the liquid's pressure down: docs/accuracy.md, 'f1 in 2D converges by a "
                                         "cancellation').", check=closed_unit)
    surface_share_max: float = _f(0.0, "-", "A fluid particle whose free-surface neighbours carry more than this share "
                                  "of its PPE row's diagonal becomes a free-surface particle too (thin sheets and "
                                  "splashes the detectors miss); 0: off.", check=closed_unit)
    gradient_model: str = _f("corrected_min_pressure", "-", "Pressure gradient; see solver.gradients.GRADIENT_MODELS "
                             "('symmetric' is eq. 4).")
    gradient_repulsion: float = _f(0.5, "-", "corrected_min_pressure: weight eps of the repulsive term, "
                                   "P_j - P_i + eps (P_i - P^_i) (1: Koshizuka's P_j - P^_i).", check=closed_unit)
    wall_repulsion: str = _f("full", "-", "min_pressure / corrected_min_pressure: how the repulsion part of a "
                             "fluid-boundary pair, eps (P_i - P^_i) e_ib, acts: 'full' (along the pair, eq. 4's "
                             "direction) or 'normal' (along the outward normal at the boundary particle, a dummy "
                             "taking its nearest wall particle's).  A particle that slides along a wall of particles "
                             "feels the full form's tangential part change sign with its offset along the wall; "
                             "'normal' halves a 3D box's end-wall damping and takes a fifth of the 3D reference tank's at "
                             "l0 = 0.01, without moving its 1.2 Hz force beyond the scatter (docs/accuracy.md, "
                             "'The wall pairs\' repulsion along the normal').",
                             choices=WALL_REPULSIONS)
    surface_repulsion: float = _f(1.0, "-", "corrected_min_pressure: the repulsion's weight on the free-surface "
                                  "(Dirichlet) particles, as a fraction of gradient_repulsion (1: the same everywhere; "
                                  "0: none on them, whose pressure the surface condition prescribes).  Other than 1 it "
                                  "costs a second gradient evaluation per step (measured in docs/accuracy.md).",
                                  check=closed_unit)
    wall_layout: str = _f("conformal", "-", "Wall and dummy particles of a cylinder: 'conformal' (rings half a "
                          "spacing apart behind the curved surface) or 'lattice' (the fluid's lattice sites).",
                          choices=("conformal", "lattice"))
    wall_divergence: str = _f("full", "-", "Wall pairs in the fluid particles' velocity divergence (eq. 7): 'normal' "
                              "(only the relative velocity along the wall's normal: the wall is impermeable, and its "
                              "particles' spacing along it would otherwise make a liquid sliding past compress and "
                              "expand at U / l0) or 'full' (the whole u_w - u_i, the reference).  Wall rows always "
                              "take the whole relative velocity.", choices=("full", "normal"))
    divergence_wall_velocity: str = _f("body", "-", "The wall particles' velocity in the PPE source's divergence "
                                       "(eq. 7): 'body' (u_w = dt b, the body force's share of u*: a liquid at rest "
                                       "then has no divergence at the walls, whose hydrostatic rows already hold the "
                                       "body force's normal gradient) or 'rest' (u_w = 0, the reference, which "
                                       "pushes the liquid off the walls by a distance that grows with dt).  'body' "
                                       "goes with wall_rows = 'hydrostatic': plain wall rows take that gradient from "
                                       "the walls at rest (box at rest, l0 = 0.01: wall force -1.0 % with 'body', "
                                       "-0.45 % with 'rest').",
                                       choices=("rest", "body"))
    operator_positions: str = _f("predicted", "-", "Where the step's pair geometry, and with it every operator of "
                                 "the step (number density, surface, divergence, PPE matrix, gradient, shifting), is "
                                 "taken: 'predicted' (at r* = r^n + dt u*), 'current' (at the step's starting "
                                 "positions r^n, eq. 7's n^k) or 'midpoint' (halfway, r^n + dt u* / 2).  'current' "
                                 "takes an impact's impulse within 8 % of pressure-impulse theory and, unlike "
                                 "divergence_positions = 'current' alone, ran the stress suite's adaptive steps up to "
                                 "0.4 l0 to the end, but a small free decay gains energy with it (docs/accuracy.md, "
                                 "'Every operator at r^n').  In a linear oscillator the look-ahead theta dt u* damps "
                                 "at zeta = theta omega dt / 2 ('predicted' theta = 1, 'midpoint' 1/2; docs/accuracy.md, "
                                 "'The operators' look-ahead damps at omega dt / 2').",
                                 choices=("predicted", "current", "midpoint"))
    position_update: str = _f("end_velocity", "-", "How the correction advances the positions: 'end_velocity' "
                              "(r^{n+1} = r^n + dt u^{n+1} + shift, eq. 2's r* moved with the pressure's velocity "
                              "change, the reference) or 'mean_velocity' (r^{n+1} = r^n + dt (u^n + u^{n+1}) / 2 + "
                              "shift, the trapezoidal rule of Lind et al.'s ISPH; the hard wall takes the end velocity's "
                              "positions first).  With operator_positions = 'current' it leaves no numerical damping "
                              "in a small free decay at l0 = 0.01-0.0075 and takes impacts within 10 %, but f1 reads "
                              "+1.2 % at l0 = 0.01, a decay gains energy at 0.005 and two adaptive cases of the full "
                              "stress suite go unstable (docs/accuracy.md, 'The mean-velocity position update').",
                              choices=("end_velocity", "mean_velocity"))
    divergence_positions: str = _f("predicted", "-", "Where the PPE source's velocity divergence (eq. 7) is taken: "
                                   "'predicted' (at r* = r^n + dt u*, where every other operator of the step is) or "
                                   "'current' (at the step's starting positions r^n).  At r* a particle that runs "
                                   "into a wall or a neighbour has already moved dt u* closer, and the kernel's "
                                   "slope inflates its divergence, and an impact's impulse with it, faster than the "
                                   "speed (benchmarks.impact; docs/accuracy.md, 'Wall impacts'); 'current' takes "
                                   "it within 3-11 % of pressure-impulse theory, but stops unstable more often at "
                                   "steps beyond 0.1 l0 (docs/accuracy.md, 'The divergence at r^n as the default'); "
                                   "'midpoint' takes it halfway, at (r^n + r*) / 2.  With operator_positions other than "
                                   "'predicted' the divergence is where every operator is, whatever this says "
                                   "('midpoint' is refused).",
                                   choices=("predicted", "current", "midpoint"))
    wall_rows: str = _f("hydrostatic", "-", "PPE rows of wall particles: 'hydrostatic' (sum W (P_w - P_j) = rho (g - a) "
                        ". sum W (r_w - r_j), the normal momentum balance at the wall) or 'plain' (= the source only, "
                        "the reference).", choices=("hydrostatic", "plain"))
    boundary_model: str = _f("hydrostatic_dummy", "-",
                             "Wall and dummy treatment; see solver.boundary.BOUNDARY_MODELS.")
    stabiliser: str = _f("collision", "-", "Guard against too-close pairs; see solver.stabilisers.STABILISERS.")
    velocity_filter: float = _f(0.0, "-", "A Laplacian filter of the velocity over fluid pairs only: eq. 5's viscous "
                                "term with nu_f = velocity_filter * l0 * sqrt(g l0) added on the fluid-fluid pairs, "
                                "none on the wall pairs, so it exerts no force on the tank, conserves the liquid's "
                                "momentum, vanishes as l0^1.5 and leaves irrotational flow (lap u = 0) alone; it "
                                "damps particle-scale velocity noise (0: none).", check=non_negative)
    velocity_filter_scope: str = _f("all", "-", "The fluid pairs numerics.velocity_filter acts on: 'all', or "
                                    "'near_surface', the pairs with an end whose number density n* (this step's, "
                                    "at r*) lies below velocity_filter_density_limit times the reference: it "
                                    "damps the surface rows' particle-scale motion and leaves the bulk's flow "
                                    "unfiltered (docs/accuracy.md).", choices=("all", "near_surface"))
    velocity_filter_density_limit: float = _f(0.97, "-", "velocity_filter_scope 'near_surface': n* / n_ref below "
                                              "which a particle counts as near the surface.", check=closed_unit)
    shifting: str = _f("fickian", "-", "Particle shifting; see solver.shifting.SHIFTERS ('fickian': Lind et al.).")
    shifting_coefficient: float = _f(0.1, "-", "Shifting: dr = -A l0^2 <grad 1> per step, this is A.",
                                     check=non_negative)
    shifting_max: float = _f(0.1, "l0", "Shifting: the largest displacement of a particle in one step.", check=positive)
    collision_distance: float = _f(0.5, "l0", "Collision model: pairs closer than this are pushed apart.",
                                   check=positive)
    restitution: float = _f(0.2, "-", "Collision model: coefficient of restitution.", check=closed_unit)
    wall_clearance: float = _f(0.0, "l0", "Hard wall: fluid particles are kept at least this far inside the tank surface.",
                               check=non_negative)
    clamp_negative_pressure: bool = _f(True, "-", "Clamp negative pressures to 0 in the gradient (eq. 4).")
    cg_tol: float = _f(1.0e-8, "-", "Relative residual at which the PPE's conjugate gradients stop.", check=positive)
    cg_maxiter: int = _f(2000, "-", "Most CG iterations per step.", check=positive)
    neighbour_skin: float = _f(0.4, "l0", "Verlet skin: neighbour candidates are rebuilt after a displacement of half this.",
                               check=non_negative)
    precision: str = _f("float64", "-", "Floating point precision of the CuPy backend: float64, float32, or mixed (float32 "
                        "particles, float64 CG).  The NumPy backend, the reference, computes mixed in float64 and "
                        "float32 with float32 positions but a float64 PPE solve.",
                        choices=("float64", "float32", "mixed"))



@dataclass(frozen=True)
class OutputConfig:
    """``[output]``: what each case records."""

    interval: float = _f(0.01, "s", "Sampling interval of the time series (force, probes, energy...).", check=positive)
    snapshot_interval: float = _f(0.0, "s", "Particle snapshots (HDF5) every this many seconds (0: none).",
                                  check=non_negative)
    snapshot_inertial: bool = _f(False, "-", "Snapshots also in the inertial frame: position_inertial and "
                                 "velocity_inertial in the HDF5 file and a second XDMF file, <case_id>_inertial.xdmf.")
    checkpoint_interval: float = _f(0.0, "s", "Checkpoints (HDF5 particle state) every this many seconds (0: none).",
                                    check=non_negative)
    wall_force: str = _f("surface_integral", "-", "How the pressure force on the tank is read; see "
                         "solver.wall_force.WALL_FORCES ('pair_reaction': the eq. 4 pair terms).")
    probes: tuple = _f((), "m",
                       "Pressure probes on the wall as [[y, z], ...] (2D) or [[x, y, z], ...] (3D); empty: the scene's defaults.",
                       sweepable=False)
    gauges: tuple = _f((), "m", "Free-surface gauges at these y positions (empty: the scene's defaults).",
                       sweepable=False)


@dataclass(frozen=True)
class RunConfig:
    """``[run]``: how the sweep framework runs a case (not the physics)."""

    stop_when_periodic: bool = _f(False, "-", "End the case once the per-period force peaks settle.")
    periodic_tolerance: float = _f(0.03, "-", "stop_when_periodic: relative spread of the last periodic_periods peaks.",
                                   check=positive)
    periodic_periods: int = _f(4, "periods", "stop_when_periodic: number of periods compared.", check=positive)


@dataclass(frozen=True)
class CaseConfig:
    """One case: every table of the job file, resolved and validated."""

    tank: TankConfig = field(default_factory=TankConfig)
    fluid: FluidConfig = field(default_factory=FluidConfig)
    excitation: ExcitationConfig = field(default_factory=ExcitationConfig)
    numerics: NumericsConfig = field(default_factory=NumericsConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    run: RunConfig = field(default_factory=RunConfig)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain nested dict (lists for tuples), suitable for TOML/JSON/netCDF attributes."""
        out = {}
        for table in dataclasses.fields(self):
            sub = getattr(self, table.name)
            out[table.name] = {f.name: _plain(getattr(sub, f.name)) for f in dataclasses.fields(sub)}
        return out

    def replace(self, **tables) -> "CaseConfig":
        """A copy with some fields replaced: ``cfg.replace(numerics={'dt': 1e-3})``."""
        d = self.to_dict()
        for name, values in tables.items():
            d[name].update(values)
        return config_from_dict(d)


TABLE_CLASSES = {
    "tank": TankConfig,
    "fluid": FluidConfig,
    "excitation": ExcitationConfig,
    "numerics": NumericsConfig,
    "output": OutputConfig,
    "run": RunConfig,
}

# keys that moved to another table: an old job file using one gets told where it is now
MOVED_KEYS = {"numerics.stop_when_periodic": "run.stop_when_periodic",
              "numerics.periodic_tolerance": "run.periodic_tolerance",
              "numerics.periodic_periods": "run.periodic_periods"}


def _plain(v):
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


def field_info(key: str) -> dataclasses.Field:
    """The dataclass field of a dotted key (``numerics.spacing``); ConfigError if unknown."""
    table, _, name = key.partition(".")
    if table not in TABLE_CLASSES:
        raise ConfigError(f"{key}: unknown table '{table}' (tables: {', '.join(TABLE_CLASSES)})")
    fields = {f.name: f for f in dataclasses.fields(TABLE_CLASSES[table])}
    if key in MOVED_KEYS:
        raise ConfigError(f"{key}: moved to {MOVED_KEYS[key]} (the [{MOVED_KEYS[key].split('.')[0]}] table)")
    if name not in fields:
        raise ConfigError(f"{key}: unknown key '{name}' in [{table}] (keys: {', '.join(fields)})")
    return fields[name]


def _coerce(key: str, f: dataclasses.Field, value):
    want = f.type if isinstance(f.type, type) else {"float": float, "int": int, "bool": bool, "str": str,
                                                     "tuple": tuple}[f.type]
    if want is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{key}: expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{key}: must be finite, got {value!r}")
    elif want is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                raise ConfigError(f"{key}: expected an integer, got {value!r}")
    elif want is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected true or false, got {value!r}")
    elif want is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected a string, got {value!r}")
    elif want is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{key}: expected a list, got {value!r}")
        value = tuple(tuple(float(x) for x in v) if isinstance(v, (list, tuple)) else float(v) for v in value)
    meta = f.metadata
    if meta.get("choices") is not None and value not in meta["choices"]:
        raise ConfigError(f"{key}: must be one of {', '.join(map(str, meta['choices']))}, got {value!r}")
    if meta.get("check") is not None:
        ok = meta["check"](value)
        if ok is not True:
            raise ConfigError(f"{key}: {ok}, got {value!r}")
    return value


def config_from_dict(data: dict) -> CaseConfig:
    """Validate a nested dict (one value per key, no sweep lists) into a :class:`CaseConfig`."""
    if not isinstance(data, dict):
        raise ConfigError("job: expected tables [tank], [fluid], [excitation], [numerics], [output]")
    tables = {}
    for table, values in data.items():
        if table not in TABLE_CLASSES:
            raise ConfigError(f"{table}: unknown table '{table}' (tables: {', '.join(TABLE_CLASSES)})")
        if not isinstance(values, dict):
            raise ConfigError(f"{table}: expected a table, got {values!r}")
        kwargs = {}
        for name, value in values.items():
            key = f"{table}.{name}"
            kwargs[name] = _coerce(key, field_info(key), value)
        tables[table] = TABLE_CLASSES[table](**kwargs)
    cfg = CaseConfig(**tables)
    _check_cross(cfg)
    return cfg


def _check_cross(cfg: CaseConfig) -> None:
    """Checks that involve several keys, the model names against their registries, and the scene's own
    checks of its [tank] fields (``Scene.check``)."""
    from . import boundary, gradients, kernels, ppe, shifting, stabilisers, surface, wall_force

    from . import motion

    n, e = cfg.numerics, cfg.excitation
    if e.motion not in motion.MOTIONS:
        raise ConfigError(f"excitation.motion: unknown model {e.motion!r} (known: {', '.join(sorted(motion.MOTIONS))})")
    if n.dimension == 2:
        if e.motion == "harmonic" and e.axis == "surge" and e.amplitude > 0:
            raise ConfigError("excitation.axis: surge (x) is out of the 2D y-z plane; use numerics.dimension = 3")
        for key in ("pitch_amplitude", "yaw_amplitude"):
            if getattr(e, key) != 0.0:
                raise ConfigError(f"excitation.{key}: only roll acts in the 2D y-z plane; use numerics.dimension = 3")
    if e.rotation_centre and len(e.rotation_centre) != n.dimension:
        raise ConfigError(f"excitation.rotation_centre: expected {n.dimension} coordinates, got {list(e.rotation_centre)}")
    if e.motion == "file":
        motion.read_motion_file(e.motion_file)
    for key, registry in (("numerics.kernel", kernels.KERNELS), ("numerics.gradient_model", gradients.GRADIENT_MODELS),
                          ("numerics.ppe_source", ppe.PPE_SOURCES),
                          ("numerics.density_term_estimate", ppe.DENSITY_ESTIMATES),
                          ("numerics.surface_detector", surface.SURFACE_DETECTORS),
                          ("numerics.boundary_model", boundary.BOUNDARY_MODELS),
                          ("numerics.stabiliser", stabilisers.STABILISERS),
                          ("numerics.shifting", shifting.SHIFTERS),
                          ("numerics.surface_pressure", surface.SURFACE_PRESSURES),
                          ("numerics.surface_blend_target", surface.SURFACE_BLEND_TARGETS)):
        name = getattr(n, key.split(".")[1])
        if name not in registry:
            raise ConfigError(f"{key}: unknown model {name!r} (known: {', '.join(sorted(registry))})")
    if cfg.output.wall_force not in wall_force.WALL_FORCES:
        raise ConfigError(f"output.wall_force: unknown model {cfg.output.wall_force!r} "
                          f"(known: {', '.join(sorted(wall_force.WALL_FORCES))})")
    if n.operator_positions != "predicted" and n.divergence_positions == "midpoint":
        raise ConfigError("numerics.divergence_positions: 'midpoint' applies to operator_positions 'predicted' only "
                          f"(with {n.operator_positions!r} every operator, the divergence too, is at that geometry)")
    if n.wall_repulsion != "full" and n.gradient_model not in ("min_pressure", "corrected_min_pressure"):
        raise ConfigError(f"numerics.wall_repulsion: applies to gradient_model 'min_pressure' or "
                          f"'corrected_min_pressure' only, not {n.gradient_model!r} (leave it 'full')")
    if n.surface_repulsion != 1.0 and n.gradient_model != "corrected_min_pressure":
        raise ConfigError(f"numerics.surface_repulsion: applies to gradient_model 'corrected_min_pressure' only, "
                          f"not {n.gradient_model!r} (leave it at 1)")
    if n.velocity_filter_scope != "all" and n.velocity_filter == 0:
        raise ConfigError(f"numerics.velocity_filter_scope: {n.velocity_filter_scope!r} needs numerics.velocity_filter "
                          f"> 0 (the filter is off)")
    if n.zero_pressure_fill > 0 and n.re_laplacian != n.re_number_density:
        raise ConfigError(f"numerics.zero_pressure_fill: takes the Laplacian's missing neighbourhood from n*, so it needs "
                          f"re_laplacian = re_number_density (here {n.re_laplacian} and {n.re_number_density})")
    if n.density_term_estimate_limit > 0 and n.density_term_estimate == "number_density":
        raise ConfigError("numerics.density_term_estimate_limit: applies to a density_term_estimate other than "
                          "'number_density' (leave it at 0)")
    if n.density_term_estimate != "number_density" and n.re_density_term > max(n.re_number_density, n.re_gradient,
                                                                               n.re_laplacian) + 1e-12:
        raise ConfigError(f"numerics.re_density_term: {n.re_density_term} l0 reaches past the largest effective radius "
                          f"({max(n.re_number_density, n.re_gradient, n.re_laplacian)} l0), whose pairs it sums")
    if n.surface_blend > 0 and n.surface_blend <= n.beta:
        raise ConfigError(f"numerics.surface_blend: {n.surface_blend} must lie above numerics.beta = {n.beta} "
                          f"(set it above beta, or to 0 to turn the blend off)")
    scene = make_scene(cfg)
    size = scene.smallest_size
    if n.spacing * 6 > size:
        raise ConfigError(f"numerics.spacing: {n.spacing} m is too coarse for a tank of {size} m "
                          f"(need at least 6 particles across)")
    scene.check()
    if cfg.output.interval < n.dt:
        raise ConfigError(f"output.interval: {cfg.output.interval} s is shorter than numerics.dt = {n.dt} s")


def describe_keys() -> list[tuple[str, str, str, str]]:
    """(key, default, unit, doc) for every key: the README's table comes from here."""
    rows = []
    for table, cls in TABLE_CLASSES.items():
        for f in dataclasses.fields(cls):
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            rows.append((f"{table}.{f.name}", json.dumps(_plain(default)), f.metadata["unit"], f.metadata["doc"]))
    return rows


def keys_markdown() -> str:
    """The job-file keys as a markdown table (the README's table is made with ``python -m solver.config``)."""
    lines = ["| key | default | unit | meaning |", "| --- | --- | --- | --- |"]
    for key, default, unit, doc in describe_keys():
        lines.append(f"| `{key}` | `{default}` | {unit} | {doc} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(keys_markdown())
