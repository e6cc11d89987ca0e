"""Workflow glue of the Snakemake parameter study (depends on :mod:`solver.config` only).

* :mod:`solver.study.schema`: the config's JSON schema (generated from PARAMETERS) and its checks;
* :mod:`solver.study.sweep`: the expanded sweep (:class:`Study`, run ids, the t_end rule) and the
  validation runs (:class:`Validation`);
* :mod:`solver.study.jobs`: cluster resource estimates, log redirection, rerun hashes per layer.

The Snakefile imports this package as ``S``. Names that used to live in the flat
``solver/study.py`` and now belong to the post-processing layer (``run_metrics``, ``aggregate``,
``grid_convergence``, ``validation_summary`` ...) are still reachable here, imported on first use
with a DeprecationWarning that names their new home.
"""

from __future__ import annotations

import importlib
import warnings

from ..config import LOBOVSKY_CASE
from .jobs import LAYERS, cost_estimate, memory_mb, redirect_output, runtime_minutes, source_hash
from .schema import (REQUIRED_SWEEP, VALIDATION_DEFAULTS, StudyConfigError, check_config, config_schema,
                     fill_defaults, load_schema, param_schema, schema_yaml, sweepable)
from .sweep import (LEADING_RUN_DIMS, Study, Validation, format_value, group_file_name,
                    group_from_file_name, nested_case, resolve_case, run_id, t_end_for)

__all__ = [
    "LAYERS", "LEADING_RUN_DIMS", "LOBOVSKY_CASE", "REQUIRED_SWEEP", "VALIDATION_DEFAULTS", "Study",
    "StudyConfigError", "Validation", "check_config", "config_schema", "cost_estimate", "fill_defaults",
    "format_value", "group_file_name", "group_from_file_name", "load_schema", "memory_mb", "nested_case",
    "param_schema", "redirect_output", "resolve_case", "run_id", "runtime_minutes", "schema_yaml",
    "source_hash", "sweepable", "t_end_for",
]

#: Old ``solver.study`` names -> their module now.
_MOVED = {
    "run_metrics": "solver.post.metrics", "RUN_ATTRS": "solver.post.metrics",
    "grid_convergence": "solver.post.convergence", "add_convergence": "solver.post.convergence",
    "CONVERGENCE_VARIABLES": "solver.post.convergence",
    "aggregate": "solver.post.aggregate", "COORD_ATTRS": "solver.post.aggregate",
    "PER_RUN_ATTRS": "solver.post.aggregate",
    "validation_summary": "solver.post.summary", "validation_summary_csv": "solver.post.summary",
    "VALIDATION_SUMMARY_VARIABLES": "solver.post.summary", "VALIDATION_RUN_FACTS": "solver.post.summary",
    "common_grid": "solver.post.signals", "on_grid": "solver.post.signals",
    "impact_index": "solver.post.signals",
    "open_dataset": "solver.io", "write_dataset": "solver.io",
}
_RENAMED = {"first_peak_index": ("solver.post.signals", "first_drop_peak_index")}


def __getattr__(name):
    if name in _MOVED or name in _RENAMED:
        module, new = _RENAMED.get(name, (_MOVED.get(name), name))
        warnings.warn(f"solver.study.{name} moved to {module}.{new}", DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(module), new)
    raise AttributeError(f"module 'solver.study' has no attribute {name!r}")
