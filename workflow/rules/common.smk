# Shared names: the expanded sweep, every path template of the workflow, the rerun hashes.
import os
import re

STUDY = S.Study.from_config(config)  # one entry per simulation; validated by the solver

# Rerun rule: each rule carries the source hash of the package layer it runs as a param (params
# are a rerun trigger; profiles/default drops the "code" trigger): solver/sph + config.py re-run
# the simulations, solver/post the filter/metrics/aggregate/validation-table jobs, solver/plots
# the figures. Nothing else (CLI, io, study glue, workflow scripts) re-runs a job.
SPH_HASH = S.source_hash("sph")
POST_HASH = S.source_hash("post")
PLOTS_HASH = S.source_hash("plots")

NUMBA_CACHE = STUDY.numba_cache_dir  # config, else $NUMBA_CACHE_DIR, else .numba_cache
# jobs inherit the cache folder through the environment (not a rule param: a param is a rerun
# trigger, and the cache location must not re-run simulations); SLURM jobs re-parse this file
os.environ["NUMBA_CACHE_DIR"] = os.path.abspath(NUMBA_CACHE)
FIGURE_TAU = S.format_value(STUDY.figure_tau)

# ---- path templates (the package knows none of them) ------------------------------------------
WARMUP_FLAG = f"results/.warmup/solver-{SPH_HASH}.done"
RUN = "results/runs/{run}/run.nc"
RUN_CASE = "results/runs/{run}/case.yaml"
FILTERED = "results/filtered/{run}/tau~{tau}/filtered.nc"
METRICS_FILE = "results/metrics/{run}/tau~{tau}/metrics.nc"
STUDY_FILE = "results/study.nc"
ANSWER_FILE = "results/answer.nc"
ANSWER_MD = "results/answer.md"
FIGURE_DIR = "results/figures"
VDIR = "results/validation"
VRUN = VDIR + "/runs/dx~{vdx}/run.nc"


def _alternatives(names):
    return "|".join(re.escape(n) for n in names)


wildcard_constraints:
    run=_alternatives(STUDY.run_ids),
    tau=_alternatives(STUDY.tau_ids),
    group=_alternatives(S.group_file_name(g) for g in STUDY.groups),


FIGURES = [
    f"{FIGURE_DIR}/peaks_vs_distance.png",
    f"{FIGURE_DIR}/force_history.png",
    f"{FIGURE_DIR}/tau_sensitivity.png",
    f"{FIGURE_DIR}/dx_convergence.png",
    f"{FIGURE_DIR}/answer.png",
    *(f"{FIGURE_DIR}/pressure_maps/{S.group_file_name(g)}.png" for g in STUDY.groups),
]

METRICS = [METRICS_FILE.format(run=r, tau=t) for r in STUDY.run_ids for t in STUDY.tau_ids]

localrules:
    aggregate,
    answer,
    fig_answer,
    fig_peaks_vs_distance,
    fig_force_history,
    fig_tau_sensitivity,
    fig_dx_convergence,
    fig_pressure_map,
