# Peaks, impact time, corner pressure and Phi/P on the common T grid of one run at every tau of the
# sweep (one job per run, one metrics file per tau).
rule metrics:
    input:
        filtered=FILTERED_RUN,
        run=RUN,  # raw P1 readings for T_impact
    output:
        METRICS_RUN,
    log:
        "logs/metrics/{run}.log",
    group:
        "postprocess"
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=5 + 2 * len(STUDY.taus),
        mem_mb=2000,
    params:
        coords=lambda w: ALL_VALUES[w.run],
        taus=STUDY.taus,
        options=config["metrics"],
        code=CODE["metrics"],
    script:
        "../scripts/metrics.py"
