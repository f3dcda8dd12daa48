"""``sweepmps theory`` and ``sweepmps analyze``: argument setup and entry points.

The sweep CLI (sweepmps.cli) adds these as sub-commands::

    p = sub.add_parser("theory"); add_theory_arguments(p); p.set_defaults(func=theory_main)
    p = sub.add_parser("analyze"); add_analyze_arguments(p); p.set_defaults(func=analyze_main)

Both return an exit status: 0 on success, 2 on a user mistake (one line on stderr).
Run standalone with ``python -m analysis.cli theory JOB.toml`` / ``analyze DIR``.

Job files are read with :mod:`sweepfiles.jobfile` (the layer below both the sweep
and the analysis), so that the analysis never imports the sweep framework.  The
theory itself is :func:`analysis.theory.job_theory`, which ``sweepmps.theory()``
returns as a dict (what ``--json`` prints).
``analyze`` draws its figures headless: it selects matplotlib's Agg backend
before :mod:`analysis.figures` is imported (importing that module sets none).
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["add_theory_arguments", "theory_main", "add_analyze_arguments", "analyze_main", "main"]


def add_theory_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser.add_argument("job", help="job file (TOML)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a job-file key (repeatable), e.g. --set tank.fill=0.3")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--modes", type=int, default=4, help="number of natural frequencies to print (default 4)")
    parser.add_argument("--resolution", type=int, default=None, help="finite-element cells per side (default 24)")
    return parser


def add_analyze_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser.add_argument("dir", help="the sweep's output folder (holding sweep.nc)")
    parser.add_argument("--skip-periods", type=int, default=3, help="start-up periods not counted (default 3)")
    parser.add_argument("--cutoff-factor", type=float, default=4.0,
                        help="low-pass cutoff in multiples of the sway frequency (default 4)")
    return parser


def _err(msg: str) -> int:
    print(f"sweepmps: error: {msg}", file=sys.stderr)
    return 2


def theory_main(args) -> int:
    """Natural frequencies of the job's tank and the linear force amplitude of each case."""
    from solver.config import ConfigError
    from solver.scenes import SCENES

    from sweepfiles.jobfile import as_job

    from .theory import job_theory

    try:
        job = as_job(args.job, list(args.overrides or []))
        theory = job_theory(job, modes=args.modes, resolution=args.resolution)
    except (ConfigError, ValueError) as exc:
        return _err(str(exc))
    if args.json:
        print(json.dumps(theory.to_dict()))
        return 0
    first, modes, freqs, cases = job.cases[0].config, theory.section_modes, theory.natural_frequencies_hz, theory.cases
    t = first.tank
    print(f"tank: {t.shape}, fill {t.fill}, {SCENES[t.shape].dimensions_text(first.to_dict()['tank'])}")
    print("natural frequencies (linear potential flow, transverse modes):")
    anti = modes.antisymmetric[:len(freqs)]
    for k, (f, a) in enumerate(zip(freqs, anti), 1):
        print(f"  mode {k}: {f:8.4f} Hz  ({'antisymmetric, excited by sway' if a else 'symmetric, not excited'})")
    print(f"liquid mass {modes.exact_liquid_mass:.2f} kg; frozen (high-frequency) mass {modes.frozen_mass:.2f} kg; "
          f"first mode's effective mass {modes.effective_mass[modes.antisymmetric][0]:.2f} kg")
    walls = "the wetted wall and the end walls" if first.numerics.dimension == 3 else "the wetted wall (2D section)"
    print(f"first sway mode's damping ratio from the laminar boundary layers on {walls}, viscosity "
          f"{first.fluid.viscosity:g} m^2/s: {100 * theory.boundary_layer_damping_ratio:.3f} %")
    rolls = any("roll_amplitude" in row for row in cases)

    def amp(v, covered=True):
        return f"{v:15.2f}" if v is not None else ("inf (resonance)" if covered else "n/a")

    head = f"{'case':<28} {'f [Hz]':>8} {'A [m]':>8} {'sway |F| [N]':>15}"
    if rolls:
        head += f" {'roll f [Hz]':>11} {'roll [rad]':>10} {'roll |F| in. [N]':>16} {'roll |F| tank [N]':>17}"
    print(head)
    for c, row in zip(job.cases, cases):
        e = c.config.excitation
        sway = e.motion == "harmonic" and e.axis == "sway"
        line = (f"{c.case_id:<28} {row['frequency']:8.4g} {row['amplitude']:8.4g} "
                f"{amp(row['linear_force_amplitude_n'], sway):>15}")
        if "roll_amplitude" in row:
            line += (f" {row['roll_frequency']:11.4g} {row['roll_amplitude']:10.4g} "
                     f"{amp(row['linear_roll_force_amplitude_inertial_n']):>16} "
                     f"{amp(row['linear_roll_force_amplitude_tank_n']):>17}")
        print(line)
    if rolls:
        print("roll: lateral force of the liquid on the tank, in the inertial frame (force_inertial) and the tank's "
              "(force); sway and roll superpose with their phases")
    if any(c.config.excitation.motion != "harmonic" or c.config.excitation.axis != "sway" for c in job.cases):
        print("n/a: linear theory here covers sway and roll only (not surge, heave, pitch, yaw or a motion file)")
    if len({(c.config.tank, c.config.fluid) for c in job.cases}) > 1:
        print("note: the cases' tanks differ; the natural frequencies above are the first case's")
    return 0


def analyze_main(args) -> int:
    """Figures and DIR/analysis/report.md of a finished (or partial) sweep."""
    import matplotlib

    matplotlib.use("Agg")       # a command line writes files: no window, whatever the environment says
    from .report import AnalysisError, build_report

    try:
        path = build_report(args.dir, skip_periods=args.skip_periods, cutoff_factor=args.cutoff_factor)
    except AnalysisError as exc:
        return _err(str(exc))
    print(f"wrote {path} and its figures")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.cli")
    sub = parser.add_subparsers(dest="command", required=True)
    p = add_theory_arguments(sub.add_parser("theory", help="linear sloshing theory of a job's tank"))
    p.set_defaults(func=theory_main)
    p = add_analyze_arguments(sub.add_parser("analyze", help="figures and report of a sweep"))
    p.set_defaults(func=analyze_main)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
