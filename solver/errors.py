"""The solver's errors, below every other module: a bad configuration and an unstable run."""

from __future__ import annotations


class ConfigError(ValueError):
    """A job-file value is unknown, of the wrong type, or out of range.

    The message always starts with the dotted key (``numerics.spacing: ...``).
    """


class InstabilityError(RuntimeError):
    """The run became unstable; ``time``, ``cause`` and ``advice`` say when, why and what to change."""

    def __init__(self, time: float, cause: str, advice: str):
        super().__init__(f"unstable at t = {time:.4f} s: {cause}; {advice}")
        self.time, self.cause, self.advice = time, cause, advice
        self.series = None  # what was recorded up to the failure (set by solver.driver.Run)
