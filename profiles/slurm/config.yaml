# SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake --profile profiles/slurm [--configfile config/paper.yaml]
# Set your account/partition below (or with --default-resources slurm_account=... ).
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
# see profiles/default/config.yaml: no "code" trigger; package changes re-run via each job's code hash (params)
rerun-triggers: [mtime, params, input, software-env]

default-resources:
  # slurm_account: myaccount
  # slurm_partition: compute
  runtime: 30        # min
  mem_mb: 2000
  cpus_per_task: 1

# Numba threads per simulation, every kind of run (the rule passes --threads {threads} to the solver).
set-threads:
  simulate: 4

# Per-rule requests. simulate's runtime and mem_mb come from the rule (the cost model fitted to the
# benchmark: fluid particle-steps and wall-array readings, solver.study.runtime_minutes / memory_mb,
# docs/cluster.md); override here if needed.
set-resources:
  warmup:
    cpus_per_task: 1
    runtime: 15
    mem_mb: 2000
  simulate:
    cpus_per_task: 4
  validation_filter:
    cpus_per_task: 1
    runtime: 20
    mem_mb: 4000
  validation_figures:
    cpus_per_task: 1
    runtime: 20
    mem_mb: 4000
  filter:
    cpus_per_task: 1
    runtime: 20
    mem_mb: 4000
  metrics:
    cpus_per_task: 1
    runtime: 10
    mem_mb: 2000

# filter + metrics of up to 8 runs (each job every tau of its run) share one SLURM job (rule group
# "postprocess");
# aggregate and the figures are localrules (run on the submit host).
group-components:
  postprocess: 8
