"""Linear theory of a job: its tank's natural frequencies and each case's linear force amplitude.

:func:`job_theory` is the one computation behind ``sweepmps theory`` (:mod:`analysis.cli`,
which prints it as a table or, with ``--json``, :meth:`JobTheory.to_dict`) and
``sweepmps.theory()`` (which returns :meth:`JobTheory.to_dict`).  The natural
frequencies are the first case's tank's (:func:`analysis.linear.natural_frequencies`);
each case gets the steady amplitude of the linear sway force at its own frequency and
amplitude (:func:`analysis.linear.force_amplitude`; None at a resonance, and where the
translation is not a sway or the motion comes from a file), and a rolling case also the
roll's lateral force, in the inertial and the tank frame
(:func:`analysis.linear.roll_force_amplitude`).  Sway and roll forces superpose with their
phases; pitch and yaw are not covered (3D).  The first sway mode's damping ratio from the laminar
boundary layers (:func:`analysis.linear.boundary_layer_damping`, the first case's viscosity; with the
end walls where the case is 3D) is what the liquid's viscosity alone gives, to set a free decay's beside
(a particle spacing far above the Stokes layer does not resolve it, so a simulation's damping is its own).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sweepfiles.jobfile import Job, JobError

__all__ = ["JobTheory", "job_theory"]


def _num(v):
    return None if v is None or not math.isfinite(v) else float(v)


@dataclass(frozen=True)
class JobTheory:
    """The linear theory of a job (:func:`job_theory`)."""

    job: Job
    natural_frequencies_hz: list      # the first case's tank, lowest first (symmetric modes included)
    cases: list                       # per case: {frequency, amplitude, linear_force_amplitude_n (None: resonance
                                      # or not a sway)[, roll_frequency, roll_amplitude, linear_roll_force_*_n]}
    section_modes: object             # analysis.linear.Modes of the first case's tank
    resolution: int
    boundary_layer_damping_ratio: float = None   # the first sway mode's, the first case's tank and viscosity [-]

    def to_dict(self) -> dict:
        """What ``sweepmps theory --json`` prints: ``natural_frequencies_hz``, ``boundary_layer_damping_ratio``
        and ``cases``."""
        return {"natural_frequencies_hz": list(self.natural_frequencies_hz),
                "boundary_layer_damping_ratio": self.boundary_layer_damping_ratio, "cases": [dict(c) for c in self.cases]}


def job_theory(job: Job, *, modes: int = 4, resolution: int | None = None) -> JobTheory:
    """The linear theory of ``job``: ``modes`` natural frequencies, each case's linear force amplitude.

    ``resolution``: finite-element cells per side (default :data:`analysis.linear.DEFAULT_RESOLUTION`).
    A job the theory cannot treat (no case, a tank shape or fill it does not cover)
    raises :class:`sweepfiles.jobfile.JobError` with a one-line message.
    """
    from .linear import (DEFAULT_RESOLUTION, boundary_layer_damping, force_amplitude, natural_frequencies,
                         roll_force_amplitude, solve_modes)

    res = resolution or DEFAULT_RESOLUTION
    if not job.cases:
        raise JobError(f"{job.path}: the job has no case")
    first = job.cases[0].config
    try:
        freqs = natural_frequencies(first, modes, resolution=res)
        section = solve_modes(first, res)
        zeta = float(boundary_layer_damping(first, first.fluid.viscosity, end_walls=first.numerics.dimension == 3,
                                            resolution=res)[0])
    except JobError:
        raise
    except ValueError as exc:
        raise JobError(str(exc)) from None
    cases = []
    for c in job.cases:
        e = c.config.excitation
        harmonic = e.motion == "harmonic"
        try:
            fa = (force_amplitude(c.config, e.frequency, e.amplitude, resolution=res)
                  if harmonic and e.axis == "sway" else None)
            row = {"frequency": float(e.frequency), "amplitude": float(e.amplitude),
                   "linear_force_amplitude_n": _num(fa)}
            if harmonic and e.roll_amplitude:
                fr = e.roll_frequency or e.frequency
                centre = e.rotation_centre[-2:] if e.rotation_centre else None
                row.update({"roll_frequency": float(fr), "roll_amplitude": float(e.roll_amplitude), **{
                    f"linear_roll_force_amplitude_{frame}_n": _num(roll_force_amplitude(
                        c.config, fr, e.roll_amplitude, centre=centre, frame=frame, resolution=res))
                    for frame in ("inertial", "tank")}})
        except ValueError as exc:
            raise JobError(f"case {c.case_id}: {exc}") from None
        cases.append(row)
    return JobTheory(job, [float(f) for f in freqs], cases, section, res, zeta)
