"""The expanded sweep: run ids, flat cases, the t_end rule, the validation runs.

Study configuration (``config/config.yaml``; keys and defaults in the workflow's schema, generated
from :data:`solver.config.PARAMETERS` by :mod:`solver.study.schema`):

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
``close_wall_rule``, ``sweep_subsets``
    what the product leaves out: a close wall at the dx that do not resolve its gap, the extra
    values of a secondary key outside their subset (:mod:`solver.study.sparse`).

Depends on :mod:`solver.config` only (no simulation, no post-processing imports).
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from ..config import PARAMETERS, Case, ConfigError
from ..parameters import LOBOVSKY_CASE, LOBOVSKY_GEOMETRY
from .check import StudyConfigError
from .schema_base import REQUIRED_SWEEP
from .sparse import Rules, resolved_gap

#: Order of the run dimensions in directory names and in study.nc (others follow, sorted).
LEADING_RUN_DIMS = ("dx", "wall_distance")
#: The run dimension of an ensemble (config ``ensemble.members`` > 1), last in run ids.
MEMBER_DIM = "member"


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


def t_end_for(
    wall_distance: float,
    column_height: float,
    t_end_ref: float = 8.0,
    reference_distance: float = 1.01,
    front_speed: float = math.sqrt(2.0),
) -> float:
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
    runs: dict[str, dict] = field(default_factory=dict)  # run id -> flat case (resolved)
    run_values: dict[str, dict] = field(default_factory=dict)  # run id -> swept values
    rules: Rules = field(default_factory=Rules)  # what the product leaves out (solver.study.sparse)
    #: the combinations the rules leave out: {"reason": NOT_RUN entry, dim: value ...} (members apart)
    not_run: list[dict] = field(default_factory=list)

    @classmethod
    def from_config(
        cls, config: Mapping, check_cases: bool = True, wall_distances=None, base_only: bool = False
    ) -> "Study":
        """The expanded sweep of ``config``; ``wall_distances``: expand at these distances instead of
        sweep.wall_distance (the refinement's candidates) and ``base_only``: only the base values of
        the sparse keys (sweep_subsets)."""
        cfg = dict(config)
        sweep = dict(cfg["sweep"])
        base = dict(cfg.get("case") or {})
        others = sorted(k for k in sweep if k not in REQUIRED_SWEEP)
        members = int((cfg.get("ensemble") or {}).get("members", 1))
        case_dims = [*LEADING_RUN_DIMS, *others]
        run_dims = case_dims + ([MEMBER_DIM] if members > 1 else [])
        params = PARAMETERS
        taus = [float(t) for t in sweep["tau"]]
        if members > 1:
            _check_ensemble(base, sweep, members)
        study = cls(config=cfg, run_dims=run_dims, taus=taus, rules=Rules.from_config(cfg))
        lists = {**sweep, **({"wall_distance": list(wall_distances)} if wall_distances is not None else {})}
        seen: dict[str, str] = {}
        left_out: dict[tuple, str] = {}
        ens_dx = ensemble_dx(cfg)
        for combo in itertools.product(*(lists[d] for d in case_dims), range(members)):
            values = {d: _canonical(params[d], v) for d, v in zip(case_dims, combo)}
            if (
                combo[-1] > 0
                and ens_dx is not None
                and not any(math.isclose(values["dx"], float(d), rel_tol=1e-9) for d in ens_dx)
            ):
                continue  # members > 0 only at the ensemble's dx
            case = {**base, **values}
            if base_only and not study.rules.is_base(values):
                continue
            why = study.rules.why_not(values, case)
            if why is not None:
                left_out.setdefault(tuple(values.items()), why)
                continue
            if members > 1:  # member k: the same case with seed k (its own initial jitter)
                values[MEMBER_DIM] = int(combo[-1])
                case["seed"] = int(combo[-1])
            rule = cfg.get("t_end_rule") or {}
            if "t_end" not in sweep and rule.get("enabled", True):
                h = float(case.get("column_height", params["column_height"].default))
                case["t_end"] = t_end_for(
                    values["wall_distance"],
                    h,
                    float(case.get("t_end", params["t_end"].default)),
                    float(rule.get("reference_distance", 1.01)),
                    float(rule.get("front_speed", math.sqrt(2.0))),
                )
            rid = study.id_of(values)
            if rid in seen:
                raise StudyConfigError(f"sweep values {values} and {seen[rid]} give the same run directory '{rid}'")
            seen[rid] = str(values)
            if check_cases:
                case = resolve_case(case, where=rid)
            study.runs[rid] = case
            study.run_values[rid] = values
        study.not_run = [{"reason": why, **dict(k)} for k, why in left_out.items()]
        if wall_distances is None:
            _check_every_distance_runs(study, lists["wall_distance"])
        for key in ("figures", "answer"):
            ftau = (cfg.get(key) or {}).get("tau")
            if ftau is not None and not any(math.isclose(float(ftau), t, rel_tol=1e-9) for t in taus):
                raise StudyConfigError(f"config key '{key}.tau' = {ftau} must be one of sweep.tau {taus}")
        if ens_dx is not None and members > 1:
            for d in ens_dx:
                if not any(math.isclose(float(d), float(v), rel_tol=1e-9) for v in sweep["dx"]):
                    raise StudyConfigError(
                        f"config key 'ensemble.dx' = {d} must be one of sweep.dx {sweep['dx']} "
                        "(or 'finest': the smallest sweep.dx; null: every dx)"
                    )
        return study

    def id_of(self, values: Mapping) -> str:
        """The run directory of the swept ``values`` (a sparse key named only away from its base)."""
        return run_id(values, self.rules.id_dims(values, self.run_dims))

    def is_base(self, rid: str) -> bool:
        """Whether run ``rid`` has every sparse key (sweep_subsets) at its base value."""
        return self.rules.is_base(self.run_values[rid])

    # -- names ---------------------------------------------------------------------------------
    @property
    def run_ids(self) -> list[str]:
        return list(self.runs)

    @property
    def tau_ids(self) -> list[str]:
        return [format_value(t) for t in self.taus]

    def lobovsky_members(self) -> dict[str, list[str]]:
        """dx id -> run ids of the ensemble members of the Lobovsky case (its geometry,
        solver.parameters.LOBOVSKY_GEOMETRY), where at least 2 members ran (target ensemble_validation)."""
        out: dict[str, list[str]] = {}
        for rid, case in self.runs.items():
            if MEMBER_DIM not in self.run_values[rid]:
                continue
            if all(math.isclose(float(case[k]), float(LOBOVSKY_CASE[k]), rel_tol=1e-9) for k in LOBOVSKY_GEOMETRY):
                out.setdefault(format_value(case["dx"]), []).append(rid)
        return {d: r for d, r in out.items() if len(r) >= 2}

    @property
    def answer_tau(self) -> float:
        """config answer.tau, else the figures' tau (:attr:`figure_tau`)."""
        t = (self.config.get("answer") or {}).get("tau")
        return float(t) if t is not None else self.figure_tau

    @property
    def figure_tau(self) -> float:
        t = (self.config.get("figures") or {}).get("tau")
        if t is None:
            t = float(np.sort(self.taus)[(len(self.taus) - 1) // 2])
        return float(t)

    def group_of(self, rid: str) -> str:
        """Run id without its wall_distance part (one pressure-map figure per group; an ensemble's
        figure shows member 0)."""
        vals = self.run_values[rid]
        dims = self.rules.id_dims(vals, self.run_dims)
        return run_id(vals, [d for d in dims if d not in ("wall_distance", MEMBER_DIM)])

    @property
    def groups(self) -> list[str]:
        return list(dict.fromkeys(self.group_of(r) for r in self.runs))

    def runs_in_group(self, group: str) -> list[str]:
        return [r for r in self.runs if self.group_of(r) == group and self.run_values[r].get(MEMBER_DIM, 0) == 0]

    def group_runs(self, file_name: str) -> list[str]:
        """Runs of the pressure-map figure ``pressure_maps/<file_name>.png`` (one per distance)."""
        return self.runs_in_group(group_from_file_name(self, file_name))

    def group_labels(self, file_name: str) -> list[str]:
        return [f"L = {self.run_values[r]['wall_distance']:g} m" for r in self.group_runs(file_name)]

    def group_title(self, file_name: str) -> str:
        """'dx~0.012_alpha~0.02' -> 'dx = 0.012 m, alpha = 0.02' (with the key's unit)."""
        group = group_from_file_name(self, file_name)
        parts = []
        for part in group.split("/"):
            key, _, val = part.partition("~")
            unit = PARAMETERS[key].unit if key in PARAMETERS else "1"
            parts.append(f"{key} = {val}" + (f" {unit}" if unit not in ("1", "-", "") else ""))
        return ", ".join(parts)

    def nested_case(self, rid: str) -> dict:
        return nested_case(self.runs[rid])

    @property
    def numba_cache_dir(self) -> str:
        """config numba_cache_dir, else $NUMBA_CACHE_DIR, else '.numba_cache'."""
        return self.config.get("numba_cache_dir") or os.environ.get("NUMBA_CACHE_DIR") or ".numba_cache"


def _check_every_distance_runs(study: "Study", distances) -> None:
    """Every swept distance runs at some dx (close_wall_rule): else a one-line config error."""
    have = {format_value(v["wall_distance"]) for v in study.run_values.values()}
    for L in distances:
        if format_value(float(L)) not in have:
            need = min((r["gap"] for r in _gaps(study)), default=float("nan"))
            raise StudyConfigError(
                f"config key 'sweep.wall_distance' = {float(L):g} m runs at no swept dx: the close-wall rule "
                f"needs L >= {study.rules.support:g} h = {study.rules.support:g} h_factor dx (the finest dx "
                f"resolves L >= {need:g} m); add a finer sweep.dx, drop the distance or set "
                "close_wall_rule.enabled: false"
            )


def _gaps(study: "Study") -> list[dict]:
    """The closest resolved wall distance per swept dx (base case, close_wall_rule.support)."""
    base = dict(study.config.get("case") or {})
    return [
        {"dx": float(d), "gap": resolved_gap({**base, "dx": float(d)}, study.rules.support)}
        for d in study.config["sweep"]["dx"]
    ]


def ensemble_dx(config: Mapping) -> list[float] | None:
    """The dx that run every ensemble member: config ``ensemble.dx`` with 'finest' (the default)
    resolved to the smallest of ``sweep.dx``; None: every dx."""
    value = (config.get("ensemble") or {}).get("dx", "finest")
    if value == "finest":
        return [min(float(d) for d in config["sweep"]["dx"])]
    if isinstance(value, str):
        raise StudyConfigError(f"config key 'ensemble.dx' = {value!r} must be 'finest', a list of sweep.dx or null")
    return None if value is None else [float(d) for d in value]


def _check_ensemble(base: Mapping, sweep: Mapping, members: int) -> None:
    """An ensemble needs a jitter (else its members are identical) and owns the seed."""
    if "seed" in sweep or "seed" in base:
        raise StudyConfigError(
            "config key 'ensemble.members' sets the seed of each member (seed k for "
            "member k): remove 'seed' from case/sweep"
        )
    pert = [float(v) for v in sweep.get("perturbation", [base.get("perturbation", PARAMETERS["perturbation"].default)])]
    if min(pert) <= 0.0:
        raise StudyConfigError(
            f"config key 'ensemble.members' = {members} needs case.perturbation > 0 "
            "(fraction of dx by which the initial positions are jittered, e.g. 0.05): "
            "with the regular lattice every member would be the same run"
        )


def _canonical(p, value):
    return int(value) if p.kind == "int" else float(value)


def resolve_case(flat: Mapping, where: str = "case") -> dict:
    """Validate a flat case with the solver (``Case.from_dict``) and return its flat form.

    The solver's cross-key checks (e.g. at least 10 particles across the column) then fail at
    parse time with the solver's message, prefixed with the run it concerns.
    """
    try:
        case = Case.from_dict(dict(flat))
    except ConfigError as err:
        raise StudyConfigError(f"run {where}: {err}") from None
    return case.flat()


def nested_case(flat: Mapping) -> dict:
    """Flat leaf names -> the solver's nested groups (the case YAML of a run)."""
    params = PARAMETERS
    out: dict[str, dict] = {}
    for key, val in flat.items():
        out.setdefault(params[key].group, {})[key] = list(val) if isinstance(val, tuple) else val
    return out


def group_file_name(group: str) -> str:
    """File name (no '/') of a run group: 'dx~0.012/alpha~0.02' -> 'dx~0.012_alpha~0.02'."""
    return group.replace("/", "_")


def group_from_file_name(study: "Study", name: str) -> str:
    for g in study.groups:
        if group_file_name(g) == name:
            return g
    raise KeyError(name)
