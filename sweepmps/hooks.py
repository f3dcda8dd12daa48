"""Test hooks of a run, injected by the caller (the runner reads no environment for them).

The command line (:mod:`sweepmps.cli`) builds a :class:`RunHooks` from
``SWEEPMPS_FAIL_CASE``, ``SWEEPMPS_FAIL_AT`` and ``SWEEPMPS_SAMPLE_DELAY``
(README, "Environment") and hands it to :func:`sweepmps.runner.run_job`; code
that calls the runner directly gets :data:`NO_HOOKS` unless it passes its own.

* ``fail_cases``: a case whose id contains one of these substrings (``"*"``
  matches every case) raises ``RuntimeError`` at its ``fail_at``-th sample
  (a case failing after a checkpoint keeps it, so the next run resumes from it).
* ``sample_delay``: sleep this many seconds at every sample (slows cases down so
  that a run can be killed mid-way).
"""

from __future__ import annotations

import time
from dataclasses import dataclass


@dataclass(frozen=True)
class RunHooks:
    """What the test-suite injects into every case of a run (default: nothing)."""

    fail_cases: tuple[str, ...] = ()
    fail_at: int = 3
    sample_delay: float = 0.0

    def fails(self, case_id: str) -> bool:
        """Whether the case ``case_id`` is to fail (see :attr:`fail_cases`)."""
        return any(s == "*" or (s and s in case_id) for s in self.fail_cases)

    def on_sample(self, case_id: str):
        """The per-sample callback of case ``case_id`` (``series -> None``): the delay, then the failure."""
        delay, fail, fail_at = self.sample_delay, self.fails(case_id), self.fail_at

        def on_sample(series):
            if delay > 0:
                time.sleep(delay)
            if fail and len(series) >= fail_at:
                raise RuntimeError("injected failure (test hook SWEEPMPS_FAIL_CASE)")

        return on_sample


NO_HOOKS = RunHooks()
