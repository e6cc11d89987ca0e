# All (run, tau) metrics -> results/study.nc (the one file a user needs).
rule aggregate:
    input:
        metrics=METRICS,
    output:
        STUDY_FILE,
    params:
        run_dims=STUDY.run_dims,
        code=POST_HASH,
    log:
        "logs/aggregate.log",
    script:
        "../scripts/aggregate.py"
