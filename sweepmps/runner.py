"""Running a job: cost estimates, the output folder, the MPI queue, checkpoints, failures and progress.

Output folder layout::

    DIR/job.json                   the job (fingerprint, cases, resolved configs)
    DIR/cases/<case_id>.nc         one file per finished (or failed) case
    DIR/checkpoints/<case_id>.h5   latest checkpoint of a running case (removed when it ends)
    DIR/snapshots/<case_id>.h5     particle snapshots (output.snapshot_interval > 0)
    DIR/sweep.nc                   everything gathered (rank 0, at the end; or ``sweepmps gather DIR``)

Test hooks (environment variables, for the test-suite only):

* ``SWEEPMPS_FAIL_CASE=SUBSTR[,SUBSTR...]``: a case whose id contains one of the
  substrings raises ``RuntimeError`` at its third sample (``*`` matches all);
  ``SWEEPMPS_FAIL_AT=N`` moves that to the N-th sample (a case failing after a
  checkpoint keeps it, so the next run resumes from it).
* ``SWEEPMPS_SAMPLE_DELAY=SECONDS``: sleep this long at every sample (slows cases
  down so that a run can be killed mid-way).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from .jobfile import Job, JobError, canonical_json, case_to_dict
from .mpi import pick_device, world


class UserError(JobError):
    """A mistake the user has to fix before anything runs (exit status 2)."""


# ------------------------------------------------------------------------------------------ costs
def estimate_costs(job: Job) -> dict:
    """case_id -> {n_fluid, n_wall, n_dummy, n_particles, steps, cost}; cost ~ particles x steps.

    Particle sets come from :func:`solver.geometry.build_particles` (cached per geometry).
    """
    from solver.geometry import build_particles, make_scene

    cache, out = {}, {}
    for c in job.cases:
        cfg = c.config
        dim = cfg.numerics.dimension
        for pt in cfg.output.probes:
            if not isinstance(pt, tuple) or len(pt) != dim:
                raise UserError(f"{job.path}: output.probes: expected points of {dim} coordinates "
                                f"([[y, z], ...] in 2D, [[x, y, z], ...] in 3D), got {list(cfg.output.probes)!r}")
        d = cfg.to_dict()
        key = json.dumps([d["tank"], d["numerics"], d["excitation"]["initial_tilt"]], sort_keys=True)
        if key not in cache:
            ps = build_particles(cfg, make_scene(cfg))
            cache[key] = (int(ps.n_fluid), int(ps.n_wall), int(ps.n_dummy))
        nf, nw, nd = cache[key]
        if nf == 0:
            raise UserError(f"{job.path}: case {c.case_id}: the scene holds no fluid particle "
                            f"(check tank.fill and numerics.spacing)")
        steps = int(math.ceil(cfg.numerics.t_end / cfg.numerics.dt - 1e-9))
        n = nf + nw + nd
        out[c.case_id] = {"n_fluid": nf, "n_wall": nw, "n_dummy": nd, "n_particles": n, "steps": steps,
                          "cost": float(n) * steps}
    return out


# ---------------------------------------------------------------------------------- output folder
def job_metadata(job: Job) -> dict:
    return {"fingerprint": job.fingerprint, "job_path": str(job.path), "job_text": job.text,
            "overrides": list(job.overrides), "sweep_keys": job.sweep_keys, "dims": job.dims,
            "sweep_values": {k: job.sweep_values[k] for k in job.sweep_keys},
            "base_config": job.base_config, "cases": [case_to_dict(c) for c in job.cases]}


def check_output(out: Path, job: Job) -> None:
    """Refuse an output folder that cannot be written or holds another job's results (writes nothing)."""
    p = out
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    if p.exists() and not p.is_dir():
        raise UserError(f"--out {out}: cannot create the output folder: {p} is not a folder")
    if p.exists() and not os.access(p, os.W_OK | os.X_OK):
        raise UserError(f"--out {out}: the folder {p} is not writable")
    meta = out / "job.json"
    if out.is_dir() and meta.exists():
        try:
            old = json.loads(meta.read_text())
            fp = old.get("fingerprint")
        except (OSError, ValueError):
            fp = None
        if fp != job.fingerprint:
            raise UserError(f"--out {out}: holds the results of a different job ({old.get('job_path', '?') if fp else 'unreadable job.json'}, "
                            f"fingerprint {fp}; this job: {job.fingerprint}); choose another --out folder or remove it")
    elif out.is_dir() and (out / "cases").is_dir() and any((out / "cases").iterdir()):
        raise UserError(f"--out {out}: holds case files but no job.json; choose another --out folder")


