# The free flow: one run per (dx, member) with no wall within reach and a gauge at every swept L
# (solver.study.freeflow), and its incoming flow per distance and tau (solver.post.inflow).
rule simulate_free:
    input:
        warmup=ancient(WARMUP_FLAG),
    output:
        run=FREE_RUN,
        case=FREE_CASE,
    log:
        "logs/simulate_free/{free}.log",
    benchmark:
        "results/free/{free}/benchmark.tsv"
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=lambda w, threads: S.runtime_minutes(FREE[w.free]["case"], threads),
        mem_mb=lambda w: S.memory_mb(FREE[w.free]["case"]),
    params:
        case=lambda w: S.free_nested_case(FREE, w.free),
        solver=SPH_HASH,
    script:
        "../scripts/simulate.py"


rule inflow:
    input:
        FREE_RUN,
    output:
        FREE_INFLOW,
    log:
        "logs/inflow/{free}.log",
    conda:
        SOLVER_ENV
    params:
        taus=STUDY.taus,
        distances=lambda w: FREE[w.free]["distances"],
        t_ends=lambda w: FREE[w.free]["t_end"],
        dx=lambda w: FREE[w.free]["dx"],
        member=lambda w: FREE[w.free]["member"],
        column_length=lambda w: FREE[w.free]["case"]["column_length"],
        code=POST_HASH,
    script:
        "../scripts/inflow.py"
