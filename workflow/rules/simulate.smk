# One simulation per (dx, wall_distance, other swept case keys): results/runs/<run>/run.nc.
rule simulate:
    input:
        warmup=ancient(WARMUP_FLAG),
    output:
        run=RUN,
        case=RUN_CASE,
    log:
        "logs/simulate/{run}.log",
    benchmark:
        "results/runs/{run}/benchmark.tsv"
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=lambda w, threads: S.runtime_minutes(STUDY.runs[w.run], threads),
        mem_mb=lambda w: S.memory_mb(STUDY.runs[w.run]),
    params:
        case=lambda w: STUDY.nested_case(w.run),
        solver=SPH_HASH,
    script:
        "../scripts/simulate.py"
