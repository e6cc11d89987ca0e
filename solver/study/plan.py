"""The study's plan in words, printed when Snakemake parses the workflow (also in a dry run): what it
runs, what the close-wall rule and sweep_subsets leave out, and what the refinement may add after
its checkpoints (a dry run cannot list those jobs before the checkpoints have run)."""

from __future__ import annotations

from .jobs import study_cost
from .refine import Refinement
from .sweep import Study, format_value


def _mm(v: float) -> str:
    return f"{1000 * float(v):g} mm"


def _m(values) -> str:
    return ", ".join(f"{float(v):g}" for v in sorted(values)) + " m"


def _h(seconds: float) -> str:
    return f"{seconds / 3600:.2g} core-h" if seconds >= 360 else f"{seconds / 60:.2g} core-min"


def plan_lines(study: Study, refine: Refinement, free: dict) -> list[str]:
    """The lines of the plan (see the module docstring); ``free``: the free-flow runs
    (:func:`solver.study.free_flow_runs`)."""
    n_tau = len(study.taus)
    n_wall = len(study.runs)
    # one filter and one metrics job per wall run (each writes every tau's file), one inflow job per free-flow run
    cost = study_cost(study.runs.values(), study.taus, (f["case"] for f in free.values()))
    lines = [
        f"study: {n_wall + len(free)} simulations ({n_wall} wall runs, {len(free)} free-flow runs) and "
        f"{2 * n_wall} filter/metrics jobs (one of each per run, {n_tau} tau each); cost model "
        f"(solver.study.jobs, one thread per job): {_h(cost['total'])} ({_h(cost['simulation'])} of time "
        f"loops, {_h(cost['jobs'])} of job overhead)"
    ]
    gaps: dict[float, set] = {}
    for rec in study.not_run:
        if rec["reason"] == "gap_unresolved":
            gaps.setdefault(float(rec["dx"]), set()).add(float(rec["wall_distance"]))
    if gaps:
        s = study.rules.support
        lines.append(
            f"close walls (close_wall_rule: L >= {s:g} h_factor dx): not run at "
            + "; ".join(f"dx = {_mm(d)}: L = {_m(Ls)}" for d, Ls in sorted(gaps.items(), reverse=True))
        )
    for key, sub in study.rules.subsets.items():
        extra = [r for r, v in study.run_values.items() if not study.rules.is_base(v) and v[key] in sub.values]
        dxs = sorted({study.run_values[r]["dx"] for r in extra}, reverse=True)
        Ls = {study.run_values[r]["wall_distance"] for r in extra}
        lines.append(
            f"sweep_subsets: {key} = {', '.join(format_value(v) for v in sub.values)} runs {len(extra)} "
            f"simulations (dx = {', '.join(_mm(d) for d in dxs)}; L = {_m(Ls)}); "
            f"{key} = {format_value(study.rules.base[key])} runs everywhere"
        )
    if refine.active:
        n = refine.most_runs
        lines.append(
            f"refinement (answer.refine) may add up to {n} simulations ({refine.rounds} round(s) x <= 2 "
            f"distances x <= {refine.most_runs_per_distance} runs) and {2 * n} filter/metrics jobs "
            f"after its checkpoint(s), which a dry run cannot list; candidate distances {_m(refine.distances)} "
            f"(none below {refine.min_distance:g} m)"
        )
    elif refine.why_off:
        lines.append(f"refinement (answer.refine) is skipped: {refine.why_off}")
    return lines
