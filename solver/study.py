"""Parameter study: config expansion, per-run metrics, aggregation, the t_end rule.

Pure numpy/xarray functions used by the Snakemake workflow (``Snakefile``,
``workflow/rules/*.smk``, ``workflow/scripts/*.py``) and testable without it.

Study configuration (``config/config.yaml``, schema ``workflow/schemas/config.schema.yaml``,
which :func:`config_schema` generates from :data:`solver.config.PARAMETERS`):

``case``
    the base case, **flat leaf names** of the solver's case config (``dx``, ``alpha``,
    ``t_end`` ... ; ``solver.config.resolve_key`` maps a leaf to its dotted path).
``sweep``
    lists; ``dx`` [m], ``wall_distance`` [m] and ``tau`` [s] are required, any other scalar
    case key may be listed too. The cartesian product is run: one simulation per
    combination of the case keys, one filtering per (simulation, tau).
``t_end_rule``
    the end time of each run grows with the wall distance (see :func:`t_end_for`) unless
    ``t_end`` is swept or the rule is disabled.
``metrics``, ``figures``, ``numba_cache_dir``
    post-processing options (see the schema).

Non-dimensional variables follow the paper (eqs. 10-13): T = t sqrt(g/H), Y = y/H,
P = p/(rho0 g H), Phi = 2F/(rho0 g H^2).
"""

from __future__ import annotations

import contextlib
import copy
import difflib
import hashlib
import itertools
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
import xarray as xr

#: Sweep keys every study has (run dims dx, wall_distance; filter dim tau).
REQUIRED_SWEEP = ("dx", "wall_distance", "tau")
#: Order of the run dimensions in directory names and in study.nc (others follow, sorted).
LEADING_RUN_DIMS = ("dx", "wall_distance")
#: Modules of the solver package that do NOT change a simulation's result: editing them
#: must not re-run simulations (see :func:`source_hash`).
POSTPROCESSING_MODULES = ("study.py", "figures.py", "filters.py", "validation.py", "plotting.py")

ENGINE = "netcdf4"

SCHEMA_PATH = Path("workflow") / "schemas" / "config.schema.yaml"


class StudyConfigError(ValueError):
    """A user error in the study configuration (names the offending key)."""


