"""Where the reference forced case's energy goes: the power the sway puts in, and each sink's share (2D, NumPy).

At l0 >= 0.0075 the reference case's peak rises by 8-10 % when dt alone is refined (docs/accuracy.md).  Near
resonance the response is set by what the flow loses, so this benchmark keeps the liquid's energy ledger
(tank frame) step by step, over t >= 2 s of 10-s runs (A = 15 mm, 1.2 Hz):

* input: the work of the sway's inertial body force, dt m sum(-a_tank . (u^n + u^{n+1}) / 2);
* collision: the kinetic energy the collision model takes, 1/2 m sum(|u* + dv|^2 - |u*|^2), split into
  fluid-fluid and fluid-wall pairs and into particles on the free surface (as detected in the step before)
  and inside;
* shifting: the potential energy the particle shift moves, m g sum(dz_shift);
* viscous: dt m sum(u . nu <lap u>); hard wall: the kinetic energy its clamp takes;
* the rest: the change of kinetic plus potential energy less all of the above, which is what the pressure
  projection and the time integration take (the pressure itself does no net work on an incompressible
  liquid in a tank at rest in its frame, so in the continuum this would be zero).

Every power is per metre of tank length [W/m], a mean over the window.  Each run also gives the peak
force (10-ms means, analysis.peaks), the raw noise and how many fluid particles the collision model touches
per second.

  python -m benchmarks.energy              # ~45 min on 2 cores
  python -m benchmarks.energy --keep       # only the rows not in the result file yet

Writes benchmarks/results/energy-budget.json and prints the table.  The ledger reads the step's pieces by
wrapping the simulation's stabiliser, shifter and hard wall and the backend's viscous term; it stops with an
error if a step went by without one of them (a step that changed shape), so it cannot report a zero it did
not measure.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from benchmarks.convergence import CYL, _cfg, run_tasks, source_commit
from benchmarks.noise import REFERENCE_AMPLITUDE, kept_rows, write_noise_result

# (l0 [m], dt [s], overrides).  The corrected gradient's repulsion eps = 0.2 (the default until 2026-12-18):
# the dt ladder at l0 = 0.01 and its ends at 0.005; the collision model's restitution (default 0.2) raised
# to 0.6 where the collision sink is large and where it is small; its distance (default 0.5 l0) raised to
# 0.6 l0, so that it acts at l0 = 0.01 with a small step too, and lowered to 0.45 and 0.4 l0 at l0 = 0.005
# (how the converged peak moves with it).  The uncorrected, repulsive min_pressure gradient at both ends of
# the l0 = 0.01 ladder.  The defaults (eps = 0.5) at both ends of the l0 = 0.01 and 0.005 ladders, and with
# the collision distance 0.6 l0 (whether the peak still carries the collision model).
EPS_OLD = {"gradient_repulsion": 0.2}
CASES = [(0.01, 1e-3, EPS_OLD), (0.01, 5e-4, EPS_OLD), (0.01, 2.5e-4, EPS_OLD), (0.01, 1.25e-4, EPS_OLD),
         (0.01, 5e-4, {**EPS_OLD, "restitution": 0.6}), (0.01, 2.5e-4, {**EPS_OLD, "restitution": 0.6}),
         (0.01, 5e-4, {**EPS_OLD, "collision_distance": 0.6}), (0.01, 1.25e-4, {**EPS_OLD, "collision_distance": 0.6}),
         (0.005, 5e-4, EPS_OLD), (0.005, 1.25e-4, EPS_OLD), (0.005, 5e-4, {**EPS_OLD, "restitution": 0.6}),
         (0.005, 5e-4, {**EPS_OLD, "collision_distance": 0.6}), (0.005, 5e-4, {**EPS_OLD, "collision_distance": 0.4}),
         (0.005, 5e-4, {**EPS_OLD, "collision_distance": 0.45}),
         (0.01, 5e-4, {"gradient_model": "min_pressure"}), (0.01, 1.25e-4, {"gradient_model": "min_pressure"}),
         (0.01, 5e-4, {}), (0.01, 1.25e-4, {}), (0.01, 5e-4, {"collision_distance": 0.6}),
         (0.005, 5e-4, {}), (0.005, 1.25e-4, {}), (0.005, 5e-4, {"collision_distance": 0.6})]
T_FROM = 2.0
PIECES = ("input", "collision_ff_surface", "collision_ff_inside", "collision_fb", "shifting", "viscous", "hard_wall")


class EnergyLedger:
    """Per-step energy pieces of a Simulation (NumPy backend), read through wrappers of its step's parts."""

    def __init__(self, sim):
        self.sim, self.rows, self.collided = sim, [], []
        be, m, nf = sim.backend, sim.mass, sim.nf
        self._cur = {}
        stab, shifter, hard_wall, viscous, step = sim.stabiliser, sim.shifter, sim._hard_wall, be.viscous_acceleration, sim.step

        def stabiliser(backend, nb, u, numerics, l0):
            dv, rest = stab(backend, nb, u, numerics, l0)
            e = np.zeros(nf) if dv is None else 0.5 * m * np.sum((u[:nf] + dv[:nf]) ** 2 - u[:nf] ** 2, axis=1)
            e_ff = e
            if dv is not None and numerics.stabiliser == "collision":
                # the fluid-fluid pairs alone: the same model with the wall pairs left out
                dv_ff = backend.collision(_FluidPairsOnly(nb), u, numerics.collision_distance * l0, numerics.restitution)[0]
                e_ff = 0.5 * m * np.sum((u[:nf] + dv_ff[:nf]) ** 2 - u[:nf] ** 2, axis=1)
            surface = sim.last["surface_fluid"] if sim.last else np.zeros(nf, bool)
            self._cur.update(collision_ff_surface=float(e_ff[surface].sum()), collision_ff_inside=float(e_ff[~surface].sum()),
                             collision_fb=float(e.sum() - e_ff.sum()),
                             touched=0 if dv is None else int(np.count_nonzero(np.any(dv[:nf] != 0, axis=1))))
            return dv, rest

        def shift(*args):
            s = shifter(*args)
            self._cur["shifting"] = 0.0 if s is None else m * sim.g * float(np.sum(s[:nf, -1]))
            return s

        def wall(pos, vel):
            v0 = vel[:nf].copy()
            pos, vel, penetration = hard_wall(pos, vel)
            self._cur["hard_wall"] = 0.5 * m * float(np.sum(vel[:nf] ** 2 - v0 ** 2))
            return pos, vel, penetration

        def visc(nb, vel, nu, *filter_args):
            acc, on_wall = viscous(nb, vel, nu, *filter_args)
            self._cur["viscous_rate"] = m * float(np.sum(vel[:nf] * acc[:nf]))
            return acc, on_wall

        def ledger_step():
            t, u0 = sim.t, sim.vel[:nf].copy()
            self._cur.clear()
            out = step()
            missing = {"collision_ff_surface", "shifting", "hard_wall", *(("viscous_rate",) if sim.nu > 0 or sim.nu_filter > 0 else ())} - self._cur.keys()
            if missing:
                raise RuntimeError(f"energy ledger: the step at t = {t:.4f} s did not pass {sorted(missing)}")
            if not sim.settled:      # the settling phase before t = 0 (its clock starts at 0 too): not in the ledger
                return out
            dt, u1 = float(out["dt"]), sim.vel[:nf]
            sway = sim.body_acceleration(t) - np.array([0.0] * (sim.dim - 1) + [-sim.g])   # -a_tank
            energy = 0.5 * m * float(np.sum(u1 ** 2)) + m * sim.g * float(np.sum(sim.pos[:nf, -1]))
            c = self._cur
            self.rows.append((sim.t, dt * m * float(np.sum(0.5 * (u0 + u1) @ sway)), c["collision_ff_surface"],
                              c["collision_ff_inside"], c["collision_fb"], c["shifting"], dt * c.get("viscous_rate", 0.0),
                              c["hard_wall"], energy))
            self.collided.append(c["touched"])
            return out

        sim.stabiliser, sim.shifter, sim._hard_wall, be.viscous_acceleration, sim.step = stabiliser, shift, wall, visc, ledger_step

    def powers(self, t_from: float) -> dict:
        """Mean power of each piece over t >= t_from [W/m], the energy change's, and the rest."""
        r = np.array(self.rows)
        late = r[:, 0] >= t_from
        first = int(np.argmax(late))
        if first == 0 or not late.any():
            raise ValueError("energy ledger: the run has no step before and after t_from")
        span = r[-1, 0] - r[first - 1, 0]
        out = {k: float(r[late, 1 + i].sum() / span) for i, k in enumerate(PIECES)}
        out["energy_change"] = float((r[-1, -1] - r[first - 1, -1]) / span)
        out["rest"] = out["energy_change"] - sum(out[k] for k in PIECES)
        out["collided_per_s"] = float(np.sum(np.array(self.collided)[late]) / span)
        return out


