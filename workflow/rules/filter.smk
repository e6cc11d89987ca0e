# Time filter eq. (8), one job per (run, tau); the run file is read, never re-simulated.
rule filter:
    input:
        run="results/runs/{run}/run.nc",
    output:
        "results/filtered/{run}/tau~{tau}/filtered.nc",
    params:
        tau=lambda w: STUDY.tau_value(w.tau),
        code=FILTER_HASH,
    threads: 1
    resources:
        runtime=20,
        mem_mb=4000,
    group:
        "postprocess"
    log:
        "logs/filter/{run}/tau~{tau}.log",
    script:
        "../scripts/filter.py"
