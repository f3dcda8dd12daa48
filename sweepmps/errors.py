"""The sweep's errors that stop a run before anything runs (exit status 2, one line)."""

from __future__ import annotations

from sweepfiles.jobfile import JobError


class UserError(JobError):
    """A mistake the user has to fix before anything runs (exit status 2)."""


class SetupError(RuntimeError):
    """An unexpected error while checking or preparing a run, before any case runs (exit status 2, one line)."""
