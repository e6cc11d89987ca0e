import os
# Shared names: the expanded sweep, wildcard constraints, source hashes (rerun rule).
import re

STUDY = S.Study.from_config(config)  # one entry per simulation; validated by the solver

# Rerun rule: a change of the solver's simulation code re-runs the simulations (these hashes
# are rule params, and params is a rerun trigger); editing post-processing modules re-runs
# only the steps that use them; editing a workflow script re-runs only its rule (code trigger).
SOLVER_HASH = S.source_hash(exclude=S.POSTPROCESSING_MODULES)
FILTER_HASH = S.source_hash(["filters.py"])
STUDY_HASH = S.source_hash(["study.py"])
FIGURES_HASH = S.source_hash(["figures.py"])

NUMBA_CACHE = STUDY.numba_cache_dir  # config, else $NUMBA_CACHE_DIR, else .numba_cache
# jobs inherit the cache folder through the environment (not a rule param: a param is a rerun
# trigger, and the cache location must not re-run simulations); SLURM jobs re-parse this file
os.environ["NUMBA_CACHE_DIR"] = os.path.abspath(NUMBA_CACHE)
WARMUP_FLAG = f"results/.warmup/solver-{SOLVER_HASH}.done"
FIGURE_TAU = S.format_value(STUDY.figure_tau)


def _alternatives(names):
    return "|".join(re.escape(n) for n in names)


wildcard_constraints:
    run=_alternatives(STUDY.run_ids),
    tau=_alternatives(STUDY.tau_ids),
    group=_alternatives(S.group_file_name(g) for g in STUDY.groups),


FIGURES = [
    "results/figures/peaks_vs_distance.png",
    "results/figures/force_history.png",
    "results/figures/tau_sensitivity.png",
    "results/figures/dx_convergence.png",
    *(f"results/figures/pressure_maps/{S.group_file_name(g)}.png" for g in STUDY.groups),
]

METRICS = [f"results/metrics/{r}/tau~{t}/metrics.nc" for r in STUDY.run_ids for t in STUDY.tau_ids]

localrules:
    aggregate,
    fig_peaks_vs_distance,
    fig_force_history,
    fig_tau_sensitivity,
    fig_dx_convergence,
    fig_pressure_map,