def prepare_output(out: Path, job: Job) -> None:
    """Create the folders and write job.json (atomically); any OSError becomes a :class:`UserError`."""
    try:
        for sub in ("cases", "checkpoints"):
            (out / sub).mkdir(parents=True, exist_ok=True)
        probe = out / f".write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        tmp = out / f".job.json.tmp{os.getpid()}"
        tmp.write_text(json.dumps(job_metadata(job), indent=1, default=str))
        os.replace(tmp, out / "job.json")
    except OSError as exc:
        raise UserError(f"--out {out}: cannot write the output folder ({exc.strerror or exc})") from None


def pending_cases(out: Path, job: Job, costs: dict, force: bool) -> tuple[list, list]:
    """(to run, already done): cases without an 'ok' case file (all with ``force``), largest cost first."""
    from .dataset import case_status

    todo, done = [], []
    for c in job.cases:
        st = None if force else case_status(out / "cases" / f"{c.case_id}.nc")
        (done if st == "ok" else todo).append(c)
    todo.sort(key=lambda c: (-costs[c.case_id]["cost"], c.case_id))
    return todo, done


# ---------------------------------------------------------------------------------------- progress
def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else (f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s")


class Reporter:
    """One line per case started/finished on stderr; a progress bar on rank 0 when stderr is a TTY."""

    def __init__(self, comm, device: str, todo: list, costs: dict, stream=None):
        self.comm, self.device = comm, device
        self.stream = stream or sys.stderr
        self.tty = comm.rank == 0 and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.n = len(todo)
        self.cum = np.cumsum([costs[c.case_id]["cost"] for c in todo]) if todo else np.zeros(0)
        self.total = float(self.cum[-1]) if self.n else 0.0
        self.t0 = time.perf_counter()
        self.my_cost = 0.0
        self.bar_shown = False

    def _line(self, text):
        if self.bar_shown:
            self.stream.write("\r\033[K")
            self.bar_shown = False
        self.stream.write(f"[rank {self.comm.rank} {self.device}] {text}\n")
        self.stream.flush()

    def started(self, i, case, resumed_at=None):
        extra = f", resuming at t = {resumed_at:.3f} s" if resumed_at is not None else ""
        self._line(f"start {case.case_id} ({i + 1}/{self.n}){extra}")

    def finished(self, i, case, status, wall, cost):
        self.my_cost += cost
        elapsed = time.perf_counter() - self.t0
        rate = elapsed / self.my_cost if self.my_cost > 0 else math.nan
        left = (self.total - float(self.cum[i])) * rate / max(self.comm.size, 1)
        self._line(f"{'done' if status == 'ok' else status.split(':')[0]} {case.case_id} in {wall:.2f} s"
                   f"{'' if status == 'ok' else ' (' + status + ')'}; about {_fmt_s(left)} left")

    def progress(self, case, t, t_end):
        if not self.tty:
            return
        now = time.perf_counter()
        if now - getattr(self, "_last_bar", 0.0) < 0.2 and t < t_end:
            return
        self._last_bar = now
        frac = min(max(t / t_end, 0.0), 1.0) if t_end > 0 else 1.0
        width = 30
        fill = int(frac * width)
        self.stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {100 * frac:5.1f}% {case.case_id} "
                          f"t = {t:.3f}/{t_end:g} s")
        self.stream.flush()
        self.bar_shown = True


# ---------------------------------------------------------------------------------- checkpoints
def write_checkpoint(path: Path, sim, series, case, wall: float) -> None:
    import h5py

    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with h5py.File(tmp, "w") as h:
        h.attrs["case_id"] = case.case_id
        h.attrs["config"] = canonical_json(case.config)
        h.attrs["wall_time"] = float(wall)
        g = h.create_group("state")
        for k, v in sim.state().items():
            if np.ndim(v) == 0:
                g.attrs[k] = v
            else:
                g.create_dataset(k, data=np.asarray(v))
        s = h.create_group("series")
        for k, v in series.columns.items():
            s.create_dataset(k, data=np.asarray(v))
    os.replace(tmp, path)


def read_checkpoint(path: Path, case):
    """(state, series columns, wall time so far), or None if the file is unusable or of another config."""
    import h5py

    try:
        with h5py.File(path, "r") as h:
            if h.attrs.get("config") != canonical_json(case.config):
                return None
            g = h["state"]
            state = {k: g[k][()] for k in g}
            state.update({k: g.attrs[k] for k in g.attrs})
            columns = {k: list(h["series"][k][()]) for k in h["series"]}
            wall = float(h.attrs.get("wall_time", 0.0))
        return state, columns, wall
    except Exception:
        return None


