# One simulation per (dx, wall_distance, other swept case keys): results/runs/<run>/run.nc (the
# swept runs and the distances refinement adds, refine.smk).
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
        runtime=lambda w, threads: S.runtime_minutes(ALL_RUNS[w.run], threads),
        mem_mb=lambda w: S.memory_mb(ALL_RUNS[w.run]),
    params:
        case=lambda w: S.nested_case(ALL_RUNS[w.run]),
        solver=SPH_HASH,
    script:
        "../scripts/simulate.py"
