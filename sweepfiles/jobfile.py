"""Job files: a TOML file of the solver's tables whose values may be lists (sweeps).

* Any key may hold a list: the job is the Cartesian product of all such lists,
  in file order (``--set`` keys not in the file come last).  Keys whose
  field metadata says ``sweepable=False`` (``output.probes``,
  ``output.gauges``) take a list as their value, never as a sweep.
* ``--set KEY=VALUE`` overrides (or adds) any key; VALUE is a TOML value
  (``numerics.spacing=0.02``, ``excitation.frequency=[1.2, 1.3]``); a VALUE
  that is not valid TOML is taken as a bare string (``tank.shape=box``).
* Every case is validated by :func:`solver.config.config_from_dict` before
  anything runs; errors are :class:`JobError` with one line naming the file
  and the key.
* Case ids are deterministic: a readable part (``frequency=1.2``) and the
  first 12 hex digits of the SHA-1 of the canonical JSON of the resolved
  configuration.

This module is part of :mod:`sweepfiles`, below both the sweep framework and
:mod:`analysis`, because both read job files (``sweepmps run`` and
``sweepmps theory``); ``sweepmps.jobfile`` is the same module under its old name.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from solver.config import CaseConfig, ConfigError, TABLE_CLASSES, config_from_dict, field_info


class JobError(ValueError):
    """A user mistake in a job file, an override or the output folder (one line, exit status 2)."""


@dataclass(frozen=True)
class Case:
    case_id: str
    config: CaseConfig
    values: dict                       # swept key -> value of this case (file order)
    index: tuple = ()                  # position in the sweep grid (one index per swept key)


@dataclass
class Job:
    path: str
    text: str
    raw: dict                          # the TOML dict with overrides applied
    sweep_keys: list                   # dotted keys whose value is a sweep list, in order
    sweep_values: dict                 # key -> list of values
    cases: list = field(default_factory=list)
    overrides: tuple = ()

    @property
    def dims(self) -> list:
        """netCDF dimension name of each swept key: its last part, or the whole key if that clashes."""
        return dim_names(self.sweep_keys)

    @property
    def base_config(self) -> dict:
        """The raw job with each sweep list replaced by its first value (JSON-ready)."""
        base = json.loads(json.dumps(self.raw))
        for key in self.sweep_keys:
            t, n = key.split(".", 1)
            base[t][n] = self.sweep_values[key][0]
        return base

    @property
    def fingerprint(self) -> str:
        """Identity of the job: the hash of its sorted case ids (each id hashes a whole resolved config)."""
        ids = sorted(c.case_id for c in self.cases)
        return hashlib.sha1(json.dumps(ids).encode()).hexdigest()[:16]


def dim_names(keys) -> list:
    last = [k.split(".")[-1] for k in keys]
    return [n if last.count(n) == 1 else k.replace(".", "_") for n, k in zip(last, keys)]


def canonical_json(cfg: CaseConfig) -> str:
    return json.dumps(cfg.to_dict(), sort_keys=True, separators=(",", ":"))


def config_hash(cfg: CaseConfig) -> str:
    return hashlib.sha1(canonical_json(cfg).encode()).hexdigest()[:12]


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        r = repr(v)
        return r if len(r) <= 10 else f"{v:.6g}"
    return str(v)


def make_case_id(cfg: CaseConfig, values: dict) -> str:
    dims = dim_names(list(values))
    readable = "_".join(f"{d}={_fmt(v)}" for d, v in zip(dims, values.values()))
    readable = re.sub(r"[^A-Za-z0-9._=+\-]", "-", readable)[:80]
    return f"{readable}_{config_hash(cfg)}" if readable else f"case_{config_hash(cfg)}"


def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` -> (key, value); VALUE as TOML, else a bare string."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise JobError(f"--set {text!r}: expected KEY=VALUE, e.g. numerics.spacing=0.02")
    if key.count(".") != 1:
        raise JobError(f"--set {key}: expected a dotted key TABLE.NAME, e.g. numerics.spacing")
    try:
        field_info(key)
    except ConfigError as exc:
        raise JobError(f"--set {exc}") from None
    value = value.strip()
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        if value.startswith(("[", "{", '"', "'")):
            raise JobError(f"--set {key}: cannot parse {value!r} as a TOML value") from None
        parsed = value
    return key, parsed


def _is_sweepable(key: str) -> bool:
    return field_info(key).metadata.get("sweepable", True)


def load_job(path, overrides=()) -> Job:
    """Read, expand and validate a job file; raises :class:`JobError` (one line) on any mistake."""
    p = Path(path)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise JobError(f"{path}: no such job file") from None
    except IsADirectoryError:
        raise JobError(f"{path}: is a folder, not a job file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise JobError(f"{path}: cannot read the job file ({exc})") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise JobError(f"{path}: not a valid TOML file ({exc})") from None
    return expand_job(raw, overrides, path=str(path), text=text)


def expand_job(raw: dict, overrides=(), *, path: str = "<job>", text: str = "") -> Job:
    """Expand a job dict (as read from TOML) into validated cases."""
    raw = json.loads(json.dumps(raw, default=str))    # deep copy (TOML dates become strings)
    keys = []                                          # (key, value) in file order
    for table, values in raw.items():
        if table not in TABLE_CLASSES:
            raise JobError(f"{path}: [{table}]: unknown table (tables: {', '.join(TABLE_CLASSES)})")
        if not isinstance(values, dict):
            raise JobError(f"{path}: {table}: expected a table [{table}], got {values!r}")
        for name in values:
            key = f"{table}.{name}"
            try:
                field_info(key)
            except ConfigError as exc:
                raise JobError(f"{path}: {exc}") from None
            keys.append(key)
    for item in overrides:
        key, value = parse_override(item)
        t, n = key.split(".")
        raw.setdefault(t, {})[n] = value
        if key not in keys:
            keys.append(key)
    sweep_keys, sweep_values = [], {}
    for key in keys:
        t, n = key.split(".")
        v = raw[t][n]
        if isinstance(v, dict):
            raise JobError(f"{path}: {key}: expected a value, got a table")
        if isinstance(v, list) and _is_sweepable(key):
            if not v:
                raise JobError(f"{path}: {key}: empty sweep list")
            for x in v:
                if isinstance(x, (list, dict)):
                    raise JobError(f"{path}: {key}: a sweep list holds single values, got {x!r}")
            if len({json.dumps(x) for x in v}) != len(v):
                raise JobError(f"{path}: {key}: the sweep list repeats a value: {v!r}")
            sweep_keys.append(key)
            sweep_values[key] = list(v)
    job = Job(path=path, text=text, raw=raw, sweep_keys=sweep_keys, sweep_values=sweep_values,
              overrides=tuple(overrides))
    grids = [list(enumerate(sweep_values[k])) for k in sweep_keys]
    seen = {}
    for combo in itertools.product(*grids):
        data = json.loads(json.dumps(raw))
        values = {}
        for key, (_, v) in zip(sweep_keys, combo):
            t, n = key.split(".")
            data[t][n] = v
            values[key] = v
        try:
            cfg = config_from_dict(data)
        except ConfigError as exc:
            where = ", ".join(f"{k}={_fmt(v)}" for k, v in values.items())
            raise JobError(f"{path}: {exc}" + (f" (case {where})" if where else "")) from None
        values = {k: _plain_value(cfg, k) for k in values}
        cid = make_case_id(cfg, values)
        if cid in seen:
            raise JobError(f"{path}: two cases resolve to the same configuration ({cid})")
        seen[cid] = True
        job.cases.append(Case(cid, cfg, values, tuple(i for i, _ in combo)))
    return job


def _plain_value(cfg: CaseConfig, key: str):
    """The validated (coerced) value of ``key`` in ``cfg`` (ints given for floats become floats)."""
    t, n = key.split(".")
    v = getattr(getattr(cfg, t), n)
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v


def case_from_dict(d: dict) -> Case:
    """Inverse of :func:`case_to_dict` (job.json)."""
    return Case(d["case_id"], config_from_dict(d["config"]), dict(d["values"]), tuple(d.get("index", ())))


def case_to_dict(c: Case) -> dict:
    return {"case_id": c.case_id, "values": c.values, "index": list(c.index), "config": c.config.to_dict()}


__all__ = ["Case", "Job", "JobError", "load_job", "expand_job", "parse_override", "make_case_id", "config_hash",
           "canonical_json", "dim_names", "case_to_dict", "case_from_dict"]