# ---------------------------------------------------------------------------------------------
# formatting of wildcard values
# ---------------------------------------------------------------------------------------------
def format_value(value) -> str:
    """Stable text of a swept value for directory names (``dx~0.006``).

    Floats use the shortest round-trip positional form without exponent or trailing zeros
    (0.006 -> '0.006', 1.0 -> '1', 1e-5 -> '0.00001'), so 0.0060 and 6e-3 name the same run.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"cannot name a non-finite value {v!r}")
        text = np.format_float_positional(v, trim="-")
        return "0" if text in ("-0", "0") else text
    return str(value)


def run_id(values: Mapping[str, Any], dims: Sequence[str]) -> str:
    """Directory name of one run: ``dx~0.006/wall_distance~1.01[/key~value...]``."""
    return "/".join(f"{d}~{format_value(values[d])}" for d in dims)


# ---------------------------------------------------------------------------------------------
# schema (generated from solver.config.PARAMETERS)
# ---------------------------------------------------------------------------------------------
def _parameters():
    from solver.config import PARAMETERS

    return PARAMETERS


def _number_schema(p, *, integer: bool) -> dict:
    s: dict[str, Any] = {"type": "integer" if integer else "number"}
    if p.minimum is not None:
        s["minimum"] = p.minimum
    if p.maximum is not None:
        s["maximum"] = p.maximum
    if p.exclusive_minimum is not None:
        s["exclusiveMinimum"] = p.exclusive_minimum
    if p.exclusive_maximum is not None:
        s["exclusiveMaximum"] = p.exclusive_maximum
    return s


def param_schema(p) -> dict:
    """JSON-schema property of one case parameter (type, range, description, unit, default)."""
    if p.kind.startswith("list"):
        s: dict[str, Any] = {"type": "array", "minItems": 1,
                             "items": _number_schema(p, integer=p.kind == "list[int]")}
    else:
        s = _number_schema(p, integer=p.kind == "int")
    s["description"] = f"{p.description} (solver key {p.dotted})"
    s["unit"] = p.unit
    s["default"] = list(p.default) if isinstance(p.default, (list, tuple)) else p.default
    return s


def sweepable(p) -> bool:
    """Only scalar case keys can be swept."""
    return not p.kind.startswith("list")


#: Defaults of the validation lists (config key ``validation``): the paper's dx = 3 mm and two
#: coarser ones, one tau.
VALIDATION_DEFAULTS = {"dx": [0.012, 0.006, 0.003], "tau": [0.002]}
#: Defaults of the required sweep lists (the default study, config/config.yaml).
SWEEP_DEFAULTS = {"dx": [0.012, 0.0085], "wall_distance": [0.6, 0.8, 1.01, 1.3, 1.6],
                  "tau": [0.001, 0.002, 0.004]}


def config_schema(parameters: Mapping | None = None) -> dict:
    """The workflow's config schema; ``case`` and ``sweep`` are generated from PARAMETERS.

    ``workflow/scripts/make_schema.py`` writes it to ``workflow/schemas/config.schema.yaml``;
    ``tests/test_workflow.py`` checks that the committed file equals this.
    """
    params = dict(parameters if parameters is not None else _parameters())
    case_props = {name: param_schema(p) for name, p in params.items()}
    sweep_props: dict[str, Any] = {}
    for name, p in params.items():
        if not sweepable(p):
            continue
        item = {k: v for k, v in param_schema(p).items() if k not in ("description", "unit", "default")}
        prop = {"type": "array", "minItems": 1, "uniqueItems": True, "items": item,
                "description": f"values of case key '{name}' to sweep: {p.description}",
                "unit": p.unit}
        if name in SWEEP_DEFAULTS:
            prop["default"] = SWEEP_DEFAULTS[name]
            prop["description"] += " (required)"
        else:
            prop["description"] += " (optional; default: not swept, the case value is used)"
        sweep_props[name] = prop
    sweep_props["tau"] = {
        "type": "array", "minItems": 1, "uniqueItems": True,
        "items": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 1.0},
        "description": "smoothing time periods tau of the Gaussian time filter, paper eq. (8); each "
                       "simulation is filtered once per tau (no re-simulation) (required)",
        "unit": "s", "default": SWEEP_DEFAULTS["tau"]}
    sweep_props = {k: sweep_props[k] for k in
                   [*REQUIRED_SWEEP, *sorted(k for k in sweep_props if k not in REQUIRED_SWEEP)]}

    def obj(description, props, required=()):
        out = {"type": "object", "description": description, "unit": "-", "additionalProperties": False,
               "properties": props}
        if required:
            out["required"] = list(required)
        return out

    t_end_rule = obj(
        "end time of each run scales with the wall distance: t_end(L) = case.t_end + "
        "(L - reference_distance)/H / front_speed, so that a farther wall still sees the rolling-wave "
        "impact; not applied when t_end is swept",
        {
            "enabled": {"type": "boolean", "default": True, "unit": "-",
                        "description": "apply the rule (false: every run ends at case.t_end)"},
            "reference_distance": {"type": "number", "minimum": 0.0, "maximum": 50.0, "default": 1.01,
                                   "unit": "m", "description": "wall distance at which t_end = case.t_end "
                                   "(Lobovsky et al. 2014 tank: 1.01 m, T = 8 covers the rolling wave)"},
            "front_speed": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 10.0,
                            "default": 1.4142, "unit": "1",
                            "description": "assumed surge-front speed U = u/sqrt(g H); sqrt(2) is a "
                                           "conservative (slow) value below the Ritter speed 2, so the "
                                           "extra time is not underestimated"},
        })
    metrics = obj(
        "per-run metrics computed from the filtered signals (solver.study.run_metrics)",
        {
            "impact_sensor": {"type": "string", "pattern": "^P[1-9][0-9]*$", "default": "P1", "unit": "-",
                              "description": "sensor whose first valid reading above impact_threshold "
                                             "defines the impact time T_impact"},
            "impact_threshold": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 10.0,
                                 "default": 0.1, "unit": "1",
                                 "description": "non-dimensional pressure P = p/(rho0 g H) that marks "
                                                "the surge impact at impact_sensor"},
            "first_peak_drop": {"type": "number", "exclusiveMinimum": 0.0, "exclusiveMaximum": 1.0,
                                "default": 0.1, "unit": "1",
                                "description": "the first force peak after impact is the running "
                                               "maximum of Phi once Phi has dropped by this fraction "
                                               "below it"},
            "first_peak_min_fraction": {"type": "number", "minimum": 0.0, "maximum": 1.0,
                                        "default": 0.2, "unit": "1",
                                        "description": "a first-peak candidate must reach this fraction "
                                                       "of the largest force after impact (ignores "
                                                       "noise wiggles at the very start of the impact)"},
            "dT": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 1.0, "default": 0.005,
                   "unit": "1",
                   "description": "step of the common non-dimensional time grid T of the Phi and P "
                                  "time series in study.nc"},
        })
    figures = obj(
        "study figures (solver.figures)",
        {
            "tau": {"type": ["number", "null"], "exclusiveMinimum": 0.0, "default": None, "unit": "s",
                    "description": "filter period used by the single-tau figures (force history, "
                                   "pressure maps, dx convergence); must be one of sweep.tau; null: "
                                   "the median of sweep.tau"},
            "dpi": {"type": "integer", "minimum": 50, "maximum": 600, "default": 120, "unit": "1",
                    "description": "resolution of the PNG figures (dots per inch)"},
            "pressure_map_vmax": {"type": ["number", "null"], "exclusiveMinimum": 0.0, "default": None,
                                  "unit": "1", "description": "upper end of the colour scale of the "
                                  "P(Y, T) maps; null: the largest filtered P_wall of the runs shown"},
        })
    validation = _validation_schema(params, case_props, obj)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "dambreak-sph parameter study",
        "description": "Config of the Snakemake parameter study (config/config.yaml). GENERATED by "
                       "workflow/scripts/make_schema.py from solver.config.PARAMETERS; do not edit "
                       "by hand.",
        "type": "object",
        "additionalProperties": False,
        "required": ["sweep"],
        "properties": {
            "case": {**obj("base case: any solver case key by its leaf name (flat, e.g. 'dx', "
                           "'alpha'); keys not given take the solver defaults", case_props),
                     "default": {}},
            "sweep": obj("lists of values; the cartesian product is run (dx, wall_distance, other case "
                         "keys: one simulation each; tau: one filtering per simulation)",
                         sweep_props, required=REQUIRED_SWEEP),
            "t_end_rule": {**t_end_rule, "default": {}},
            "metrics": {**metrics, "default": {}},
            "figures": {**figures, "default": {}},
            "validation": {**validation, "default": {}},
            "numba_cache_dir": {"type": ["string", "null"], "minLength": 1, "default": None, "unit": "-",
                                "description": "NUMBA_CACHE_DIR of the warmup and simulation jobs "
                                               "(relative to the working directory); null: the "
                                               "environment's NUMBA_CACHE_DIR if set, else the "
                                               "project-local .numba_cache; compiled once by the "
                                               "warmup rule"},
        },
    }


def _validation_schema(params: Mapping, case_props: Mapping, obj) -> dict:
    """The ``validation`` part of the schema (target ``snakemake validation``)."""
    dx_item = {k: v for k, v in param_schema(params["dx"]).items() if k not in ("description", "unit", "default")}
    tau_item = {"type": "number", "exclusiveMinimum": 0.0, "maximum": 1.0}
    return obj(
        "validation against Lobovsky et al. (2014) (target `snakemake validation`, not part of the "
        "default target): the Lobovsky case (column 0.6 x 0.3 m, wall at 1.01 m, T_end = 8, the "
        "paper's snapshot times) at each validation.dx, filtered at each validation.tau, compared "
        "with the experiment; a study run with the same case is reused",
        {
            "dx": {"type": "array", "minItems": 1, "uniqueItems": True, "items": dx_item,
                   "default": VALIDATION_DEFAULTS["dx"], "unit": "m",
                   "description": "initial particle spacings of the validation runs (the paper's "
                                  "resolution is 0.003 m, 20 000 fluid particles)"},
            "tau": {"type": "array", "minItems": 1, "uniqueItems": True, "items": tau_item,
                    "default": VALIDATION_DEFAULTS["tau"], "unit": "s",
                    "description": "filter periods tau of eq. (8) of the validation; every run is "
                                   "filtered at all of them (one file), Fig. 3 shows them all"},
            "figure_tau": {"type": ["number", "null"], "exclusiveMinimum": 0.0, "default": None,
                           "unit": "s",
                           "description": "tau of Figs. 2 and 4 and of the per-dx validation table; "
                                          "must be one of validation.tau; null: the first of "
                                          "validation.tau"},
            "case": {**obj("case keys of the validation runs by leaf name: they override the study's "
                           "base case `case` and the Lobovsky case (column_length 0.6, column_height "
                           "0.3, wall_distance 1.01 m, t_end 8, snapshot_T 2.48 ... 6.5); keep the "
                           "geometry for a meaningful comparison", copy.deepcopy(dict(case_props))),
                     "default": {}},
        })


def schema_yaml(parameters: Mapping | None = None) -> str:
    import yaml

    header = ("# GENERATED by workflow/scripts/make_schema.py from solver.config.PARAMETERS.\n"
              "# Do not edit by hand: run `python workflow/scripts/make_schema.py`.\n")
    return header + yaml.safe_dump(config_schema(parameters), sort_keys=False, width=100,
                                   allow_unicode=True)


# ---------------------------------------------------------------------------------------------
# config validation (clear, one-line messages that name the key)
# ---------------------------------------------------------------------------------------------
_NUMBER_LIKE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _where(path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<top level>"


def _schema_at(schema: dict, path) -> dict:
    s = schema
    for part in path:
        if isinstance(part, int):
            s = s.get("items", {})
        else:
            s = s.get("properties", {}).get(part, {})
    return s


def fill_defaults(config: dict, schema: dict) -> dict:
    """Fill missing keys with their schema defaults (not inside ``case``: the solver defaults
    apply there, and not optional sweep keys)."""
    out = dict(config)
    for key, sub in schema.get("properties", {}).items():
        if key == "case":
            out.setdefault("case", {})
            continue
        if key not in out and "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
        if sub.get("type") == "object" and isinstance(out.get(key), dict) and key != "sweep":
            out[key] = fill_defaults(out[key], sub)
    return out


def check_config(config: Mapping, schema: dict) -> dict:
    """Validate ``config`` against ``schema``; return a copy with defaults filled in.

    Raises :class:`StudyConfigError` with a one-line message naming the key for: unknown
    keys (with a "did you mean"), wrong types (and the YAML pitfall ``1e-3`` read as a
    string), values out of range, empty lists. (A key both in ``case`` and ``sweep`` is
    allowed: the swept values override the base case.)
    """
    import jsonschema

    if not isinstance(config, Mapping):
        raise StudyConfigError("the config must be a mapping of keys (case, sweep, ...)")
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(dict(config)), key=lambda e: (len(e.absolute_path),
                                                                         list(map(str, e.absolute_path))))
    if errors:
        raise StudyConfigError(_message(errors[0], schema))
    return fill_defaults(dict(config), schema)


def _message(err, schema) -> str:
    path = list(err.absolute_path)
    where = _where(path)
    val = err.instance
    sub = _schema_at(schema, path)
    unit = sub.get("unit")
    info = f" [{unit}]" if unit not in (None, "-") else ""
    if err.validator == "additionalProperties":
        allowed = sorted(_schema_at(schema, path).get("properties", {}))
        extra = sorted(set(val) - set(allowed)) if isinstance(val, Mapping) else []
        key = extra[0] if extra else "?"
        full = f"{where}.{key}" if path else key
        close = difflib.get_close_matches(str(key), allowed, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return f"unknown config key '{full}'{hint} (allowed under {where}: {', '.join(allowed)})"
    if err.validator == "type":
        want = err.validator_value
        want = " or ".join(want) if isinstance(want, list) else want
        if isinstance(val, str) and _NUMBER_LIKE.match(val.strip()) and (
                "number" in str(err.validator_value) or "integer" in str(err.validator_value)):
            return (f"config key '{where}' = '{val}' is a string, not a number: YAML reads exponent "
                    f"numbers without a decimal point (like 1e-3) as text; write 1.0e-3{info}")
        return f"config key '{where}' must be of type {want}, got {type(val).__name__} {val!r}{info}"
    if err.validator in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        op = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">",
              "exclusiveMaximum": "<"}[err.validator]
        return (f"config key '{where}' = {val!r} is out of range: must be {op} {err.validator_value}"
                f"{info}")
    if err.validator == "minItems":
        return f"config key '{where}' must be a non-empty list, got {val!r}{info}"
    if err.validator == "uniqueItems":
        return f"config key '{where}' lists a value twice: {val!r}"
    if err.validator == "required":
        return f"config key '{where}' misses required key: {err.message}"
    return f"config key '{where}': {err.message}"


# ---------------------------------------------------------------------------------------------
# the t_end rule
# ---------------------------------------------------------------------------------------------
def t_end_for(wall_distance: float, column_height: float, t_end_ref: float = 8.0,
              reference_distance: float = 1.01, front_speed: float = math.sqrt(2.0)) -> float:
    """Non-dimensional end time of a run with the downstream wall at ``wall_distance`` [m].

    The Lobovský tank (wall 1.01 m from the column) needs T = 8 to show the rolling-wave
    impact (paper Figs. 3-4, T ~ 6-6.5). A wall farther away is hit later by the extra
    travel time of the surge front, (L - L_ref)/H in units of H, at the non-dimensional
    front speed U = u/sqrt(gH) (default sqrt(2), deliberately below the Ritter value 2 so
    the extra time is not underestimated):

        t_end(L) = t_end_ref + (L - L_ref) / H / U     (rounded to 1e-4)

    For L < L_ref the end time shrinks by the same rule (never below half of t_end_ref).
    """
    t = t_end_ref + (wall_distance - reference_distance) / column_height / front_speed
    return round(max(t, 0.5 * t_end_ref), 4)


# ---------------------------------------------------------------------------------------------
# the study (expanded sweep)
# ---------------------------------------------------------------------------------------------
@dataclass
class Study:
    """The expanded sweep: run ids -> flat case dicts, taus, dims."""

    config: dict
    run_dims: list[str]
    taus: list[float]
    runs: dict[str, dict] = field(default_factory=dict)     # run id -> flat case (resolved)
    run_values: dict[str, dict] = field(default_factory=dict)  # run id -> swept values

    @classmethod
    def from_config(cls, config: Mapping, check_cases: bool = True) -> "Study":
        cfg = dict(config)
        sweep = dict(cfg["sweep"])
        base = dict(cfg.get("case") or {})
        others = sorted(k for k in sweep if k not in REQUIRED_SWEEP)
        run_dims = [*LEADING_RUN_DIMS, *others]
        params = _parameters()
        taus = [float(t) for t in sweep["tau"]]
        study = cls(config=cfg, run_dims=run_dims, taus=taus)
        seen: dict[str, str] = {}
        for combo in itertools.product(*(sweep[d] for d in run_dims)):
            values = {d: _canonical(params[d], v) for d, v in zip(run_dims, combo)}
            case = {**base, **values}
            rule = cfg.get("t_end_rule") or {}
            if "t_end" not in sweep and rule.get("enabled", True):
                h = float(case.get("column_height", params["column_height"].default))
                case["t_end"] = t_end_for(
                    values["wall_distance"], h,
                    float(case.get("t_end", params["t_end"].default)),
                    float(rule.get("reference_distance", 1.01)),
                    float(rule.get("front_speed", math.sqrt(2.0))))
            rid = run_id(values, run_dims)
            if rid in seen:
                raise StudyConfigError(f"sweep values {values} and {seen[rid]} give the same run "
                                       f"directory '{rid}'")
            seen[rid] = str(values)
            if check_cases:
                case = resolve_case(case, where=rid)
            study.runs[rid] = case
            study.run_values[rid] = values
        ftau = (cfg.get("figures") or {}).get("tau")
        if ftau is not None and not any(math.isclose(float(ftau), t, rel_tol=1e-9) for t in taus):
            raise StudyConfigError(f"config key 'figures.tau' = {ftau} must be one of sweep.tau {taus}")
        return study

    # -- names ---------------------------------------------------------------------------------
    @property
    def run_ids(self) -> list[str]:
        return list(self.runs)

    @property
    def tau_ids(self) -> list[str]:
        return [format_value(t) for t in self.taus]

    def tau_value(self, tau_id: str) -> float:
        for t in self.taus:
            if format_value(t) == tau_id:
                return t
        raise KeyError(tau_id)

    @property
    def figure_tau(self) -> float:
        t = (self.config.get("figures") or {}).get("tau")
        if t is None:
            t = float(np.sort(self.taus)[(len(self.taus) - 1) // 2])
        return float(t)

    def group_of(self, rid: str) -> str:
        """Run id without its wall_distance part (one pressure-map figure per group)."""
        vals = self.run_values[rid]
        return run_id(vals, [d for d in self.run_dims if d != "wall_distance"])

    @property
    def groups(self) -> list[str]:
        return list(dict.fromkeys(self.group_of(r) for r in self.runs))

    def runs_in_group(self, group: str) -> list[str]:
        return [r for r in self.runs if self.group_of(r) == group]

    def group_runs(self, file_name: str) -> list[str]:
        """Runs of the pressure-map figure ``pressure_maps/<file_name>.png`` (one per distance)."""
        return self.runs_in_group(group_from_file_name(self, file_name))

    def group_labels(self, file_name: str) -> list[str]:
        return [f"L = {self.run_values[r]['wall_distance']:g} m" for r in self.group_runs(file_name)]

    def group_title(self, file_name: str) -> str:
        """'dx~0.012_alpha~0.02' -> 'dx = 0.012, alpha = 0.02'."""
        group = group_from_file_name(self, file_name)
        return ", ".join(part.replace("~", " = ") for part in group.split("/"))

    def nested_case(self, rid: str) -> dict:
        return nested_case(self.runs[rid])

    @property
    def numba_cache_dir(self) -> str:
        """config numba_cache_dir, else $NUMBA_CACHE_DIR, else '.numba_cache'."""
        return self.config.get("numba_cache_dir") or os.environ.get("NUMBA_CACHE_DIR") or ".numba_cache"

    def max_t_end(self) -> float:
        return max(float(c.get("t_end", 8.0)) for c in self.runs.values())


def _canonical(p, value):
    return int(value) if p.kind == "int" else float(value)


def resolve_case(flat: Mapping, where: str = "case") -> dict:
    """Validate a flat case with the solver (``Case.from_dict``) and return its flat form.

    The solver's cross-key checks (e.g. at least 10 particles across the column) then fail at
    parse time with the solver's message, prefixed with the run it concerns.
    """
    from solver.config import Case, ConfigError

    try:
        case = Case.from_dict(dict(flat))
    except ConfigError as err:
        raise StudyConfigError(f"run {where}: {err}") from None
    return case.flat()


def nested_case(flat: Mapping) -> dict:
    """Flat leaf names -> the solver's nested groups (the case YAML of a run)."""
    params = _parameters()
    out: dict[str, dict] = {}
    for key, val in flat.items():
        out.setdefault(params[key].group, {})[key] = list(val) if isinstance(val, tuple) else val
    return out


