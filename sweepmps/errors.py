"""The sweep's user-mistake error (exit status 2, one line, before anything runs)."""

from __future__ import annotations

from sweepfiles.jobfile import JobError


class UserError(JobError):
    """A mistake the user has to fix before anything runs (exit status 2)."""
