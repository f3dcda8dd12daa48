"""Job files: a TOML file of the solver's tables whose values may be lists (sweeps).

* Any key may hold a list: the job is the Cartesian product of all such lists,
  in file order (``--set`` keys not in the file come last).  Keys whose
  field metadata says ``sweepable=False`` (``output.probes``,
  ``output.gauges``) take a list as their value, never as a sweep.
* ``--set KEY=VALUE`` overrides (or adds) any key; VALUE is a TOML value
  (``numerics.spacing=0.02``, ``excitation.frequency=[1.2, 1.3]``); a VALUE
  that is not valid TOML is taken as a bare string (``tank.shape=box``).
  The Python API gives overrides as a dict of typed values instead
  (``{"excitation.frequency": [1.2, 1.3]}``, :func:`override_items`), and a
  job as a dict of the file's tables (:func:`as_job`).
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
import os
import re
import tomllib
from collections.abc import Mapping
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


def _check_override_key(key: str) -> None:
    """Refuse an override key that is not a known dotted key TABLE.NAME (:class:`JobError`)."""
    if key.count(".") != 1:
        raise JobError(f"--set {key}: expected a dotted key TABLE.NAME, e.g. numerics.spacing")
    try:
        field_info(key)
    except ConfigError as exc:
        raise JobError(f"--set {exc}") from None


def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` -> (key, value); VALUE as TOML, else a bare string."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise JobError(f"--set {text!r}: expected KEY=VALUE, e.g. numerics.spacing=0.02")
    _check_override_key(key)
    value = value.strip()
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        if value.startswith(("[", "{", '"', "'")):
            raise JobError(f"--set {key}: cannot parse {value!r} as a TOML value") from None
        parsed = value
    return key, parsed


def select_cases(job: "Job", selectors) -> list:
    """The cases of ``job`` whose swept values match every ``KEY=VALUE`` of ``selectors`` (``--only``).

    VALUE is read as TOML, as ``--set`` reads it.  One key given several times matches any of its values;
    different keys must all match.  A key the job does not sweep, a malformed selector, or a selection
    that matches no case is a :class:`JobError`.  The job itself is unchanged (its fingerprint, its
    output folder): the other cases can run later into the same folder.
    """
    wanted: dict = {}
    for text in selectors:
        key, sep, value = text.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key or not value:
            raise JobError(f"--only {text!r}: expected KEY=VALUE, e.g. excitation.frequency=1.2")
        if key not in job.sweep_keys:
            swept = ", ".join(job.sweep_keys) or "none"
            raise JobError(f"--only {key}: not a swept key of this job (swept: {swept})")
        try:
            parsed = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            parsed = value
        wanted.setdefault(key, []).append(parsed)
    picked = [c for c in job.cases if all(c.values[k] in vals for k, vals in wanted.items())]
    if not picked:
        raise JobError(f"--only {' '.join(selectors)}: no case of the job matches "
                       f"(values: {'; '.join(f'{k} = {job.sweep_values[k]}' for k in wanted)})")
    return picked


def override_items(overrides) -> list[tuple[str, Any, str]]:
    """(key, value, text) of each override.

    ``overrides`` is either what ``--set`` collects, ``KEY=VALUE`` strings (VALUE as TOML,
    :func:`parse_override`; text: the string itself), or a mapping of dotted keys to typed
    values (``{"numerics.spacing": 0.02, "excitation.frequency": [1.1, 1.2]}``; text:
    ``KEY=VALUE`` with VALUE written as TOML, :func:`toml_value`).  The texts are what
    job.json and sweep.nc record.  Mistakes are :class:`JobError` with the message
    ``--set`` gives for the same mistake.
    """
    if overrides is None:
        return []
    if isinstance(overrides, str):
        overrides = [overrides]
    if isinstance(overrides, Mapping):
        out = []
        for key, value in overrides.items():
            if not isinstance(key, str):
                raise JobError(f"--set {key!r}: expected a dotted key TABLE.NAME, e.g. numerics.spacing")
            key = key.strip()
            _check_override_key(key)
            value = _plain(value)
            try:
                text = toml_value(value)
            except TypeError:
                raise JobError(f"--set {key}: {value!r} is not a job-file value "
                               "(a number, string, boolean or list of them)") from None
            out.append((key, value, f"{key}={text}"))
        return out
    out = []
    for item in overrides:
        if not isinstance(item, str):
            raise JobError(f"--set {item!r}: expected KEY=VALUE, e.g. numerics.spacing=0.02 "
                           "(or give the overrides as a dict of keys to values)")
        key, value = parse_override(item)
        out.append((key, value, item))
    return out


def _plain(value):
    """NumPy scalars and arrays, tuples -> Python values and lists (what a TOML file would give)."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()
    if isinstance(value, tuple):
        value = list(value)
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(key) -> str:
    key = str(key)
    return key if _BARE_KEY.fullmatch(key) else toml_value(key)


def toml_value(value) -> str:
    """``value`` written as a TOML value (the inverse of reading one); TypeError if TOML has none."""
    value = _plain(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{_toml_key(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no TOML value for {value!r}")


def job_toml(raw: dict) -> str:
    """A job dict (the tables of a job file) written as a job file's TOML text."""
    blocks = []
    for table, values in raw.items():
        lines = [f"[{_toml_key(table)}]"]
        lines += [f"{_toml_key(k)} = {toml_value(v)}" for k, v in values.items()]
        blocks.append("\n".join(lines) + "\n")
    return "\n".join(blocks)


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


DICT_JOB_PATH = "<job dict>"    # the job path that a job given as a dict gets (messages, job.json)


def as_job(job_or_path, overrides=None) -> Job:
    """The validated :class:`Job` of a job file's path, a dict of a job file's tables, or a :class:`Job`.

    ``overrides``: ``KEY=VALUE`` strings (as ``--set`` gives them) or a dict of dotted
    keys to typed values (:func:`override_items`).  A dict job's text (job.json,
    sweep.nc's ``job_text``) is the dict written as TOML (:func:`job_toml`); its path is
    ``<job dict>``.  A :class:`Job` is taken as it is (no overrides).  Raises
    :class:`JobError` (one line) on any mistake.
    """
    if isinstance(job_or_path, Job):
        if override_items(overrides):
            raise JobError(f"{job_or_path.path}: overrides apply to a job file or a job dict, not to a loaded Job")
        return job_or_path
    if isinstance(job_or_path, Mapping):
        raw = _plain(job_or_path)         # NumPy arrays and scalars as lists and numbers
        job = expand_job(raw, overrides, path=DICT_JOB_PATH)
        job.text = job_toml(json.loads(json.dumps(raw, default=str)))
        return job
    if isinstance(job_or_path, (str, os.PathLike)):
        return load_job(job_or_path, overrides)
    raise JobError(f"expected a job file's path or a dict of its tables, got {type(job_or_path).__name__}")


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
    items = override_items(overrides)
    for key, value, _ in items:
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
              overrides=tuple(t for _, _, t in items))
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


__all__ = ["Case", "Job", "JobError", "load_job", "expand_job", "as_job", "parse_override", "override_items",
           "toml_value", "job_toml", "make_case_id", "config_hash", "canonical_json", "dim_names", "case_to_dict",
           "case_from_dict"]