def load_schema(path=None) -> dict:
    """The committed config schema (``workflow/schemas/config.schema.yaml``)."""
    import yaml

    with open(path or SCHEMA_PATH) as fh:
        return yaml.safe_load(fh)


def group_file_name(group: str) -> str:
    """File name (no '/') of a run group: 'dx~0.012/alpha~0.02' -> 'dx~0.012_alpha~0.02'."""
    return group.replace("/", "_")


def group_from_file_name(study: "Study", name: str) -> str:
    for g in study.groups:
        if group_file_name(g) == name:
            return g
    raise KeyError(name)


# ---------------------------------------------------------------------------------------------
# cluster resources (estimates; SLURM runtime and memory of the simulate rule)
# ---------------------------------------------------------------------------------------------
#: Measured throughput of the solver, 1 thread (2-core dev machine, dx = 0.012 m: 1.98e6)
#: [particle-steps per second and thread].
PARTICLE_STEPS_PER_S = 2.0e6


def _case_value(case: Mapping, key: str):
    """A flat case value, else the solver's default for that key."""
    return case[key] if key in case else _parameters()[key].default


def cost_estimate(case: Mapping) -> dict[str, float]:
    """Rough particle count, step count and sample count of a run (flat case, SI units)."""
    g = float(_case_value(case, "g"))
    H = float(_case_value(case, "column_height"))
    dx = float(_case_value(case, "dx"))
    n_fluid = float(_case_value(case, "column_length")) * H / dx ** 2
    tank = float(_case_value(case, "column_length")) + float(_case_value(case, "wall_distance"))
    n_wall_particles = 3 * (tank + 2 * float(_case_value(case, "tank_height"))) / dx
    c0 = float(_case_value(case, "c0_factor")) * math.sqrt(2 * g * H)
    dt = float(_case_value(case, "cfl")) * float(_case_value(case, "h_factor")) * dx / c0
    t_end = float(_case_value(case, "t_end")) * math.sqrt(H / g)
    n_steps = t_end / dt
    n_samples = n_steps / float(_case_value(case, "sample_every"))
    n_y_wall = float(_case_value(case, "tank_height")) / dx
    return {"particles": n_fluid + n_wall_particles, "steps": n_steps, "samples": n_samples,
            "y_wall": n_y_wall}