def write_snapshot(path: Path, sim, index: int) -> None:
    import h5py

    s = sim.snapshot()
    nf, nw = len(s["position"]), len(s["wall_position"])
    with h5py.File(path, "a") as h:
        name = f"{index:06d}"
        if name in h:
            del h[name]
        g = h.create_group(name)
        g.attrs["time"] = float(s["time"])
        g.create_dataset("position", data=np.concatenate([s["position"], s["wall_position"]]))
        g.create_dataset("velocity", data=np.concatenate([s["velocity"], np.zeros((nw, s["velocity"].shape[1]))]))
        g.create_dataset("pressure", data=np.concatenate([s["pressure"], s["wall_pressure"]]))
        g.create_dataset("type", data=np.concatenate([np.zeros(nf, np.int8), np.ones(nw, np.int8)]))
        h.attrs["types"] = "0: fluid, 1: wall"


# ---------------------------------------------------------------------------------------- one case
def _fail_hook(case_id: str) -> bool:
    spec = os.environ.get("SWEEPMPS_FAIL_CASE", "")
    return any(s == "*" or (s and s in case_id) for s in spec.split(","))


def run_case(case, out: Path, backend_name: str, device, costs: dict, reporter: Reporter, index: int,
             force: bool = False) -> str:
    """Run (or resume) one case and write its case file; returns its status ('ok' or 'failed: ...')."""
    from solver import EverySample, InstabilityError, Run, SampleInterval, Series, Simulation, TimeInterval, make_backend

    from .dataset import case_dataset, write_netcdf
    from .peaks import PeriodicStop, peak_force

    cid, cfg = case.case_id, case.config
    ckpt = out / "checkpoints" / f"{cid}.h5"
    snap = out / "snapshots" / f"{cid}.h5"
    series = Series()
    wall_before, resumed_at = 0.0, None
    backend_label, device_label = backend_name, "cpu"
    t0 = time.perf_counter()
    status, sim = "ok", None
    delay = float(os.environ.get("SWEEPMPS_SAMPLE_DELAY", "0") or 0)
    fail = _fail_hook(cid)
    fail_at = int(os.environ.get("SWEEPMPS_FAIL_AT", "3") or 3)
    try:
        backend = make_backend(backend_name, device=device, quiet=True)
        backend_label, device_label = backend.name, str(getattr(backend, "device_name", "cpu"))
        sim = Simulation(cfg, backend)
        got = None
        if ckpt.exists():
            got = None if force else read_checkpoint(ckpt, case)
            if got is None:
                ckpt.unlink()
        if got is not None:
            state, columns, wall_before = got
            sim.load_state(state)
            series = Series(columns=columns)
            resumed_at = sim.t
        elif snap.exists():
            snap.unlink()
        reporter.started(index, case, resumed_at)

        def on_sample(sim_, s):
            if delay > 0:
                time.sleep(delay)
            if fail and len(s) >= fail_at:
                raise RuntimeError("injected failure (test hook SWEEPMPS_FAIL_CASE)")

        def on_checkpoint(sim_, s):
            write_checkpoint(ckpt, sim_, s, case, wall_before + time.perf_counter() - t0)

        def on_snapshot(sim_, s):
            snap.parent.mkdir(exist_ok=True)
            write_snapshot(snap, sim_, int(round(sim_.t / cfg.output.snapshot_interval)))

        n = cfg.numerics
        stop = PeriodicStop(cfg.excitation.frequency, n.periodic_periods, n.periodic_tolerance) \
            if n.stop_when_periodic else None
        run = Run(sim, series)
        run.add(on_sample, EverySample()).add(lambda sim_, s: reporter.progress(case, sim_.t, n.t_end), EverySample())
        if cfg.output.checkpoint_interval > 0:
            run.add(on_checkpoint, SampleInterval(max(1, round(cfg.output.checkpoint_interval / cfg.output.interval))))
        if cfg.output.snapshot_interval > 0:
            run.add(on_snapshot, TimeInterval(cfg.output.snapshot_interval))
        if stop is not None:
            run.stop_when(stop)
        run.advance()
    except InstabilityError as exc:
        status = f"failed: {exc}"
        if exc.series is not None:
            series = exc.series
    except Exception as exc:  # any other failure of this case: recorded, the sweep goes on
        msg = str(exc).splitlines()[0] if str(exc) else ""
        status = f"failed: {type(exc).__name__}: {msg}"
    wall = wall_before + time.perf_counter() - t0
    arrays = series.arrays()
    pk = np.nan
    if len(series) > 4:
        pk = peak_force(arrays["time"], np.asarray(arrays["force"])[:, 1], cfg.excitation.frequency)
    info = costs.get(cid, {})
    ds = case_dataset(case, arrays, status=status, backend=backend_label, device=device_label, wall_time=wall,
                      counts=info, probes=None if sim is None else sim.probes,
                      gauges=None if sim is None else sim.gauges, peak_force=pk)
    write_netcdf(ds, out / "cases" / f"{cid}.nc")
    if ckpt.exists() and (status == "ok" or status.startswith("failed: unstable")):
        ckpt.unlink()
    reporter.finished(index, case, status, wall, info.get("cost", 0.0))
    return status


