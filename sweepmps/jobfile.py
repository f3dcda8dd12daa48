"""Job files (TOML, lists are sweeps): the sweep's name for :mod:`sweepfiles.jobfile`.

The job-file reader lives one layer down, in :mod:`sweepfiles`, because
:mod:`analysis` reads job files too (``sweepmps theory``) and must not import
the sweep framework.  This module keeps ``sweepmps.jobfile`` working for the
code and scripts that import it from here; it adds nothing.
"""

from sweepfiles.jobfile import (  # noqa: F401
    Case,
    Job,
    JobError,
    as_job,
    canonical_json,
    case_from_dict,
    case_to_dict,
    config_hash,
    dim_names,
    expand_job,
    job_toml,
    load_job,
    make_case_id,
    override_items,
    parse_override,
    toml_value,
)

__all__ = ["Case", "Job", "JobError", "load_job", "expand_job", "as_job", "parse_override", "override_items",
           "toml_value", "job_toml", "make_case_id", "config_hash", "canonical_json", "dim_names", "case_to_dict",
           "case_from_dict"]
