"""The tank's rigid motion, by name (``excitation.motion``), and the body force it gives in the tank's frame.

The simulation stays in the tank's frame: walls never move there, so the neighbour search and the
wall treatment are those of a tank at rest.  The motion is the translation d(t) of the centre of
rotation c and the rotation R(t) (tank frame -> inertial frame) about it, R = Rz(yaw) Ry(pitch)
Rx(roll) (intrinsic z-y-x, the ship convention: roll about x, the cylinder's axis; pitch about y,
the sway axis; yaw about z, up).  A particle at tank-frame position r (measured from c) with velocity
v feels, per unit mass,

    b = R^T g - R^T d'' - alpha x r - omega x (omega x r) - 2 omega x v

(gravity rotated into the tank frame, the translation's inertia, the Euler, centrifugal and Coriolis
terms; omega and alpha the angular velocity and acceleration in the tank frame).  Without rotation
b is the same vector for every particle.

* ``harmonic`` -- the translation A sin(2 pi f t + phase) along ``excitation.axis`` (sway y, surge x,
  heave z; ramped over ``ramp_periods``), plus roll, pitch and yaw each
  amplitude sin(2 pi f t + phase) (their own frequencies; 0 takes ``excitation.frequency``).
* ``file`` -- columns t, x, y, z[, roll, pitch, yaw] (m, rad; comma or whitespace separated, lines
  starting with # skipped) from ``excitation.motion_file``, interpolated by not-a-knot cubic splines
  (scipy.interpolate.CubicSpline): position, velocity and acceleration continuous.  The motion is
  taken relative to the file's first row (the tank starts where the file starts); before the first
  and after the last time it is held at the end values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ConfigError
from .registry import registry

MOTIONS, register_motion = registry()


@dataclass(frozen=True)
class Kinematics:
    """The tank's motion at one instant: translation of the centre of rotation (inertial frame) and the
    rotation (angles, R, and omega, alpha in the tank frame)."""

    displacement: np.ndarray    # (3,) d [m]
    velocity: np.ndarray        # (3,) d' [m/s]
    acceleration: np.ndarray    # (3,) d'' [m/s^2]
    angles: np.ndarray          # (3,) roll, pitch, yaw [rad]
    rotation: np.ndarray        # (3, 3) R, tank -> inertial
    omega: np.ndarray           # (3,) angular velocity, tank frame [rad/s]
    alpha: np.ndarray           # (3,) angular acceleration, tank frame [rad/s^2]

    @property
    def rotates(self) -> bool:
        return bool(np.any(self.omega != 0.0) or np.any(self.alpha != 0.0) or np.any(self.angles != 0.0))


def rotation_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll): tank frame -> inertial frame."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def body_rates(angles, rates, accels):
    """omega and alpha in the tank frame from the z-y-x Euler angles, their rates and second derivatives."""
    phi, th, _ = angles
    p1, t1, y1 = rates
    p2, t2, y2 = accels
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    omega = np.array([p1 - y1 * st, t1 * cf + y1 * sf * ct, -t1 * sf + y1 * cf * ct])
    alpha = np.array([p2 - y2 * st - y1 * t1 * ct,
                      t2 * cf - t1 * p1 * sf + y2 * sf * ct + y1 * p1 * cf * ct - y1 * t1 * sf * st,
                      -t2 * sf - t1 * p1 * cf + y2 * cf * ct - y1 * p1 * sf * ct - y1 * t1 * cf * st])
    return omega, alpha


def harmonic(t, amplitude, frequency, phase, ramp_periods):
    """s(t) A sin(w t + phase) with a half-cosine ramp s over ramp_periods; (value, rate, second derivative)."""
    if amplitude == 0.0 or frequency <= 0.0:
        return 0.0, 0.0, 0.0
    w = 2.0 * math.pi * frequency
    sn, cs = math.sin(w * t + phase), math.cos(w * t + phase)
    tr = ramp_periods / frequency
    if tr > 0 and t < tr:
        k = math.pi / tr
        s, s1, s2 = 0.5 * (1 - math.cos(k * t)), 0.5 * k * math.sin(k * t), 0.5 * k * k * math.cos(k * t)
    else:
        s, s1, s2 = 1.0, 0.0, 0.0
    a = amplitude
    return s * a * sn, s1 * a * sn + s * a * w * cs, s2 * a * sn + 2 * s1 * a * w * cs - s * a * w * w * sn


AXES = {"surge": 0, "sway": 1, "heave": 2}


@register_motion("harmonic")
class HarmonicMotion:
    """Translation along one axis and roll / pitch / yaw, each a (ramped) sine."""

    def __init__(self, excitation):
        e = excitation
        self.e = e
        self.axis = AXES[e.axis]
        f = e.frequency
        self.rot = [(e.roll_amplitude, e.roll_frequency or f, e.roll_phase),
                    (e.pitch_amplitude, e.pitch_frequency or f, e.pitch_phase),
                    (e.yaw_amplitude, e.yaw_frequency or f, e.yaw_phase)]
        self.rotating = any(a != 0.0 for a, _, _ in self.rot)

    def at(self, t: float) -> Kinematics:
        e = self.e
        d, v, a = np.zeros(3), np.zeros(3), np.zeros(3)
        d[self.axis], v[self.axis], a[self.axis] = harmonic(t, e.amplitude, e.frequency, e.phase, e.ramp_periods)
        if not self.rotating:
            z = np.zeros(3)
            return Kinematics(d, v, a, z, np.eye(3), z, z)
        ang, rate, acc = (np.array(x) for x in zip(*(harmonic(t, amp, f, ph, e.ramp_periods) for amp, f, ph in self.rot)))
        omega, alpha = body_rates(ang, rate, acc)
        return Kinematics(d, v, a, ang, rotation_matrix(*ang), omega, alpha)


def read_motion_file(path: str):
    """(t, columns (n, 6)) of a motion file; ConfigError naming the file for anything malformed."""
    p = Path(path)
    key = "excitation.motion_file"
    if not path:
        raise ConfigError(f"{key}: excitation.motion = 'file' needs a file")
    try:
        text = p.read_text()
    except OSError as exc:
        raise ConfigError(f"{key}: cannot read {path}: {exc.strerror or exc}") from None
    rows = []
    for k, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.replace(",", " ").split()
        try:
            vals = [float(x) for x in parts]
        except ValueError:
            if not rows:
                continue   # a header line
            raise ConfigError(f"{key}: {path} line {k}: not a number in {line!r}") from None
        if len(vals) not in (4, 7):
            raise ConfigError(f"{key}: {path} line {k}: expected 4 columns (t, x, y, z) or 7 (and roll, pitch, "
                              f"yaw), got {len(vals)}")
        rows.append(vals + [0.0] * (7 - len(vals)))
    if len(rows) < 4:
        raise ConfigError(f"{key}: {path}: at least 4 rows are needed for the cubic spline, got {len(rows)}")
    data = np.array(rows)
    if not np.all(np.isfinite(data)):
        raise ConfigError(f"{key}: {path}: contains a non-finite value")
    t = data[:, 0]
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ConfigError(f"{key}: {path}: time must increase strictly (row {k + 2}: t = {t[k + 1]} after {t[k]})")
    return t, data[:, 1:]


@register_motion("file")
class FileMotion:
    """Translation and rotation from a motion file (cubic splines)."""

    def __init__(self, excitation):
        from scipy.interpolate import CubicSpline

        t, cols = read_motion_file(excitation.motion_file)
        cols = cols - cols[0]   # relative to the first row
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self.spline = CubicSpline(t, cols, axis=0)
        self.rotating = bool(np.any(cols[:, 3:] != 0.0))

    def at(self, t: float) -> Kinematics:
        tc = min(max(t, self.t0), self.t1)
        inside = self.t0 <= t <= self.t1
        x = self.spline(tc)
        dx = self.spline(tc, 1) if inside else np.zeros(6)
        ddx = self.spline(tc, 2) if inside else np.zeros(6)
        if not self.rotating:
            z = np.zeros(3)
            return Kinematics(x[:3], dx[:3], ddx[:3], z, np.eye(3), z, z)
        omega, alpha = body_rates(x[3:], dx[3:], ddx[3:])
        return Kinematics(x[:3], dx[:3], ddx[:3], x[3:], rotation_matrix(*x[3:]), omega, alpha)


def make_motion(excitation):
    return MOTIONS[excitation.motion](excitation)


def uniform_body(kin: Kinematics, gravity: float) -> np.ndarray:
    """(3,) R^T g - R^T d'': the part of the body force that is the same for every particle."""
    g = np.array([0.0, 0.0, -gravity])
    if not kin.rotates:
        return g - kin.acceleration
    rt = kin.rotation.T
    return rt @ g - rt @ kin.acceleration


def body_field(xp, kin: Kinematics, uniform, r, v, dim: int):
    """b (N, D) at tank-frame positions ``r`` (from the centre of rotation) and velocities ``v`` (None: at rest)."""
    om, al = kin.omega, kin.alpha
    if dim == 2:   # the y-z plane: only roll (omega along x) acts in it
        wx, ax = float(om[0]), float(al[0])
        y, z = r[:, 0], r[:, 1]
        by = uniform[1] - ax * (-z) + wx * wx * y
        bz = uniform[2] - ax * y + wx * wx * z
        if v is not None:
            by = by + 2.0 * wx * v[:, 1]
            bz = bz - 2.0 * wx * v[:, 0]
        return xp.stack([by, bz], axis=1)
    om_, al_, u = (xp.asarray(x) for x in (om, al, uniform))
    cent = xp.cross(om_[None, :], xp.cross(om_[None, :], r))
    out = u[None, :] - xp.cross(al_[None, :], r) - cent
    if v is not None:
        out = out - 2.0 * xp.cross(om_[None, :], v)
    return out


def project(xp, vectors, body):
    """Row-wise vectors . b: ``vectors @ body`` for one body vector (D,), the row sums for a field (N, D)."""
    return vectors @ body if body.ndim == 1 else xp.sum(vectors * body, axis=1)


def to_inertial(kin: Kinematics, vec, dim: int) -> np.ndarray:
    """A tank-frame vector (D,) in the inertial frame (the y-z block of R in 2D)."""
    v = np.asarray(vec, float)
    r = kin.rotation[3 - dim:, 3 - dim:]
    return r @ v


def inertial_points(kin: Kinematics, r, v, centre, dim: int):
    """Tank-frame positions ``r`` (N, D) and velocities ``v`` (N, D; None: particles at rest in the tank) in the
    inertial frame, which coincides with the tank frame at rest: X = c + d + R (r - c), V = d' + R (v + omega x (r - c)),
    with c the centre of rotation (tank frame) and d its translation.  Host arrays, (N, D) each."""
    r = np.asarray(r, float)
    lo = 3 - dim
    rot = kin.rotation[lo:, lo:]
    arm = r - np.asarray(centre, float)
    x = np.asarray(centre, float) + kin.displacement[lo:] + arm @ rot.T
    om = kin.omega
    arm3 = np.concatenate([np.zeros((len(arm), lo)), arm], axis=1)
    rel = np.cross(np.broadcast_to(om, arm3.shape), arm3)[:, lo:]
    if v is not None:
        rel = rel + np.asarray(v, float)
    return x, kin.velocity[lo:] + rel @ rot.T