class _FluidPairsOnly:
    """A neighbour set with the fluid-fluid pairs of ``nb`` and no fluid-wall pair (for the split)."""

    class _NoPairs:
        r = np.zeros(0)
        i = np.zeros(0, dtype=np.int64)

    def __init__(self, nb):
        self.ff, self.fb = nb.ff, self._NoPairs()


def budget(spacing, dt, overrides=(), seed=12345, t_end=10.0, frequency=1.2):
    from analysis.peaks import lowpass, peak_force
    from solver import InstabilityError, Simulation, make_backend, run
    cfg = _cfg(CYL, {"spacing": spacing, "dt": dt, "adaptive_dt": True, "t_end": t_end, "seed": seed, **dict(overrides)},
               {"amplitude": REFERENCE_AMPLITUDE, "frequency": frequency}, False, interval=0.01)
    sim = Simulation(cfg, make_backend("numpy", quiet=True))
    ledger = EnergyLedger(sim)
    t0, err = time.perf_counter(), None
    try:
        series = run(sim)
    except InstabilityError as exc:
        series, err = exc.series, str(exc)
    a = series.arrays()
    t, fy = a["time"], a["force"][:, 1]
    late = t >= T_FROM
    row = {"kind": "energy", "spacing_m": spacing, "dt_s": dt, "seed": seed, "overrides": dict(overrides), "t_from": T_FROM,
           "error": err, "wall_s": time.perf_counter() - t0, "min_sampled_dt_s": float(np.min(a["dt"])),
           "peak_n": peak_force(t, fy, frequency),
           "noise_n": float(np.sqrt(np.mean((fy - lowpass(t, fy, 4 * frequency))[late] ** 2))),
           "power_w_per_m": ledger.powers(T_FROM)}
    return row


