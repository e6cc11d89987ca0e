# All (run, tau) metrics -> results/study.nc (the one file a user needs).
rule aggregate:
    input:
        metrics=METRICS,
    output:
        STUDY_FILE,
    log:
        "logs/aggregate.log",
    conda:
        SOLVER_ENV
    params:
        run_dims=STUDY.run_dims,
        code=POST_HASH,
    script:
        "../scripts/aggregate.py"
