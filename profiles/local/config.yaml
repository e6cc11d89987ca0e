# Local runs: snakemake --profile profiles/local   (2 cores; the rest as profiles/default, which a
# plain `snakemake --cores 2` reads by itself)
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
rerun-triggers: [mtime, params, input, software-env]