def one(task):
    try:
        return budget(**task)
    except Exception as exc:   # noqa: BLE001 -- a failed run is a result too
        return {"kind": "energy", **task, "error": f"{type(exc).__name__}: {exc}"}


def summarise(rows) -> str:
    head = ("| l0 [m] | dt [s] | options | peak [N] | noise [N] | input [W/m] | collision, surface / inside / walls [W/m] "
            "| collision share of the input | shifting [W/m] | viscous [W/m] | the rest [W/m] | particles in collisions [1/s] |\n"
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    lines = [head]
    for r in rows:
        opts = ", ".join(f"{k} = {v}" for k, v in r.get("overrides", {}).items()) or "defaults"
        if "power_w_per_m" not in r:
            lines.append(f"| {r['spacing']} | {r['dt']} | {opts} | {r['error']} |" + " - |" * 8)
            continue
        p = r["power_w_per_m"]
        coll = p["collision_ff_surface"] + p["collision_ff_inside"] + p["collision_fb"]
        stop = f" (stopped: {r['error'].split(':')[0]})" if r["error"] else ""
        lines.append(f"| {r['spacing_m']} | {r['dt_s']:g} | {opts}{stop} | {r['peak_n']:.1f} | {r['noise_n']:.1f} | {p['input']:.2f} "
                     f"| {-p['collision_ff_surface']:.2f} / {-p['collision_ff_inside']:.2f} / {-p['collision_fb']:.2f} "
                     f"| {-coll / p['input']:.0%} | {-p['shifting']:.2f} | {-p['viscous']:.3f} | {-p['rest']:.2f} "
                     f"| {p['collided_per_s']:.0f} |")
    return "\n".join(lines) + "\n\n(sinks as positive numbers: what each takes from the liquid per second)"


def main(argv=None) -> int:
    from benchmarks.convergence import ROOT
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--keep", action="store_true", help="keep the rows of energy-budget.json already there (same l0, dt, "
                    "options) and run only the others")
    args = ap.parse_args(argv)
    commit = source_commit()
    key = lambda r: (r.get("spacing_m", r.get("spacing")), r.get("dt_s", r.get("dt")), tuple(sorted(dict(r.get("overrides", {})).items())))  # noqa: E731
    kept = kept_rows(ROOT / "benchmarks" / "results" / "energy-budget.json", args.keep)
    done = {key(r) for r in kept}
    todo = sorted((c for c in CASES if (c[0], c[1], tuple(sorted(c[2].items()))) not in done), key=lambda c: (c[0], c[1]))
    rows = kept + [{**r, "commit": commit} for r in run_tasks(
        [{"spacing": sp, "dt": dt, "overrides": o} for sp, dt, o in todo], args.jobs, one)]
    rows.sort(key=lambda r: (-key(r)[0], bool(key(r)[2]), -key(r)[1]))
    return write_noise_result("energy-budget", "energy", commit, rows, summarise(rows))


if __name__ == "__main__":
    raise SystemExit(main())