def runtime_minutes(case: Mapping, threads: int = 1) -> int:
    """SLURM runtime request [min] of one simulation: 3x the estimate (parallel efficiency 0.7
    per extra thread) + 10 min."""
    c = cost_estimate(case)
    speed = PARTICLE_STEPS_PER_S * (1 + 0.7 * (max(int(threads), 1) - 1))
    return int(math.ceil(3 * c["particles"] * c["steps"] / speed / 60 + 10))


def memory_mb(case: Mapping) -> int:
    """Memory request [MB] of one simulation: wall-array time series (p, n, P and copies) + 1 GB."""
    c = cost_estimate(case)
    return int(math.ceil(1000 + 6 * 8 * c["y_wall"] * c["samples"] / 1e6))


@contextlib.contextmanager
def redirect_output(path):
    """Send this process's stdout and stderr (file descriptors 1 and 2, so also C-level output)
    to ``path`` (a Snakemake job's log) for the duration of the block."""
    import sys

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with open(path, "a") as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            yield
        except BaseException:
            import traceback

            traceback.print_exc()
            raise
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


# ---------------------------------------------------------------------------------------------
# source hashes (rerun rule)
# ---------------------------------------------------------------------------------------------
def source_hash(files: Iterable[str | os.PathLike] | None = None, *, exclude: Sequence[str] = ()) -> str:
    """sha256 (16 hex digits) over the solver's source files.

    With ``files`` None: every ``*.py`` of the installed ``solver`` package except ``exclude``
    (file names). The simulate rule takes ``source_hash(exclude=POSTPROCESSING_MODULES)`` as a
    param, so a solver change re-runs the simulations (params rerun trigger) while editing
    post-processing code or a plotting script does not.
    """
    import solver

    root = Path(solver.__file__).resolve().parent
    if files is None:
        paths = sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts
                       and p.name not in set(exclude))
    else:
        paths = sorted(Path(f) if Path(f).is_absolute() else root / f for f in files)
    h = hashlib.sha256()
    for p in paths:
        if not p.exists():
            continue
        h.update(str(p.relative_to(root) if p.is_relative_to(root) else p.name).encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


# ---------------------------------------------------------------------------------------------
# per-run metrics
# ---------------------------------------------------------------------------------------------
def impact_index(P: np.ndarray, threshold: float) -> int | None:
    """Index of the first valid (finite) reading above ``threshold``; None if there is none."""
    P = np.asarray(P, dtype=float)
    hit = np.flatnonzero(np.isfinite(P) & (P > threshold))
    return int(hit[0]) if hit.size else None


def first_peak_index(phi: np.ndarray, start: int = 0, drop: float = 0.1,
                     min_fraction: float = 0.2) -> int | None:
    """Index of the first force peak at or after ``start``.

    A peak is the running maximum M of Phi (from ``start``) at the first sample where Phi
    has fallen to (1 - drop) M or below, with M >= min_fraction * max(Phi[start:]). When the
    force never drops that far the first peak is the overall maximum after ``start``.
    So Phi[first] <= max(Phi) always holds. NaN samples are ignored.
    """
    phi = np.asarray(phi, dtype=float)[start:]
    finite = np.isfinite(phi)
    if not finite.any():
        return None
    x = np.where(finite, phi, -np.inf)
    gmax = float(x.max())
    run_max = np.maximum.accumulate(x)
    ok = finite & (run_max >= min_fraction * gmax) & (run_max > 0) & (x <= (1.0 - drop) * run_max)
    hits = np.flatnonzero(ok)
    if hits.size:
        k = int(hits[0])
        return start + int(np.argmax(x[: k + 1]))
    return start + int(np.argmax(x))


def _nan_argmax(a: np.ndarray):
    a = np.asarray(a, dtype=float)
    if not np.isfinite(a).any():
        return None
    return int(np.nanargmax(a))


def common_grid(T_last: float, dT: float) -> np.ndarray:
    """Common non-dimensional time grid 0, dT, 2 dT, ... <= T_last (rounded, so the grids of
    different runs share their points exactly)."""
    n = int(math.floor(T_last / dT + 1e-9)) + 1
    return np.round(np.arange(n) * dT, 10)


def on_grid(T: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Linear interpolation onto ``grid``; NaN outside the record and next to NaN samples."""
    T = np.asarray(T, dtype=float)
    values = np.asarray(values, dtype=float)
    out = np.interp(grid, T, values, left=np.nan, right=np.nan)
    out[(grid < T[0] - 1e-12) | (grid > T[-1] + 1e-12)] = np.nan
    return out


#: Per-run (tau-independent) quantities copied from the run file's attributes.
RUN_ATTRS = {
    "t_end": ("1", "end time of the run T_end (non-dimensional, see the t_end rule)"),
    "wall_time_s": ("s", "wall-clock time of the simulation"),
    "n_fluid": ("1", "number of fluid particles"),
    "n_steps": ("1", "number of time steps"),
    "dt_mean": ("s", "mean time step"),
    "mach_max": ("1", "largest Mach number |v|/c0 seen"),
    "c0": ("m s-1", "speed of sound"),
    "x_wall": ("m", "x of the downstream wall face from the upstream wall face"),
}


def _select_tau(ds: xr.Dataset, tau: float | None) -> tuple[xr.Dataset, float]:
    if "tau" in ds.dims:
        if tau is None:
            if ds.sizes["tau"] != 1:
                raise ValueError("the filtered file holds several tau: pass tau")
            ds = ds.isel(tau=0)
        else:
            ds = ds.sel(tau=tau, method="nearest")
    elif tau is None:
        tau = float(ds.attrs.get("tau", np.nan))
    tau = float(ds["tau"]) if "tau" in ds.coords else float(tau)
    return ds, tau


def run_metrics(ds: xr.Dataset, *, tau: float | None = None, coords: Mapping[str, Any] | None = None,
                raw: xr.Dataset | None = None, impact_sensor: str = "P1", impact_threshold: float = 0.1,
                first_peak_drop: float = 0.1, first_peak_min_fraction: float = 0.2,
                dT: float = 0.005) -> xr.Dataset:
    """Metrics of one filtered run at one tau (contracts.md "Filtered file").

    The impact time T_impact is the first *valid raw* reading of ``impact_sensor`` above
    ``impact_threshold``, taken from ``raw`` (the run file, or any dataset with its ``P`` and
    ``T``), so it does not depend on tau (the filter spreads a reading up to 3 tau back in
    time). Without ``raw`` the filtered P is used. The first force peak is searched from
    T_impact on; all peaks are those of the filtered signals.

    Returns a Dataset with scalar coordinates ``coords`` (the swept values) and ``tau``, and
    variables Phi_max, T_Phi_max, Phi_first_peak, T_first_peak, T_impact, P_max(sensor),
    T_P_max(sensor), P_corner_max, Y_P_corner_max, T_P_corner_max, the per-run quantities of
    :data:`RUN_ATTRS`, and Phi(T), P(sensor, T) on the common grid of step ``dT``.
    """
    ds, tau = _select_tau(ds, tau)
    T = np.asarray(ds["T"].values, dtype=float)
    phi = np.asarray(ds["Phi"].values, dtype=float)
    P = ds["P"].transpose("sensor", "time")
    sensors = [str(s) for s in P["sensor"].values]
    if impact_sensor not in sensors:
        raise ValueError(f"impact sensor {impact_sensor!r} is not in the file's sensors {sensors}")
    Pv = np.asarray(P.values, dtype=float)

    nan = float("nan")
    if raw is not None:
        T_raw = np.asarray(raw["T"].values, dtype=float)
        P_raw = np.asarray(raw["P"].sel(sensor=impact_sensor).values, dtype=float)
        j = impact_index(P_raw, impact_threshold)
        i_imp = None if j is None else min(int(np.searchsorted(T, T_raw[j] - 1e-12)), T.size - 1)
        T_imp = nan if j is None else float(T_raw[j])
    else:
        i_imp = impact_index(Pv[sensors.index(impact_sensor)], impact_threshold)
        T_imp = nan if i_imp is None else float(T[i_imp])
    i_max = _nan_argmax(phi)
    i_first = first_peak_index(phi, i_imp, first_peak_drop, first_peak_min_fraction) \
        if i_imp is not None else None

    def at(arr, i):
        return float(arr[i]) if i is not None else nan

    p_max = np.full(len(sensors), nan)
    t_p_max = np.full(len(sensors), nan)
    for k in range(len(sensors)):
        i = _nan_argmax(Pv[k])
        p_max[k], t_p_max[k] = at(Pv[k], i), at(T, i)

    corner, y_corner, t_corner = nan, nan, nan
    if "P_wall" in ds:
        Pw = np.asarray(ds["P_wall"].transpose("y_wall", "time").values, dtype=float)
        if np.isfinite(Pw).any():
            iy, it = np.unravel_index(int(np.nanargmax(Pw)), Pw.shape)
            corner = float(Pw[iy, it])
            Yw = ds["Y_wall"].values if "Y_wall" in ds.coords else ds["y_wall"].values / float(
                ds.attrs["column_height"])
            y_corner, t_corner = float(Yw[iy]), float(T[it])

    grid = common_grid(float(T[-1]), dT)
    out = xr.Dataset(coords={"sensor": ("sensor", sensors), "T": ("T", grid)})
    if "Y" in ds.coords:
        out = out.assign_coords(Y=("sensor", np.asarray(ds["Y"].values, dtype=float)))

    def scalar(name, value, units, long_name):
        out[name] = xr.DataArray(value, attrs={"units": units, "long_name": long_name})

    scalar("Phi_max", at(phi, i_max), "1", "largest filtered total force Phi = 2F/(rho0 g H^2) on the "
           "downstream wall")
    scalar("T_Phi_max", at(T, i_max), "1", "time T of Phi_max")
    scalar("Phi_first_peak", at(phi, i_first), "1", "first peak of the filtered force Phi after impact")
    scalar("T_first_peak", at(T, i_first), "1", "time T of Phi_first_peak")
    scalar("T_impact", T_imp, "1", f"time T of the first valid {'raw' if raw is not None else 'filtered'} "
           f"{impact_sensor} reading above P = {impact_threshold:g} (surge impact)")
    out["P_max"] = xr.DataArray(p_max, dims="sensor", attrs={
        "units": "1", "long_name": "largest filtered sensor pressure P = p/(rho0 g H)"})
    out["T_P_max"] = xr.DataArray(t_p_max, dims="sensor", attrs={"units": "1",
                                                                 "long_name": "time T of P_max"})
    scalar("P_corner_max", corner, "1", "largest filtered pressure P on the downstream-wall sensor array "
           "(found in the corner right after impact)")
    scalar("Y_P_corner_max", y_corner, "1", "height Y = y/H of P_corner_max")
    scalar("T_P_corner_max", t_corner, "1", "time T of P_corner_max")
    for name, (units, long_name) in RUN_ATTRS.items():
        val = ds.attrs.get(name, nan)
        try:
            val = float(val)
        except (TypeError, ValueError):
            val = nan
        scalar(name, val, units, long_name)
    out["Phi"] = xr.DataArray(on_grid(T, phi, grid), dims="T", attrs={
        "units": "1", "long_name": "filtered total force Phi on the downstream wall (NaN past the run's "
        "end)"})
    out["P"] = xr.DataArray(np.stack([on_grid(T, Pv[k], grid) for k in range(len(sensors))]),
                            dims=("sensor", "T"), attrs={
        "units": "1", "long_name": "filtered sensor pressure P (NaN where invalid or past the run's end)"})
    out["T"].attrs.update(units="1", long_name="non-dimensional time T = t sqrt(g/H)")
    scalars = {"tau": float(tau), **{k: v for k, v in (coords or {}).items()}}
    out = out.assign_coords({k: v for k, v in scalars.items()})
    out.attrs = {k: v for k, v in ds.attrs.items() if isinstance(v, (str, int, float, np.number))}
    out.attrs.update(impact_sensor=impact_sensor, impact_threshold=float(impact_threshold),
                     first_peak_drop=float(first_peak_drop),
                     first_peak_min_fraction=float(first_peak_min_fraction), dT=float(dT))
    return out


# ---------------------------------------------------------------------------------------------
# grid convergence
# ---------------------------------------------------------------------------------------------
def grid_convergence(h: Sequence[float], f: Sequence[float], safety: float = 1.25,
                     max_iter: int = 100) -> dict[str, float]:
    """Observed order, Richardson extrapolation and fine-grid GCI of the three finest grids.

    Celik et al. (2008, J. Fluids Eng. 130, 078001) procedure for possibly non-constant refinement
    ratios: h1 < h2 < h3, r21 = h2/h1, r32 = h3/h2, e21 = f2 - f1, e32 = f3 - f2,
    p = |ln|e32/e21| + q(p)| / ln r21 with q(p) = ln((r21^p - s)/(r32^p - s)), s = sign(e32/e21);
    f_ext = (r21^p f1 - f2)/(r21^p - 1); GCI_fine = Fs |(f1 - f2)/f1| / (r21^p - 1).
    Returns NaNs (and ``oscillatory`` = 1 for s < 0) where it does not apply.
    """
    nan = float("nan")
    res = {"order": nan, "extrapolated": nan, "gci_fine": nan, "oscillatory": nan}
    pts = sorted((float(a), float(b)) for a, b in zip(h, f) if np.isfinite(a) and np.isfinite(b))
    if len(pts) < 3:
        return res
    (h1, f1), (h2, f2), (h3, f3) = pts[:3]
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    if r21 <= 1 or r32 <= 1 or e21 == 0 or e32 == 0:
        return res
    s = float(np.sign(e32 / e21))
    res["oscillatory"] = float(s < 0)
    p = abs(math.log(abs(e32 / e21))) / math.log(r21)
    for _ in range(max_iter):
        try:
            q = math.log((r21 ** p - s) / (r32 ** p - s))
        except (ValueError, ZeroDivisionError):
            return res
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-10:
            p = p_new
            break
        p = p_new
    if not math.isfinite(p) or p <= 0:
        return res
    rp = r21 ** p
    res["order"] = p
    res["extrapolated"] = (rp * f1 - f2) / (rp - 1)
    res["gci_fine"] = safety * abs((f1 - f2) / f1) / (rp - 1) if f1 != 0 else nan
    return res


CONVERGENCE_VARIABLES = ("Phi_max", "Phi_first_peak", "P_corner_max")


def add_convergence(study: xr.Dataset, variables: Sequence[str] = CONVERGENCE_VARIABLES) -> xr.Dataset:
    """Add ``<var>_order``, ``<var>_extrapolated``, ``<var>_gci`` (over dx) when >= 3 dx are swept."""
    if study.sizes.get("dx", 0) < 3:
        return study
    for var in variables:
        if var not in study:
            continue
        da = study[var]
        others = [d for d in da.dims if d != "dx"]
        stacked = da.transpose("dx", *others).values.reshape(da.sizes["dx"], -1)
        h = study["dx"].values
        out = {k: np.full(stacked.shape[1], np.nan) for k in ("order", "extrapolated", "gci_fine")}
        for j in range(stacked.shape[1]):
            r = grid_convergence(h, stacked[:, j])
            for k in out:
                out[k][j] = r[k]
        shape = [da.sizes[d] for d in others]
        u = da.attrs.get("units", "1")
        study[f"{var}_order"] = (others, out["order"].reshape(shape), {
            "units": "1", "long_name": f"observed order of convergence of {var} in dx (three finest dx, "
            "Celik et al. 2008)"})
        study[f"{var}_extrapolated"] = (others, out["extrapolated"].reshape(shape), {
            "units": u, "long_name": f"Richardson extrapolation of {var} to dx -> 0"})
        study[f"{var}_gci"] = (others, out["gci_fine"].reshape(shape), {
            "units": "1", "long_name": f"grid convergence index of {var} on the finest dx (relative, "
            "safety factor 1.25)"})
    return study


# ---------------------------------------------------------------------------------------------
# aggregation
# ---------------------------------------------------------------------------------------------
#: Run-file attributes that describe one run only (never global attributes of study.nc).
PER_RUN_ATTRS = ("h", "tank_length", "dt_min", "dt_max", "n_boundary", "particle_steps_per_s",
                 "numba_threads", "config_yaml", "filter_taus", "filter_taus_T")

COORD_ATTRS = {
    "dx": {"units": "m", "long_name": "initial particle spacing"},
    "wall_distance": {"units": "m", "long_name": "distance from the water column to the downstream wall"},
    "tau": {"units": "s", "long_name": "smoothing time period of the time filter, paper eq. (8)"},
    "sensor": {"long_name": "pressure sensor on the downstream wall"},
    "Y": {"units": "1", "long_name": "sensor height Y = y/H"},
    "T": {"units": "1", "long_name": "non-dimensional time T = t sqrt(g/H)"},
}


def aggregate(metrics: Sequence[xr.Dataset], run_dims: Sequence[str]) -> xr.Dataset:
    """Combine per-(run, tau) metric datasets into the study dataset.

    Dims: ``run_dims`` (dx, wall_distance, other swept case keys) + ``tau`` + ``sensor`` + ``T``
    (the union of the runs' grids; NaN past a run's end). Per-run quantities (:data:`RUN_ATTRS`)
    have no tau dim. Global attributes common to all inputs are kept
    (``combine_attrs="drop_conflicts"``).
    """
    if not metrics:
        raise ValueError("no metrics to aggregate")
    dims = [*run_dims, "tau"]
    values = {d: np.unique([float(m[d]) for m in metrics]) for d in dims}
    longest = max(metrics, key=lambda m: m.sizes["T"])
    grid = longest["T"].values
    sensors = metrics[0]["sensor"].values
    coords: dict[str, Any] = {d: (d, values[d], COORD_ATTRS.get(d, {"long_name": f"swept case key {d}"}))
                              for d in dims}
    coords["sensor"] = ("sensor", sensors, COORD_ATTRS["sensor"])
    if "Y" in metrics[0].coords:
        coords["Y"] = ("sensor", metrics[0]["Y"].values, COORD_ATTRS["Y"])
    coords["T"] = ("T", grid, COORD_ATTRS["T"])
    arrays: dict[str, tuple[list[str], np.ndarray, dict]] = {}
    for name, var in metrics[0].data_vars.items():
        own = list(var.dims)
        sweep_dims = list(run_dims) if name in RUN_ATTRS else dims
        vd = [d for d in own if d == "sensor"] + sweep_dims + [d for d in own if d == "T"]
        shape = [len(sensors) if d == "sensor" else len(grid) if d == "T" else len(values[d]) for d in vd]
        arrays[name] = (vd, np.full(shape, np.nan), dict(var.attrs))
    filled = np.zeros([len(values[d]) for d in dims], dtype=bool)
    for m in metrics:
        if list(m["sensor"].values) != list(sensors):
            raise ValueError("all runs must have the same sensors")
        idx = {d: int(np.searchsorted(values[d], float(m[d]))) for d in dims}
        if filled[tuple(idx[d] for d in dims)]:
            raise ValueError(f"duplicate metrics for {({d: float(m[d]) for d in dims})}")
        filled[tuple(idx[d] for d in dims)] = True
        nT = m.sizes["T"]
        if not np.array_equal(m["T"].values, grid[:nT]):
            raise ValueError("the runs' T grids differ (different metrics.dT?)")
        for name, (vd, arr, _) in arrays.items():
            src = m[name]
            key = []
            for d in vd:
                if d == "sensor":
                    key.append(slice(None))
                elif d == "T":
                    key.append(slice(0, nT))
                else:
                    key.append(idx[d])
            src_dims = [d for d in vd if d in ("sensor", "T")]
            arr[tuple(key)] = src.transpose(*src_dims).values if src_dims else float(src)
    out = xr.Dataset({k: (vd, arr, attrs) for k, (vd, arr, attrs) in arrays.items()}, coords=coords)
    # global attributes: those equal in all inputs (drop_conflicts)
    attrs = dict(metrics[0].attrs)
    for m in metrics[1:]:
        for k in list(attrs):
            if k not in m.attrs or not _same(attrs[k], m.attrs[k]):
                del attrs[k]
    for k in [*run_dims, "t_end", *RUN_ATTRS, *PER_RUN_ATTRS]:
        attrs.pop(k, None)
        attrs.pop(f"{k}_units", None)
    attrs.update({
        "Conventions": "CF-1.8",
        "title": "dambreak-sph parameter study: pressure and force on the downstream wall",
        "source": "dambreak-sph 2-D WCSPH solver, Snakemake workflow (solver.study.aggregate)",
        "references": "P. Jancik, P. Safarik, T. Hyhlik: Evaluation of pressure and force after dam break "
                      "using weakly compressible SPH; Lobovsky et al. (2014), J. Fluids Struct. 48",
        "sweep_dims": " ".join(dims),
        "comment": "non-dimensional: T = t sqrt(g/H), Y = y/H, P = p/(rho0 g H), Phi = 2F/(rho0 g H^2); "
                   "NaN in Phi/P(T) past a run's end",
    })
    out.attrs = attrs
    if "column_height" in attrs and "g" in attrs:  # H not swept: tau in units of sqrt(H/g) too
        out = out.assign_coords(tau_T=("tau", values["tau"] * math.sqrt(float(attrs["g"]) / float(
            attrs["column_height"])), {"units": "1", "long_name": "non-dimensional filter period "
                                                                   "tau sqrt(g/H)"}))
    return add_convergence(out)


def _same(a, b) -> bool:
    try:
        return bool(np.all(a == b))
    except Exception:  # noqa: BLE001
        return False


def write_dataset(ds: xr.Dataset, path) -> Path:
    """Atomic netCDF4 write (temporary file in the same folder, then os.replace)."""
    from solver.io import write_dataset as _write

    return _write(ds, path)


def open_dataset(path, variables: Sequence[str] | None = None) -> xr.Dataset:
    """Open a netCDF file into memory (only ``variables`` and the coordinates, if given)."""
    with xr.open_dataset(path, engine=ENGINE) as ds:
        return (ds[list(variables)] if variables is not None else ds).load()


# ---------------------------------------------------------------------------------------------
# validation against Lobovsky et al. (2014) (target `snakemake validation`,
# workflow/rules/validation.smk)
# ---------------------------------------------------------------------------------------------
#: The Lobovsky et al. (2014) case of the validation runs (equal to the solver defaults): column
#: 0.6 x 0.3 m, wall 1.01 m from the column, T_end = 8 (the experiment's record ends at
#: T = 7.15) and the paper's snapshot times (Figs. 5-9). It overrides the study's base case
#: ``case``; ``validation.case`` overrides it.
LOBOVSKY_CASE = {"column_length": 0.6, "column_height": 0.3, "wall_distance": 1.01, "t_end": 8.0,
                 "snapshot_T": [2.48, 2.8, 4.6, 5.75, 6.5]}
#: Folder of the validation outputs.
VALIDATION_DIR = "results/validation"


@dataclass
class Validation:
    """The validation runs: dx id -> flat resolved case, and where each run file comes from.

    The case of each run is ``{**config.case, **LOBOVSKY_CASE, **config.validation.case,
    "dx": dx}``. When the study (``study``) has a run with exactly this resolved case (e.g. the
    default study's ``dx~0.012/wall_distance~1.01``), the validation reads that run file
    (``results/runs/<run>/run.nc``) instead of simulating again; otherwise it simulates into
    ``results/validation/runs/dx~<dx>/run.nc`` (rule validation_simulate).
    """

    taus: list[float]
    figure_tau: float
    cases: dict[str, dict] = field(default_factory=dict)        # dx id -> flat resolved case
    study_runs: dict[str, str | None] = field(default_factory=dict)  # dx id -> reused study run id

    @classmethod
    def from_config(cls, config: Mapping, study: "Study | None" = None, check_cases: bool = True) -> "Validation":
        cfg = dict(config.get("validation") or {})
        dxs = [float(v) for v in cfg.get("dx", VALIDATION_DEFAULTS["dx"])]
        taus = [float(t) for t in cfg.get("tau", VALIDATION_DEFAULTS["tau"])]
        ftau = cfg.get("figure_tau")
        if ftau is None:
            ftau = taus[0]
        elif not any(math.isclose(float(ftau), t, rel_tol=1e-9) for t in taus):
            raise StudyConfigError(f"config key 'validation.figure_tau' = {ftau} must be one of "
                                   f"validation.tau {taus}")
        out = cls(taus=taus, figure_tau=float(ftau))
        base = {**dict(config.get("case") or {}), **copy.deepcopy(LOBOVSKY_CASE), **dict(cfg.get("case") or {})}
        for dx in dxs:
            vid = format_value(dx)
            if vid in out.cases:
                raise StudyConfigError(f"config key 'validation.dx' names dx~{vid} twice")
            case = {**base, "dx": dx}
            if check_cases:
                case = resolve_case(case, where=f"validation dx~{vid}")
            out.cases[vid] = case
            out.study_runs[vid] = _matching_study_run(case, study) if check_cases else None
        return out

    @property
    def dx_ids(self) -> list[str]:
        return list(self.cases)

    def dx_value(self, vid: str) -> float:
        return float(self.cases[vid]["dx"])

    @property
    def tau_ids(self) -> list[str]:
        return [format_value(t) for t in self.taus]

    @property
    def own_ids(self) -> list[str]:
        """dx ids simulated by the validation itself (no study run with the same case)."""
        return [v for v in self.cases if self.study_runs[v] is None]

    def run_file(self, vid: str) -> str:
        rid = self.study_runs[vid]
        return f"results/runs/{rid}/run.nc" if rid is not None else f"{VALIDATION_DIR}/runs/dx~{vid}/run.nc"

    def nested_case(self, vid: str) -> dict:
        return nested_case(self.cases[vid])

    def snapshot_T(self) -> list[float]:
        """The snapshot times T of every validation run (the solver keeps those <= t_end, sorted);
        the same for all dx (only dx differs between the runs)."""
        times = []
        for case in self.cases.values():
            t = sorted(float(v) for v in case.get("snapshot_T", LOBOVSKY_CASE["snapshot_T"])
                       if float(v) <= float(case.get("t_end", 8.0)))
            if times and t != times:
                raise StudyConfigError("the validation runs must share snapshot_T and t_end")
            times = t
        return times

    def snapshot_names(self) -> list[str]:
        """File names of the snapshot figures (paper Figs. 5-9): snapshot_<i>_T<T>.png."""
        return [f"snapshot_{i}_T{format_value(t)}.png" for i, t in enumerate(self.snapshot_T())]


def _matching_study_run(case: Mapping, study: "Study | None") -> str | None:
    """The study's run id with exactly this resolved flat case, else None."""
    if study is None:
        return None
    try:
        rid = run_id(case, study.run_dims)
    except KeyError:
        return None
    return rid if rid in study.runs and study.runs[rid] == dict(case) else None


#: Variables of a :func:`solver.validation.validate` table in the summary and the CSV, in order.
#: (source, sensor) variables get the columns ``<name>_sim`` and ``<name>_exp``.
VALIDATION_SUMMARY_VARIABLES = (
    "impact_T", "first_peak_P", "first_peak_T", "max_P", "max_T", "second_rise_T", "plateau_P",
    "second_max_P", "second_max_T", "rms_difference", "impact_T_difference", "first_peak_rel_error",
    "max_P_rel_error", "max_P_in_band", "table2_median", "table2_p2_5", "table2_p97_5")
#: Per-run facts (run-file attributes) in the summary, over dx.
VALIDATION_RUN_FACTS = {
    "dx_eff": ("m", "particle spacing actually used (H/dx an integer)"),
    "n_fluid": ("1", "number of fluid particles"),
    "t_end": ("1", "end time of the run T_end (non-dimensional)"),
    "wall_time_s": ("s", "wall-clock time of the simulation (time-stepping loop)"),
    "mach_max": ("1", "largest Mach number |v|/c0 seen"),
}


def validation_summary(tables: Sequence[xr.Dataset], dx: Sequence[float],
                       run_attrs: Sequence[Mapping] | None = None) -> xr.Dataset:
    """Resolution sensitivity of the validation: one :func:`solver.validation.validate` table per
    (dx, tau) -> one Dataset over ``dx`` (ascending), ``tau`` (ascending), ``source`` (sim, exp)
    and ``sensor``.

    ``tables[k]`` belongs to ``dx[k]`` (its tau is the table's ``tau`` attribute);
    ``run_attrs[k]`` (optional) are the run file's attributes (the filtered file's ``attrs``), from
    which :data:`VALIDATION_RUN_FACTS` are taken (over ``dx``). Each (dx, tau) must appear once.
    The experiment's values (source = exp) and the Table-2 statistics repeat over dx and tau.
    """
    if not tables:
        raise ValueError("no validation tables to summarise")
    if len(dx) != len(tables) or (run_attrs is not None and len(run_attrs) != len(tables)):
        raise ValueError("tables, dx (and run_attrs) must have the same length")
    taus = [float(t.attrs["tau"]) for t in tables]
    dxs = np.unique(np.asarray(dx, dtype=float))
    tau_values = np.unique(np.asarray(taus, dtype=float))
    first = tables[0]
    sensors = [str(s) for s in first["sensor"].values]
    sources = [str(s) for s in first["source"].values]
    names = [n for n in VALIDATION_SUMMARY_VARIABLES if n in first.data_vars]
    arrays = {}
    for n in names:
        dims = first[n].dims
        shape = [dxs.size, tau_values.size, *(first.sizes[d] for d in dims)]
        arrays[n] = np.full(shape, np.nan)
    seen = np.zeros((dxs.size, tau_values.size), dtype=bool)
    for t, d, tau in zip(tables, dx, taus):
        i, j = int(np.searchsorted(dxs, float(d))), int(np.searchsorted(tau_values, tau))
        if seen[i, j]:
            raise ValueError(f"two validation tables for dx = {float(d):g} m, tau = {tau:g} s")
        seen[i, j] = True
        if [str(s) for s in t["sensor"].values] != sensors:
            raise ValueError("all validation tables must have the same sensors")
        for n in names:
            arrays[n][i, j] = np.asarray(t[n].transpose(*first[n].dims).values, dtype=float)
    coords = {
        "dx": ("dx", dxs, COORD_ATTRS["dx"]),
        "tau": ("tau", tau_values, COORD_ATTRS["tau"]),
        "source": ("source", sources, dict(first["source"].attrs)),
        "sensor": ("sensor", sensors, COORD_ATTRS["sensor"]),
    }
    if "Y" in first.coords:
        coords["Y"] = ("sensor", np.asarray(first["Y"].values, dtype=float), dict(first["Y"].attrs))
    out = xr.Dataset(coords=coords)
    for n in names:
        attrs = dict(first[n].attrs)
        if n == "max_P_in_band":  # float: 1 yes, 0 no, NaN where no table
            attrs["comment"] = "1: within the band, 0: outside, NaN: no table for this (dx, tau)"
        out[n] = (["dx", "tau", *first[n].dims], arrays[n], attrs)
    tau_T = np.full(tau_values.size, np.nan)
    for t, tau in zip(tables, taus):
        tau_T[int(np.searchsorted(tau_values, tau))] = float(t.attrs.get("tau_T", np.nan))
    out = out.assign_coords(tau_T=("tau", tau_T, {"units": "1", "long_name": "non-dimensional filter "
                                                                              "period tau sqrt(g/H)"}))
    if run_attrs is not None:
        for n, (units, long_name) in VALIDATION_RUN_FACTS.items():
            vals = np.full(dxs.size, np.nan)
            for a, d in zip(run_attrs, dx):
                try:
                    vals[int(np.searchsorted(dxs, float(d)))] = float(a.get(n, np.nan))
                except (TypeError, ValueError):
                    pass
            out[n] = ("dx", vals, {"units": units, "long_name": long_name})
    out.attrs = {
        "Conventions": "CF-1.8",
        "title": "dambreak-sph validation against Lobovsky et al. (2014): sensitivity to the resolution",
        "experiment": str(first.attrs.get("experiment", "")),
        "comment": "metrics of solver.validation.validate per (dx, tau); source = exp repeats the "
                   "experiment's values (single run 'peak event 5'; Table 2: 100 runs) for every (dx, tau); "
                   "non-dimensional T = t sqrt(g/H), P = p/(rho0 g H)",
    }
    for k in ("impact_threshold", "first_peak_window", "rise_rel_margin", "rise_min_margin", "T_end_common"):
        if k in first.attrs:
            out.attrs[k] = first.attrs[k]
    for k in ("plateau", "rms_window"):
        if k in first.attrs:
            out.attrs[k] = np.asarray(first.attrs[k], dtype=float)
    warnings = [f"dx = {float(d):g} m, tau = {tau:g} s: {t.attrs['warnings']}"
                for t, d, tau in zip(tables, dx, taus) if t.attrs.get("warnings")]
    out.attrs["warnings"] = "; ".join(warnings)
    return out


def validation_summary_csv(summary: xr.Dataset, path) -> Path:
    """Write a :func:`validation_summary` as CSV: one row per dx x tau x sensor (dx descending,
    coarse to fine), columns ``dx``, ``tau``, ``tau_T``, ``sensor``, ``Y``, the run facts, then
    every (source, sensor) variable as ``<name>_sim``, ``<name>_exp`` and every per-sensor
    variable. Floats with 6 significant digits, ``max_P_in_band_*`` as 0/1. Written atomically."""
    import csv

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = ["dx", "tau", "tau_T", "sensor", "Y"]
    facts = [n for n in VALIDATION_RUN_FACTS if n in summary]
    header += facts
    cols = []
    for n in VALIDATION_SUMMARY_VARIABLES:
        if n not in summary:
            continue
        if "source" in summary[n].dims:
            cols += [(n, str(s)) for s in summary["source"].values]
        else:
            cols.append((n, None))
    header += [f"{n}_{s}" if s else n for n, s in cols]

    def cell(v, integer=False):
        v = float(v)
        if math.isnan(v):
            return "nan"
        return str(int(round(v))) if integer else f"{v:.6g}"

    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for dx in summary["dx"].values[::-1]:
            for tau in summary["tau"].values:
                row_ds = summary.sel(dx=dx, tau=tau)
                for s in summary["sensor"].values:
                    r = row_ds.sel(sensor=s)
                    row = [cell(dx), cell(tau), cell(r["tau_T"]), str(s),
                           cell(r["Y"]) if "Y" in r.coords else "nan"]
                    row += [cell(r[n]) for n in facts]
                    for n, src in cols:
                        v = r[n].sel(source=src) if src else r[n]
                        row.append(cell(v, integer=n == "max_P_in_band"))
                    w.writerow(row)
    os.replace(tmp, path)
    return path
