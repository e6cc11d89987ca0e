# Local runs: snakemake --profile profiles/local   (2 cores, the default study)
cores: 2
printshellcmds: true
show-failed-logs: true
# Rerun rule: a simulation re-runs when its case (params), the solver's simulation code (the
# SOLVER_HASH param) or its inputs change -- not when a workflow script's text changes
# ("code" is left out, so editing a plotting or helper script never re-runs simulations).
rerun-triggers: [mtime, params, input, software-env]
