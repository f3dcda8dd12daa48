"""One case of the improved MPS method: the semi-implicit step and its diagnostics.

The step (Tian & Wan, section 1; docs/method.md has each choice and why):

1. explicit part: u* = u + dt (nu <lap u> + g - a_tank(t)), r* = r + dt u*  (eq. 2, 5), the
   viscous term evaluated at the positions predicted without it (one pair geometry per step);
2. stabiliser on u*, r* (collision model by default);
3. number density n* and free surface (n* < beta n0, F-vector of eq. 8);
4. PPE with the mixed source of eq. 7, the surface particles' Dirichlet values
   (numerics.surface_pressure), the wall rows (numerics.wall_rows), Jacobi-PCG warm-started from
   the previous pressure; dummy pressures from the boundary model;
5. correction u = u* - dt/rho <grad P> (numerics.gradient_model, negative pressures clamped),
   r = r* + dt (u - u*) = r^n + dt u (or r^n + dt (u^n + u) / 2: numerics.position_update); particle shifting
   (numerics.shifting);
6. hard wall: no fluid particle gets closer than wall_clearance l0 to the tank surface.

Everything happens in the tank's frame: walls never move and the sway enters
as the body force -a_tank(t).  The physics only talks to the backend object.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.spatial import cKDTree

from . import boundary, motion, ppe, shifting, stabilisers, surface, wall_force
from .protocol import Backend, StaticSetup
from .config import CaseConfig
from .driver import Series
from .errors import InstabilityError
from .geometry import build_particles
from .scenes import Scene, make_scene
from .operators import lattice_constants, relaxed_density_ratio, relaxed_wendland_ratio, wendland_lattice_sum

OPERATORS = ("number_density", "gradient", "laplacian")
# numerics.divergence_positions = 'current' / 'midpoint': the largest step [s] per spacing [m] at which every stress
# run of their measurements ran to the end (docs/accuracy.md, 'The divergence at r^n as the default'); above it, a
# warning
DIVERGENCE_CURRENT_STEP_PER_SPACING = 0.1


def source_divergence(backend, nb, u_star, body, body_w, dt: float, walls: str, wall_velocity: str):
    """<div u*> of the PPE source, fluid and wall rows (Nf + Nw,) [1/s]; ``wall_velocity`` is
    numerics.divergence_wall_velocity.

    'rest': backend.divergence, the walls at rest (eq. 7).  'body': the wall particles move with dt b, the body
    force's share of u* (b_w in the wall rows, b_i in the fluid rows' wall pairs), so that a liquid at rest
    (u* = dt b) has no divergence at the walls, whose hydrostatic rows hold the body force's normal gradient.
    The divergence is linear in the velocities and a uniform field has no fluid-pair part, so the wall pairs'
    share of dt b is dt sum_k b_k <div e_k> over the unit fields e_k; one evaluation of u* - dt b when b is
    uniform (a tank that does not rotate: ``body`` of shape (D,)).
    """
    if wall_velocity == "rest":
        return backend.divergence(nb, u_star, walls)
    if wall_velocity != "body":
        raise ValueError(f"unknown divergence wall velocity {wall_velocity!r}")
    if body.ndim == 1:
        return backend.divergence(nb, u_star - dt * body, walls)
    xp = backend.xp
    div = backend.divergence(nb, u_star, walls)
    for k in range(u_star.shape[1]):
        unit = xp.zeros_like(u_star)
        unit[:, k] = 1.0
        div = div - dt * xp.concatenate([body[:, k], body_w[:, k]]) * backend.divergence(nb, unit, walls)
    return div


def tank_motion(t: float, amplitude: float, frequency: float, ramp_periods: float, phase: float = 0.0):
    """Sway y(t) = s(t) A sin(2 pi f t + phase) (eq. 9) with a half-cosine ramp s; (y, y', y'') [m, m/s, m/s^2]."""
    return motion.harmonic(t, amplitude, frequency, phase, ramp_periods)


class Simulation:
    """The model of one case: its state, one step, checks, diagnostics and state I/O.

    The loop that advances it, samples its time series and calls writers on their schedules is
    :class:`solver.driver.Run`.
    """

    def __init__(self, cfg: CaseConfig, backend: Backend):
        self.cfg, self.backend = cfg, backend
        n = cfg.numerics
        self.l0, self.dim = n.spacing, n.dimension
        self.scene: Scene = make_scene(cfg)
        ps = build_particles(cfg, self.scene)
        self.particles = ps
        self.nf, self.nw, self.nd = ps.n_fluid, ps.n_wall, ps.n_dummy
        if self.nf == 0:
            raise ValueError("the scene holds no fluid particle: check tank.fill and numerics.spacing")
        l0, d = self.l0, self.dim
        self.radii = {"number_density": n.re_number_density * l0, "gradient": n.re_gradient * l0,
                      "laplacian": n.re_laplacian * l0}
        self.n0, self.lambda0, f0 = {}, {}, {}
        for op, re in self.radii.items():
            self.n0[op], self.lambda0[op], f0[op] = lattice_constants(n.kernel, re, l0, d)
        self.f0 = f0["number_density"]
        pos = ps.positions
        walls = pos[self.nf:self.nf + self.nw]
        dummies = pos[self.nf + self.nw:]
        _, nearest = cKDTree(walls).query(dummies)
        self.dummy_nearest = nearest.astype(np.int64)
        self.dummy_offset = dummies - walls[nearest]
        offset = self._wall_density_offset(ps) if self.scene.walls_off_lattice(n.wall_layout) else None
        wall_normals = self.scene.outward_normal(walls, 1e-3 * l0)
        backend.setup(StaticSetup(pos, self.nf, self.nw, self.nd, d, n.kernel, self.radii, self.n0, self.lambda0,
                                  n.neighbour_skin * l0, n.precision, offset, wall_normals,
                                  np.concatenate([wall_normals, wall_normals[self.dummy_nearest]])))
        xp = backend.xp
        self.xp = xp
        fl = cfg.fluid
        self.rho, self.nu, self.g = fl.density, fl.viscosity, fl.gravity
        # numerics.velocity_filter: a fluid-pairs-only viscosity nu_f = filter * l0 sqrt(g l0), vanishing as l0^1.5
        self.nu_filter = n.velocity_filter * n.spacing * math.sqrt(fl.gravity * n.spacing)
        # each fluid particle carries an equal share of the rest liquid's exact volume (2D: times the
        # tank's length): the lattice of a curved tank holds a little more or less than l0^D a particle
        self.particle_volume = self.scene.liquid_volume() / self.nf   # [m^3]
        self.mass = self.rho * self.particle_volume                  # [kg]
        self.liquid_mass = self.mass * self.nf
        # the number density a particle with a full neighbourhood has (numerics.density_reference): the density
        # term's reference and the free-surface thresholds' unit
        self.n_reference_fluid, n_reference = self._reference_density(ps)
        self.n_reference = backend.asarray(n_reference)
        # numerics.density_term_estimate: the density term's estimate and its reference, rho_W of a full
        # neighbourhood (the lattice's, or the relaxed arrangement's as n_ref is)
        self.density_estimate = ppe.DENSITY_ESTIMATES[n.density_term_estimate]
        self.wendland_reference = (self._wendland_reference() if n.density_term_estimate != "number_density"
                                   else None)
        self.pos = backend.asarray(pos[:self.nf])
        self.vel = xp.zeros_like(self.pos)
        z = pos[:self.nf + self.nw, d - 1]
        self.pressure = backend.asarray(np.maximum(self.rho * self.g * (self.scene.z_fill - z), 0.0))
        self.pressure_dummy = xp.zeros(self.nd, dtype=self.pressure.dtype)
        self.dummy_offset_dev = backend.asarray(self.dummy_offset)
        self.dummy_nearest_dev = backend.asarray(self.dummy_nearest, dtype=np.int64)
        self.t, self.steps = 0.0, 0
        self.nbrs = None          # the neighbour list (a value the state carries: nbrs = nbrs.update(r))
        self.surface_detector = surface.SURFACE_DETECTORS[n.surface_detector]
        self.need_f = surface.needs_f_vector(n.surface_detector)
        self.source = ppe.PPE_SOURCES[n.ppe_source]
        self.sound_speed = n.sound_speed * math.sqrt(self.g * self.scene.fill_depth)   # [m/s], 0: incompressible
        self.boundary_model = boundary.BOUNDARY_MODELS[n.boundary_model]
        self.stabiliser = stabilisers.STABILISERS[n.stabiliser]
        self.motion = motion.make_motion(cfg.excitation)
        centre = cfg.excitation.rotation_centre
        self.rot_centre_h = np.asarray(centre, float) if len(centre) else np.asarray(self.scene.centre, float)
        self.rot_centre = backend.asarray(self.rot_centre_h)
        self.wall_arm = backend.asarray(walls - self.rot_centre_h)           # tank-frame arms of the static particles
        self.dummy_arm = backend.asarray(dummies - self.rot_centre_h)
        self.shifter = shifting.SHIFTERS[n.shifting]
        self.surface_pressure = surface.SURFACE_PRESSURES[n.surface_pressure]
        self.blend_target = surface.SURFACE_BLEND_TARGETS[n.surface_blend_target]
        # the 'previous' target's lag limits the step (surface.blend_step_limit): an adaptive step keeps under it,
        # a fixed one above it is warned of (it may go unstable: docs/accuracy.md, the stress table)
        self.blend_dt_max = (surface.blend_step_limit(self.l0, self.g)
                             if n.surface_blend > 0 and n.surface_blend_target == "previous" else math.inf)
        if not n.adaptive_dt and n.dt > self.blend_dt_max:
            warnings.warn(f"numerics.dt = {n.dt:g} s is above the surface blend's step limit {self.blend_dt_max:.3g} s "
                          f"at l0 = {self.l0:g} m (solver.surface.blend_step_limit): the run may go unstable; take a "
                          "smaller dt or numerics.adaptive_dt = true", RuntimeWarning, stacklevel=2)
        # the divergence at r^n sees a particle's approach one step late: beyond 0.1 l0 a step it ran unstable in 3
        # of 6 seeded stress runs, halfway ('midpoint') in 4 of 6, against none at r* (docs/accuracy.md, 'The
        # divergence at r^n as the default'); with every operator at r^n (operator_positions) the geometry is one
        if (n.divergence_positions != "predicted" and n.operator_positions == "predicted"
                and n.dt > DIVERGENCE_CURRENT_STEP_PER_SPACING * self.l0 * (1 + 1e-9)):
            k = DIVERGENCE_CURRENT_STEP_PER_SPACING
            warnings.warn(f"numerics.divergence_positions = '{n.divergence_positions}' with numerics.dt = {n.dt:g} s, "
                          f"above {k:g} l0 = {k * self.l0:.3g} s: the run may go unstable; take a smaller dt or "
                          "divergence_positions = 'predicted'", RuntimeWarning, stacklevel=2)
        # <grad 1> and the F-vector, for shifting and the surface's normal
        self.need_vectors = n.shifting != "none" or n.surface_pressure != "zero"
        self.speed_limit = n.speed_limit or 10.0 * math.sqrt(self.g * self.scene.characteristic_size)
        self._probe_setup(walls)
        self.wall_force = wall_force.WALL_FORCES[cfg.output.wall_force](self.scene, walls, l0, d, backend)
        self.last = {}
        self.settled = False     # the settling phase has run (it runs once, before t = 0)
        self.settling = False    # inside it: gravity alone, no tank motion

    # ------------------------------------------------------------------ helpers
    def _wall_density_parts(self, ps) -> tuple[np.ndarray, np.ndarray]:
        """Each wall particle's number density in the tank filled to the top, in two parts, (Nw,) each: from
        the wall and dummy particles, and from the full tank's fluid lattice sites (computed once: the walls'
        offset and the reference density both take them)."""
        if getattr(self, "_wall_parts", None) is not None:
            return self._wall_parts
        from .kernels import KERNELS
        kern, re = KERNELS[self.cfg.numerics.kernel], self.radii["number_density"]
        walls = ps.positions[ps.n_fluid:ps.n_fluid + ps.n_wall]
        boundary = ps.positions[ps.n_fluid:]
        parts = []
        for others, self_pairs in ((boundary, True), (ps.full_lattice, False)):
            total = np.zeros(len(walls))
            near = cKDTree(others).query_ball_point(walls, re)
            for k, js in enumerate(near):
                r = np.linalg.norm(others[js] - walls[k], axis=1)
                total[k] += kern(r[r > 0] if self_pairs else r, re).sum()
            parts.append(total)
        self._wall_parts = (parts[0], parts[1])
        return self._wall_parts

    def _wall_density_offset(self, ps) -> np.ndarray:
        """n0 minus each wall particle's number density in the tank filled to the top, (Nw,).

        Wall rows of the PPE compare n* with n0 (eq. 7); off the lattice a wall particle's own
        neighbourhood of walls, dummies and a full liquid is not n0, and without this offset that
        difference would be a spurious source at every wall particle.
        """
        boundary_part, fluid_part = self._wall_density_parts(ps)
        return self.n0["number_density"] - (boundary_part + fluid_part)

    def _relaxed_reference(self) -> bool:
        """Whether numerics.density_reference takes the relaxed arrangement's sums ('relaxed', or 'auto' in 3D)."""
        ref = self.cfg.numerics.density_reference
        return ref == "relaxed" or (ref == "auto" and self.dim == 3)

    def _reference_density(self, ps) -> tuple[float, np.ndarray]:
        """(the fluid rows' reference number density, every row's (Nf + Nw,)), numerics.density_reference.

        'lattice' (and 'auto' in 2D): n0 (eq. 6) everywhere.  'relaxed' (and 'auto' in 3D): a fluid particle's
        full neighbourhood is the relaxed arrangement's, ratio n0 (operators.relaxed_density_ratio); a wall
        particle's is its own static walls and dummies plus ratio times its share of the full tank's fluid
        lattice, so that, with the walls' offset, a wall beside a relaxed liquid at its true density sees no
        density error.
        """
        n0 = self.n0["number_density"]
        n = self.cfg.numerics
        if not self._relaxed_reference():
            return n0, np.full(self.nf + self.nw, n0)
        ratio = relaxed_density_ratio(n.kernel, n.re_number_density, self.dim)
        _, fluid_part = self._wall_density_parts(ps)
        return ratio * n0, np.concatenate([np.full(self.nf, ratio * n0), n0 - (1.0 - ratio) * fluid_part])

    def _wendland_reference(self) -> float:
        """rho_W of a fully surrounded particle [-] for numerics.density_term_estimate's Wendland sums: the lattice's
        sum, times operators.relaxed_wendland_ratio where the density reference is the relaxed one."""
        n = self.cfg.numerics
        lattice = wendland_lattice_sum(n.re_density_term, self.dim)
        if not self._relaxed_reference():
            return lattice
        return lattice * relaxed_wendland_ratio(n.kernel, n.re_number_density, n.re_density_term, self.dim)

    def _probe_setup(self, walls):
        out = self.cfg.output
        probes = np.asarray(out.probes, float) if len(out.probes) else self.scene.default_probes()
        if probes.ndim != 2 or probes.shape[1] != self.dim:
            raise ValueError(f"output.probes: expected points of {self.dim} coordinates, got {out.probes!r}")
        k = 2 if self.dim == 2 else 4
        _, idx = cKDTree(walls).query(probes, k=k)
        self.probes = probes
        self.probe_index = self.backend.asarray(self.nf + np.atleast_2d(idx), dtype=np.int64)
        g = np.asarray(out.gauges, float) if len(out.gauges) else self.scene.default_gauges()
        self.gauges = g.ravel()
        # the rest level of each gauge strip, from the untilted initial lattice
        from dataclasses import replace
        cfg = self.cfg
        flat = build_particles(replace(cfg, excitation=replace(cfg.excitation, initial_tilt=0.0)), self.scene)
        self.gauge_rest = self._strip_elevation(flat.positions[:flat.n_fluid], xp=np, rest=0.0)

    def _strip_elevation(self, pos, xp=None, rest=None):
        """Free-surface elevation [m] at each gauge: liquid volume in a vertical strip of width 2 l0
        (and depth 2 l0 about x = 0 in 3D) over the strip's plan area, minus its rest value.

        A volume gauge, not the highest particle: splashes and single particles do not make it jump.
        """
        xp = self.xp if xp is None else xp
        d, l0 = self.dim, self.l0
        y = pos[:, d - 2]
        sel = (xp.abs(pos[:, 0]) < l0) if d == 3 else None
        area = (2 * l0) ** (d - 1)
        out = []
        for yg in self.gauges:
            m = xp.abs(y - yg) < l0
            if sel is not None:
                m &= sel
            out.append(float(xp.count_nonzero(m)) * l0 ** d / area)
        return np.asarray(out) - (self.gauge_rest if rest is None else rest)

    def settle(self) -> None:
        """Relax the initial particles for numerics.settle_time under gravity alone, zeroing the velocities
        after every step; the clock then restarts at t = 0 with the liquid at rest."""
        n = self.cfg.numerics
        steps = int(round(n.settle_time / n.dt))
        self.settling = True
        try:
            for _ in range(steps):
                self.step()
                self.vel[...] = 0.0
        finally:
            self.settling = False
        self.t, self.steps, self.settled = 0.0, 0, True

    def kinematics(self, t: float) -> motion.Kinematics:
        """The tank's motion at time t (at rest while settling)."""
        if self.settling:
            z = np.zeros(3)
            return motion.Kinematics(z, z, z, z, np.eye(3), z, z)
        return self.motion.at(t)

    def body_acceleration(self, t: float) -> np.ndarray:
        """The body force per unit mass that every particle shares, R^T (g - d''), in the tank frame, (D,) [m/s^2]
        (the whole body force unless the tank rotates: solver.motion)."""
        return motion.uniform_body(self.kinematics(t), self.g)[3 - self.dim:]

    def _body_fields(self, kin, pos, vel):
        """(fluid (Nf, D), wall (Nw, D), dummy (Nd, D)) body forces of a rotating tank; one (D,) vector for all
        three when it does not rotate."""
        xp, d = self.xp, self.dim
        uniform = motion.uniform_body(kin, self.g)
        if not kin.rotates:
            b = self.backend.asarray(uniform[3 - d:])
            return b, b, b
        return (motion.body_field(xp, kin, uniform, pos - self.rot_centre, vel, d),
                motion.body_field(xp, kin, uniform, self.wall_arm, None, d),
                motion.body_field(xp, kin, uniform, self.dummy_arm, None, d))

    def time_step(self) -> float:
        n = self.cfg.numerics
        if not n.adaptive_dt:
            return n.dt
        umax = float(self.xp.sqrt(self.xp.max(self.xp.sum(self.vel * self.vel, axis=1))))
        return min(n.dt, n.courant_max * self.l0 / max(umax, 1e-12), self.blend_dt_max)

    # --------------------------------------------------------------------- step
    def step(self) -> dict:
        """Advance one time step; returns this step's force, CG statistics and dt (device scalars where possible)."""
        xp, be, n = self.xp, self.backend, self.cfg.numerics
        nf, l0 = self.nf, self.l0
        dt = self.time_step()
        kin = self.kinematics(self.t)
        body, body_w, body_d = self._body_fields(kin, self.pos, self.vel)
        # 1. explicit part: gravity and the tank's inertia, then viscosity of u^n evaluated at r*
        #    (one pair geometry per step; the viscous displacement dt^2 nu lap u is far below rounding of l0)
        u_star = self.vel + dt * body
        pos_star = self.pos + dt * u_star
        # numerics.operator_positions 'current': the step's one pair geometry at r^n (eq. 7's n^k) instead of r*;
        # 'midpoint': halfway, r^n + dt u* / 2 (the look-ahead's damping halved: docs/accuracy.md)
        pos_geometry = (pos_star if n.operator_positions == "predicted" else self.pos if n.operator_positions == "current"
                        else self.pos + (0.5 * dt) * u_star)
        self.nbrs = be.neighbour_list(pos_geometry) if self.nbrs is None else self.nbrs.update(pos_geometry)
        nb = be.pairs(self.nbrs, pos_geometry)
        visc_wall, n_star = None, None
        if self.nu > 0 or self.nu_filter > 0:
            near = None
            if self.nu_filter > 0 and n.velocity_filter_scope == "near_surface":
                # this step's n* at r*, the one step 3 uses (one pair geometry per step)
                n_star = be.number_density(nb)
                near = self.near_surface_rows(n_star[:nf], n.velocity_filter_density_limit)
            visc, visc_wall = be.viscous_acceleration(nb, self.vel, self.nu, self.nu_filter, near)
            u_star += dt * visc
            pos_star += (dt * dt) * visc
        # 2. stabiliser
        dv, _ = self.stabiliser(be, nb, u_star, n, l0)
        if dv is not None:
            u_star += dv
            pos_star += dt * dv
        # 3. number density and free surface (already evaluated for the near-surface velocity filter)
        if n_star is None:
            n_star = be.number_density(nb)
        n0 = self.n_reference_fluid
        f_norm = be.f_vector_norm(nb) if self.need_f else None
        surf_f = self.surface_detector(xp, n_star[:nf], f_norm, n0, self.f0, n.beta, n.alpha, n.f_vector_density_limit)
        surf_w = (n_star[nf:] < n.beta * self.n_reference[nf:]) | ~be.fluid_wall_contact(nb)
        keep = ~xp.concatenate([surf_f, surf_w])
        # 4. PPE
        # numerics.divergence_positions 'current': the divergence on the step's starting positions r^n (a second pair
        # geometry, from candidates valid for r^n too), so that a particle's run into a wall or a neighbour over the
        # predictor's dt u* does not inflate it
        # 'midpoint': halfway, (r^n + r*) / 2, half the predictor's look-ahead
        if n.divergence_positions == "predicted" or n.operator_positions != "predicted":
            nb_div = nb      # (with every operator at r^n or halfway the divergence is there too; config refuses 'midpoint')
        else:
            pos_div = self.pos if n.divergence_positions == "current" else 0.5 * (self.pos + pos_star)
            nb_div = be.pairs(self.nbrs.update(pos_div), pos_div)
        div = source_divergence(be, nb_div, u_star, body, body_w, dt, n.wall_divergence, n.divergence_wall_velocity)
        vectors = be.shifting_vectors(nb) if self.need_vectors else None
        p_surface_all = self.surface_pressure(xp, vectors[1], body, self.rho, l0) if vectors is not None else None

        # the density term's weight: per step, or from a time scale (the same correction rate at any dt)
        tau = n.density_relaxation_time
        gamma = min(1.0, dt / tau) if tau > 0 else n.gamma
        # numerics.density_term_estimate: the fluid rows' density from another estimate, in n* units
        n_source = n_star
        if n.density_term_estimate != "number_density":
            n_source = n_star.copy()
            estimate = self.density_estimate(be, nb, n_star[:nf], self.n_reference_fluid, self.wendland_reference,
                                             n.re_density_term * l0)
            if n.density_term_estimate_limit > 0:    # eq. 6's n* where the free surface cuts the support short
                estimate = xp.where(self.near_surface_rows(n_star[:nf], n.density_term_estimate_limit), n_star[:nf],
                                    estimate)
            n_source[:nf] = estimate
        # numerics.density_term_limit: the density term only where n* >= limit n_ref, the rows the free surface cuts
        # short taking n_ref (the divergence term alone); 0 (the default) leaves n* as it is
        if n.density_term_limit > 0:
            n_source = n_source.copy()
            n_source[:nf] = xp.where(self.near_surface_rows(n_star[:nf], n.density_term_limit),
                                     self.n_reference_fluid, n_source[:nf])
        # numerics.hydrostatic_laplacian_limit: eq. 5's row of the hydrostatic field reads c rho b . M_i where the free
        # surface cuts the support short (M_i its first moment); the rows n* < limit n_ref take it out of the source
        hydrostatic_rows = None
        if n.hydrostatic_laplacian_limit > 0:
            hydrostatic_rows = self.hydrostatic_laplacian_term(nb, body, n_star[:nf])
        # artificial compressibility: DP/Dt = -rho c^2 div u adds k (P - P^n), k = 1/(c dt)^2, to the fluid rows
        k_c = 1.0 / (self.sound_speed * dt) ** 2 if self.sound_speed > 0 else 0.0

        # 'local': the fluid rows' Laplacian coefficient 2D / S_i from each particle's own neighbourhood instead of
        # eq. 5's 2D / (lambda0 n0); the matrix keeps eq. 5's, so the source is scaled by S_i / (lambda0 n0)
        lap_scale = (be.laplacian_second_moment(nb) * (be.laplacian_coefficient() / (2.0 * self.dim))
                     if n.laplacian_normalisation == "local" else None)

        def assemble(keep, surf_f):
            """(b, the diagonal term of the kept fluid rows: the sound speed's k and the surface blend's penalty)."""
            b = self.source(div, n_source, self.n_reference, self.rho, dt, gamma) * keep
            if lap_scale is not None:
                b[:nf] *= lap_scale
            if hydrostatic_rows is not None:
                # (after the local coefficient's scaling: the term belongs to the matrix's eq. 5 row)
                b[:nf] -= hydrostatic_rows * keep[:nf]
            k_rows = k_c
            if k_c:
                b[:nf] += k_c * self.pressure[:nf] * keep[:nf]
            if n.wall_rows == "hydrostatic":
                # wall rows: sum_j W_ij (P_w - P_j) = rho b . sum_j W_ij (r_w - r_j), the normal momentum balance
                # at a wall at rest, instead of a zero normal gradient
                b[nf:] += (self.rho * be.laplacian_coefficient()) * motion.project(xp, be.wall_moment(nb), body_w) * keep[nf:]
            if p_surface_all is not None:
                p_surface = p_surface_all * surf_f
                b = b + be.dirichlet_coupling(nb, keep, p_surface)
                b[:nf] += p_surface     # identity rows: P = the surface value
            if n.surface_blend > 0:
                # rows near the free-surface threshold: a penalty k (P - target) rising to a Dirichlet condition
                # (the target: numerics.surface_blend_target, P_s or the particle's P^n)
                s = surface.surface_blend_weight(xp, n_star[:nf], n0, n.beta, n.surface_blend) * keep[:nf]
                k_blend = be.laplacian_coefficient() * n_star[:nf] * s / (1.0 - s)
                target = self.blend_target(xp, p_surface_all, self.pressure[:nf])
                if target is not None:      # None: the surface value of the 'zero' model
                    b[:nf] += k_blend * target
                k_rows = k_c + k_blend
            if n.zero_pressure_fill > 0:
                # the neighbourhood the free surface cuts off, as neighbours at P = 0: a diagonal term, no source
                k_rows = k_rows + self.zero_pressure_fill_diagonal(n_star[:nf], keep[:nf])
            return b, k_rows

        b, k_rows = assemble(keep, surf_f)
        a, diag = be.ppe_matrix(nb, keep, k_rows)
        if n.surface_share_max > 0:
            # rows held mostly by Dirichlet neighbours (a thin sheet, a splash) join the free surface
            share = be.dirichlet_coupling(nb, keep, xp.ones(nf))[:nf] / diag[:nf]
            extra = (share > n.surface_share_max) & keep[:nf]
            if bool(extra.any()):
                surf_f = surf_f | extra
                keep = ~xp.concatenate([surf_f, surf_w])
                b, k_rows = assemble(keep, surf_f)
                a, diag = be.ppe_matrix(nb, keep, k_rows)
        p, iters, res = be.pcg(a, b, self.pressure * keep, diag, n.cg_tol, n.cg_maxiter)
        p_dummy = self.boundary_model(xp, p[nf:], self.dummy_nearest_dev, self.dummy_offset_dev, self.rho, body_d)
        # 5. correction
        if n.clamp_negative_pressure:
            pc, pdc = xp.maximum(p, 0.0), xp.maximum(p_dummy, 0.0)
        else:
            pc, pdc = p, p_dummy
        grad, wall_sum = be.pressure_gradient(nb, pc, pdc, n.gradient_model, n.gradient_repulsion, n.wall_repulsion)
        if n.surface_repulsion != 1.0:
            # the gradient is linear in eps: on the surface rows eps_s = surface_repulsion eps, from the
            # operator at eps and at 0 (no backend needs a per-particle eps)
            grad_0, _ = be.pressure_gradient(nb, pc, pdc, n.gradient_model, 0.0, n.wall_repulsion)
            grad = xp.where(surf_f[:, None], grad_0 + n.surface_repulsion * (grad - grad_0), grad)
        u_new = u_star - (dt / self.rho) * grad
        pos_new = pos_star - (dt * dt / self.rho) * grad
        shift = self.shifter(be, nb, vectors, surf_f, n_star[:nf], n0, n, l0)
        if shift is not None:
            pos_new += shift
        if n.position_update == "mean_velocity":
            # r^n + dt u^{n+1} (+ shift) -> r^n + dt (u^n + u^{n+1}) / 2 (+ shift).  The hard wall first takes the
            # end velocity's positions, as without the update, so that a particle it would carry past the wall
            # loses its outward velocity before that velocity enters the mean (with the one hard wall after the
            # update, the stress suite's A x3 stopped at 4.4 s: docs/accuracy.md, 'The mean-velocity position update')
            pos_new, u_new, penetration_end = self._hard_wall(pos_new, u_new)
            pos_new -= (0.5 * dt) * (u_new - self.vel)
        else:
            penetration_end = None
        # 6. hard wall
        pos_new, u_new, penetration = self._hard_wall(pos_new, u_new)
        if penetration_end is not None:
            penetration = xp.maximum(penetration, penetration_end)
        force, moment = self.wall_force(xp, p[nf:], wall_sum, self.rho, body_w, self.rot_centre)
        if visc_wall is not None:
            force = force + self.mass * visc_wall
        weight = self.liquid_mass * body if body.ndim == 1 else self.mass * xp.sum(body, axis=0)
        force_momentum = weight - self.mass * xp.sum(u_new - self.vel, axis=0) / dt
        # positions and velocities stay in the backend's particle precision (float32: the float64 PPE solve of
        # the NumPy backend's float32 would otherwise promote them after the first step)
        self.pos, self.vel = be.asarray(pos_new), be.asarray(u_new)
        self.pressure, self.pressure_dummy = p, p_dummy
        self.t += dt
        self.steps += 1
        self.last = {"n_star": n_star, "keep": keep, "surface_fluid": surf_f, "penetration": penetration}
        if not math.isfinite(res) or (iters >= n.cg_maxiter and res > 1e3 * n.cg_tol):
            raise InstabilityError(self.t, f"the PPE did not converge (residual {res:.3g} after {iters} iterations)",
                                   "reduce numerics.dt or check the configuration")
        if kin.rotates:
            force_inertial = be.asarray(kin.rotation[3 - self.dim:, 3 - self.dim:]) @ force
        else:
            force_inertial = force
        return {"force": force, "force_momentum": force_momentum, "force_inertial": force_inertial, "moment": moment,
                "cg_iterations": iters, "cg_residual": res, "dt": dt}

    def near_surface_rows(self, n_star_fluid, limit: float):
        """The fluid rows the free surface cuts short: n* < limit n_ref (the near-surface velocity filter's scope,
        density_term_limit, zero_pressure_fill_limit and hydrostatic_laplacian_limit)."""
        return n_star_fluid < limit * self.n_reference_fluid

    def hydrostatic_laplacian_term(self, nb, body, n_star_fluid):
        """numerics.hydrostatic_laplacian_limit's share of the fluid rows' source, (Nf,) [Pa/m^2]: c rho b_i . M_i on
        the rows with n* < limit n_ref, 0 on the others (``body``: the fluid's body force, (D,) or (Nf, D)).

        Eq. 5's row c sum_j W_ij (P_j - P_i) of the hydrostatic field P = rho b . r + const reads c rho b . M_i,
        M_i = sum_j W_ij (r_j - r_i) over the row's PPE neighbours (Backend.laplacian_first_moment): 0 on a full
        support, but where the free surface cuts the support short M_i points into the liquid and the term is of
        order rho g / l0.  Taken out of the row (b_i - this), the hydrostatic field solves the cut-short row as a
        full one, and the liquid need not compress to hold its weight.
        """
        xp, be = self.xp, self.backend
        term = (self.rho * be.laplacian_coefficient()) * motion.project(xp, be.laplacian_first_moment(nb), body)
        return term * self.near_surface_rows(n_star_fluid, self.cfg.numerics.hydrostatic_laplacian_limit)

    def zero_pressure_fill_diagonal(self, n_star_fluid, keep_fluid):
        """numerics.zero_pressure_fill's PPE term, one per fluid row [1/m^2]: c theta max(n_ref - n*_i, 0) on kept rows.

        Eq. 5's row c sum_j W_ij (P_i - P_j) over the neighbours a particle has; the W it lacks against a full
        neighbourhood, n_ref - n*_i, joins it as neighbours at P = 0, which adds c (n_ref - n*_i) P_i to the diagonal
        and nothing to the source.  n* stands for the Laplacian's kernel sum, which needs the two radii equal
        (solver.config checks it).  numerics.zero_pressure_fill_limit > 0 keeps the term to the rows with
        n* < limit n_ref.
        """
        xp, n = self.xp, self.cfg.numerics
        c = self.backend.laplacian_coefficient()
        term = (c * n.zero_pressure_fill) * xp.maximum(self.n_reference_fluid - n_star_fluid, 0.0) * keep_fluid
        if n.zero_pressure_fill_limit > 0:
            # only the rows the free surface cuts short: an interior row's deficit is its arrangement's, not a surface
            term = term * self.near_surface_rows(n_star_fluid, n.zero_pressure_fill_limit)
        return term

    def _hard_wall(self, pos, vel):
        """Keep fluid particles wall_clearance l0 inside the tank surface, removing outward normal velocity.

        Also returns how far the deepest particle had got past the tank surface before the correction
        [m] (a device scalar; negative when none reached it): what the pressure alone let through.
        """
        xp = self.xp
        clearance = (self.cfg.numerics.wall_clearance + 1e-6) * self.l0
        phi = self.scene.signed_distance(pos, xp)
        bad = phi > -clearance
        if bool(bad.any()):
            idx = xp.nonzero(bad)[0]
            p = pos[idx]
            normal = self.scene.outward_normal(p, 1e-3 * self.l0, xp)
            pos[idx] = p - ((phi[idx] + clearance)[:, None]) * normal
            vn = xp.sum(vel[idx] * normal, axis=1)
            vel[idx] = vel[idx] - (xp.maximum(vn, 0.0)[:, None]) * normal
        return pos, vel, phi.max()

    def check(self, dt: float) -> None:
        """Stop with a clear message on NaN, a particle outside the tank, a speed or Courant number over its limit."""
        xp, n = self.xp, self.cfg.numerics
        u2 = xp.sum(self.vel * self.vel, axis=1)
        umax = float(xp.sqrt(xp.max(u2)))
        if not math.isfinite(umax) or not bool(xp.isfinite(self.pressure).all()):
            raise InstabilityError(self.t, "NaN in the velocities or pressures", "reduce numerics.dt")
        if umax > self.speed_limit:
            raise InstabilityError(self.t, f"a particle moves at {umax:.3g} m/s (limit {self.speed_limit:.3g} m/s)",
                                   "reduce numerics.dt, or raise numerics.speed_limit if the flow is really that fast")
        courant = umax * dt / self.l0
        if not n.adaptive_dt and courant > n.courant_max:
            raise InstabilityError(self.t, f"Courant number {courant:.3g} over numerics.courant_max = {n.courant_max}",
                                   "reduce numerics.dt or set numerics.adaptive_dt = true")
        if float(self.scene.signed_distance(self.pos, xp).max()) > 1e-3 * self.l0:
            raise InstabilityError(self.t, "a fluid particle left the tank", "reduce numerics.dt")

    # -------------------------------------------------------------- diagnostics
    def diagnostics(self) -> dict:
        """Host values at the current state: probes, gauges, kinetic energy, volume, free-surface count."""
        xp, be, nf = self.xp, self.backend, self.nf
        probe_p = be.to_host(xp.mean(self.pressure[self.probe_index], axis=1))
        elev = self._strip_elevation(self.pos)
        ke = 0.5 * self.mass * float(xp.sum(self.vel * self.vel))
        n_star = self.last.get("n_star")
        if n_star is None:
            volume = self.particle_volume * nf
            n_surface = 0
        else:
            surf = self.last["surface_fluid"]
            ratio = xp.where(surf, 1.0, self.n_reference_fluid / xp.maximum(n_star[:nf], 1e-12))
            volume = self.particle_volume * float(xp.sum(ratio))
            n_surface = int(xp.sum(surf))
        return {"probe_pressure": probe_p, "elevation": elev, "kinetic_energy": ke, "volume": volume,
                "n_surface": n_surface}

    # ---------------------------------------------------------------- state i/o
    def state(self) -> dict:
        """Host copy of everything a resumed run needs (checkpoints)."""
        be = self.backend
        return {"t": self.t, "steps": self.steps, "positions": be.to_host(self.pos), "velocities": be.to_host(self.vel),
                "pressure": be.to_host(self.pressure), "pressure_dummy": be.to_host(self.pressure_dummy),
                "neighbour_reference": be.to_host(self.nbrs.reference if self.nbrs is not None else self.pos)}

    def load_state(self, s: dict) -> None:
        be = self.backend
        self.t, self.steps = float(s["t"]), int(s["steps"])
        self.pos, self.vel = be.asarray(s["positions"]), be.asarray(s["velocities"])
        self.pressure, self.pressure_dummy = be.asarray(s["pressure"]), be.asarray(s["pressure_dummy"])
        self.nbrs = be.neighbour_list(be.asarray(s["neighbour_reference"]))
        self.settled = True   # a saved state is past the settling phase

    def snapshot(self, inertial: bool = False) -> dict:
        """Host arrays of one particle snapshot: fluid and wall positions, velocities, pressure and type.

        Also the last step's number density n* of the fluid and wall rows (``number_density``, (nf + nw,))
        and the fluid particles' free-surface flags (``surface_fluid``, (nf,) bool): None before the first
        step (the initial state of a run without settling).  ``inertial``: also ``position_inertial``,
        ``velocity_inertial`` (fluid) and ``wall_position_inertial``, ``wall_velocity_inertial``
        (:func:`solver.motion.inertial_points` at the current time).
        """
        be = self.backend
        n_star, surf = self.last.get("n_star"), self.last.get("surface_fluid")
        out = {"time": self.t, "position": be.to_host(self.pos), "velocity": be.to_host(self.vel),
               "pressure": be.to_host(self.pressure[:self.nf]),
               "wall_position": self.particles.positions[self.nf:self.nf + self.nw],
               "wall_pressure": be.to_host(self.pressure[self.nf:]),
               "number_density": None if n_star is None else be.to_host(n_star),
               "surface_fluid": None if surf is None else be.to_host(surf)}
        if inertial:
            kin = self.kinematics(self.t)
            out["position_inertial"], out["velocity_inertial"] = motion.inertial_points(
                kin, out["position"], out["velocity"], self.rot_centre_h, self.dim)
            out["wall_position_inertial"], out["wall_velocity_inertial"] = motion.inertial_points(
                kin, out["wall_position"], None, self.rot_centre_h, self.dim)
        return out

    # ------------------------------------------------------------------ samples
    def record(self, series: Series, means: dict, iters, res, dt):
        """Append one sample to ``series``: the interval means of the step's forces and moment (host arrays,
        ``means``), the CG statistics and dt given by the driver (solver.driver.Run), the current
        diagnostics and the tank's motion."""
        d = self.diagnostics()
        pad = lambda v: np.concatenate([np.zeros(3 - self.dim), np.asarray(v, float)])  # noqa: E731
        vec = {k: (pad(v) if len(v) == self.dim else np.asarray(v, float)) for k, v in means.items()}
        kin = self.kinematics(self.t)
        e = self.cfg.excitation
        axis = motion.AXES[e.axis] if e.motion == "harmonic" else 1
        series.append(time=self.t, force=vec["force"], force_momentum=vec["force_momentum"],
                      force_inertial=vec["force_inertial"], moment=vec["moment"],
                      probe_pressure=d["probe_pressure"],
                      elevation=d["elevation"], kinetic_energy=d["kinetic_energy"], volume=d["volume"],
                      n_surface=d["n_surface"], cg_iterations=float(iters), cg_residual=float(res), dt=float(dt),
                      tank_displacement=float(kin.displacement[axis]), tank_angles=np.asarray(kin.angles, float))
