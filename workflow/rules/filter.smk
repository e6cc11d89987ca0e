# Time filter eq. (8), one job per run writing one file per tau of the sweep (one process, not one
# per (run, tau): a job's start costs more than filtering); the run file is read, never re-simulated.
rule filter:
    input:
        run=RUN,
    output:
        FILTERED_RUN,
    log:
        "logs/filter/{run}.log",
    group:
        "postprocess"
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=5 + 3 * len(STUDY.taus),
        mem_mb=4000,
    params:
        taus=[[t] for t in STUDY.taus],  # one output per tau
        code=CODE["filter"],
    script:
        "../scripts/filter.py"
