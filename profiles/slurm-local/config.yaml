# Overrides for the throw-away single-node SLURM cluster of workflow/cluster/local-slurm.sh
# (tests/test_slurm.py), layered on top of the cluster profile:
#
#   snakemake --profile profiles/slurm --profile profiles/slurm-local [--profile NODE_CAPS] ...
#
# A later --profile replaces whole top-level keys of an earlier one, so this file must not set
# default-resources / set-resources / set-threads (that would drop those blocks of
# profiles/slurm). The test adds a generated third profile that caps profiles/slurm's CPU and
# memory requests at the local node (see workflow/cluster/README.md).
#
# No accounting on the local cluster (no slurmdbd): `sacct` exits 1 with "Slurm accounting
# storage is disabled"; the plugin logs that at debug level only and polls forever after the
# jobs have finished. squeue sees finished jobs for MinJobAge (600 s in local-slurm.sh; the
# plugin switches back to sacct by itself when MinJobAge < 3 x the init interval below).
slurm-status-command: squeue
# first status poll 5 s after a submission instead of 40 s (the interval then grows by 10 s per
# poll that finds no finished job, up to 180 s)
slurm-init-seconds-before-status-checks: 5
# keep .snakemake/slurm_logs/<rule or group>/.../<SLURM job id>.log of successful jobs too
# (the test checks them)
slurm-keep-successful-logs: true
