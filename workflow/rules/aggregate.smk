# All (run, tau) metrics -> results/study.nc (the one file a user needs).
rule aggregate:
    input:
        metrics=METRICS,
    output:
        "results/study.nc",
    params:
        run_dims=STUDY.run_dims,
        code=STUDY_HASH,
    log:
        "logs/aggregate.log",
    script:
        "../scripts/aggregate.py"
