# Shared names: the expanded sweep, every path template of the workflow, the rerun hashes.
import os
import re
import sys

# one entry per simulation (validated by the solver): the product less the close walls a dx does
# not resolve (close_wall_rule) and the extra values outside their sweep_subsets
STUDY = S.Study.from_config(config)
# answer.refine: the runs at every distance a refinement round may add (refine.smk picks them)
REFINE = S.Refinement.from_study(STUDY)
ALL_RUNS = {**STUDY.runs, **REFINE.runs}  # run id -> flat case: the swept runs and the candidates
ALL_VALUES = {**STUDY.run_values, **REFINE.run_values}
# free-flow runs (no wall within reach), one per (dx, member), a fixed gauge grid along the tank
FREE = S.free_flow_runs(STUDY, REFINE)
if workflow.is_main_process:  # the plan, in a dry run too (the refinement's jobs come after its checkpoint)
    print("\n".join(S.plan_lines(STUDY, REFINE, FREE)), file=sys.stderr)
# the validation runs (target validation, validation.smk); a study run with the same case is reused
VALIDATION = S.Validation.from_config(config, STUDY)  # validated by the solver at parse time
# every simulation by its folder under results/ (for the one simulate rule) -> flat case: the
# study's runs, the free flow and the validation runs the study does not have
SIMULATIONS = {
    **{f"runs/{r}": case for r, case in ALL_RUNS.items()},
    **{f"free/{f}": free["case"] for f, free in FREE.items()},
    **{f"validation/runs/dx~{v}": VALIDATION.cases[v] for v in VALIDATION.own_ids},
}

# Rerun rule: each rule carries, as a param (a rerun trigger; profiles/default drops the "code"
# trigger), the hash of the modules its job runs and of everything they import within solver/
# (solver.study.jobs.JOBS, job_hash): an edit re-runs exactly the jobs whose code imports it, and
# the CLI, the study glue and the workflow scripts re-run nothing (config/README.md, "Rerun rule").
CODE = {job: S.job_hash(job) for job in S.JOBS}

NUMBA_CACHE = STUDY.numba_cache_dir  # config, else $NUMBA_CACHE_DIR, else .numba_cache
# jobs inherit the cache folder through the environment (not a param: params are rerun triggers,
# and the cache location must not re-run simulations); SLURM jobs re-parse this file
os.environ.update(NUMBA_CACHE_DIR=os.path.abspath(NUMBA_CACHE))  # set here, not required (no envvars:)
FIGURE_TAU = S.format_value(STUDY.figure_tau)

# the software of every rule, for --software-deployment-method conda (relative to workflow/rules/)
SOLVER_ENV = "../envs/solver.yaml"

# ---- path templates (the package knows none of them) ------------------------------------------
WARMUP_FLAG = f"results/.warmup/solver-{CODE['warmup']}.done"
SIMULATION = "results/{simulation}/run.nc"  # the output of the one simulate rule, every kind of run
RUN = "results/runs/{run}/run.nc"
FILTERED = "results/filtered/{run}/tau~{tau}/filtered.nc"
METRICS_FILE = "results/metrics/{run}/tau~{tau}/metrics.nc"
# one filter job and one metrics job per run write every tau's file (rules filter, metrics)
FILTERED_RUN = [FILTERED.format(run="{run}", tau=t) for t in STUDY.tau_ids]
METRICS_RUN = [METRICS_FILE.format(run="{run}", tau=t) for t in STUDY.tau_ids]
STUDY_FILE = "results/study.nc"
ANSWER_FILE = "results/answer.nc"
ANSWER_MD = "results/answer.md"
FIGURE_DIR = "results/figures"
REFINE_ROUND = "results/refine/round~{round}.yaml"
FREE_RUN = "results/free/{free}/run.nc"
FREE_INFLOW = "results/free/{free}/inflow.nc"
INFLOW_FILES = [FREE_INFLOW.format(free=f) for f in FREE]
VDIR = "results/validation"
VRUN = f"{VDIR}/runs/dx~{{vdx}}/run.nc"


def _alternatives(names):
    return "|".join(re.escape(n) for n in names)


wildcard_constraints:
    simulation=_alternatives(SIMULATIONS),
    run=_alternatives(ALL_RUNS),
    group=_alternatives(S.group_file_name(g) for g in STUDY.groups),
    free=_alternatives(FREE),


# the figures of rule fig_study, each a function of solver.plots.study over study.nc
STUDY_FIGURES = ["peaks_vs_distance", "force_history", "tau_sensitivity", "dx_convergence"]

FIGURES = [
    *(f"{FIGURE_DIR}/{name}.png" for name in STUDY_FIGURES),
    f"{FIGURE_DIR}/answer.png",
    *(f"{FIGURE_DIR}/pressure_maps/{S.group_file_name(g)}.png" for g in STUDY.groups),
]

METRICS = [METRICS_FILE.format(run=r, tau=t) for r in STUDY.run_ids for t in STUDY.tau_ids]


localrules:
    aggregate,
    refine,
    answer,
    inflow,
    fig_answer,
    fig_study,
    fig_pressure_map,


# ---- functions of the rule files -----------------------------------------------------------------
def validation_run_file(vid):
    """The run file of validation run ``vid``: the study's run with the same case, else its own."""
    rid = VALIDATION.study_run(vid)
    return RUN.format(run=rid) if rid is not None else VRUN.format(vdx=vid)


def _vcategory(figure):
    return dict(category="Validation", subcategory="dx = {vdx} m", labels={"figure": figure})


# the panels of each pressure map (figures.smk), the swept and the refined distances
def pressure_map_runs(group):
    """The panels of one pressure map (member 0, by distance): the swept distances and, once the
    refinement's checkpoints have run, the distances they added (refine.smk)."""
    runs = STUDY.group_runs(group)
    if REFINE.active:  # a refined run of this group: the group's values (Study.group_of), member 0
        dims, of = [d for d in STUDY.run_dims if d not in ("wall_distance", "member")], STUDY.group_of(runs[0])
        added = REFINE.runs_at(refined_distances(REFINE.rounds))
        runs += [
            r
            for r in added
            if S.run_id(REFINE.run_values[r], dims) == of and REFINE.run_values[r].get("member", 0) == 0
        ]
    return sorted(runs, key=lambda r: float(ALL_VALUES[r]["wall_distance"]))


def pressure_map_labels(group):
    return [
        f"L = {ALL_VALUES[r]['wall_distance']:g} m" + (" (refinement)" if r in REFINE.runs else "")
        for r in pressure_map_runs(group)
    ]


def refined_runs(wildcards):
    """Every run at a distance the refinement added (all dx and members)."""
    return REFINE.runs_at(refined_distances(REFINE.rounds)) if REFINE.active else []