# ----------------------------------------------------------------------------------------- the job
def _root_call(comm, fn):
    """Run ``fn`` on rank 0 and broadcast (result, error message) to every rank."""
    res, err = None, None
    if comm.rank == 0:
        try:
            res = fn()
        except JobError as exc:
            err = str(exc)
        except Exception as exc:  # an unexpected error on rank 0 must not leave the other ranks waiting
            err = f"{type(exc).__name__}: {exc}"
    return comm.bcast((res, err), root=0)


def dry_run_lines(job: Job, costs: dict) -> list[str]:
    lines = [f"{job.path}: {len(job.cases)} case(s); swept: {', '.join(job.sweep_keys) or 'nothing'}"]
    width = max((len(c.case_id) for c in job.cases), default=7)
    lines.append(f"{'case_id':<{width}}  {'particles':>10}  {'fluid':>9}  {'steps':>8}  {'cost':>10}  values")
    total = 0.0
    for c in job.cases:
        k = costs[c.case_id]
        total += k["cost"]
        vals = " ".join(f"{key}={v}" for key, v in c.values.items())
        lines.append(f"{c.case_id:<{width}}  {k['n_particles']:>10}  {k['n_fluid']:>9}  {k['steps']:>8}  "
                     f"{k['cost']:>10.3g}  {vals}")
    lines.append(f"total cost {total:.3g} particle-steps")
    return lines


def run_job(job: Job, out, *, backend: str = "auto", force: bool = False, dry_run: bool = False,
            comm=None, stream=None) -> int:
    """Run every pending case of ``job`` into ``out`` on all ranks; returns the exit status (0, 1 or 2)."""
    comm = comm or world()
    stream = stream or sys.stderr
    out = Path(out)

    def err(msg):
        if comm.rank == 0:
            print(f"sweepmps: error: {msg}", file=stream)
        return 2

    costs, e = _root_call(comm, lambda: estimate_costs(job))
    if e:
        return err(e)
    if dry_run:
        if comm.rank == 0:
            for line in dry_run_lines(job, costs):
                print(line)
        return 0
    # every rank's backend must be usable before anything is written
    name, device, problem = "numpy", None, None
    try:
        name, device = pick_device(backend, comm.local_rank)
        from solver import make_backend
        from solver.backend import cupy_self_check

        if backend == "auto" and name == "cupy":
            passed, why = cupy_self_check(device)
            if not passed:   # never run a sweep on a GPU backend that disagrees with the NumPy reference
                print(f"sweepmps: rank {comm.rank}: the CuPy backend failed its self-check against NumPy ({why}); "
                      "running on NumPy (tests/test_gpu_backend.py says more)", file=stream)
                name, device = "numpy", None
        make_backend(name, device=device, quiet=True)
    except (RuntimeError, ValueError, ImportError) as exc:
        problem = f"--backend {backend}: {exc}" if not str(exc).startswith("--backend") else str(exc)
    problems = [p for p in comm.allgather(problem) if p]
    if problems:
        return err(problems[0])

    def setup():
        check_output(out, job)
        prepare_output(out, job)
        todo, done = pending_cases(out, job, costs, force)
        return [c.case_id for c in todo], [c.case_id for c in done]

    got, e = _root_call(comm, setup)
    if e:
        return err(e)
    todo_ids, done_ids = got
    if backend == "auto":
        gpus = comm.allgather(name == "cupy")
        if comm.rank == 0 and not all(gpus):
            print(f"sweepmps: {gpus.count(False)} of {len(gpus)} rank(s) found no usable GPU and run on NumPy",
                  file=stream)
    by_id = {c.case_id: c for c in job.cases}
    todo = [by_id[i] for i in todo_ids]
    label = "cpu" if device is None else f"gpu{device}"
    reporter = Reporter(comm, label, todo, costs, stream)
    if comm.rank == 0 and done_ids:
        print(f"sweepmps: {len(done_ids)} case(s) already done in {out}, {len(todo)} to run", file=stream)
    failed = 0
    with comm.counter() as counter:
        while True:
            i = counter.next()
            if i >= len(todo):
                break
            status = run_case(todo[i], out, name, device, costs, reporter, i, force=force)
            failed += status != "ok"
    comm.barrier()
    n_failed = sum(comm.allgather(failed))
    code = 1 if n_failed else 0
    if comm.rank == 0:
        from .dataset import gather

        try:
            path = gather(out)
            print(f"sweepmps: wrote {path} ({len(job.cases) - n_failed - 0}/{len(job.cases)} case(s) ok"
                  f"{'' if not n_failed else f', {n_failed} failed'})", file=stream)
        except Exception as exc:
            print(f"sweepmps: error: gathering {out / 'sweep.nc'} failed: {exc}", file=stream)
            code = 1
    return comm.bcast(code, root=0)
