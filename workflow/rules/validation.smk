# Validation against Lobovsky et al. (2014): `snakemake --cores 2 validation` (not in rule all).
#
# The Lobovsky case (solver defaults: column 0.6 x 0.3 m, wall at 1.01 m, T_end = 8, snapshots at
# T = 2.48 ... 6.5; the gate lifted at 3.46 m/s, so that T = 0 is its first motion as in the
# experiment) at every validation.dx -> one filtered file with every validation.tau -> the paper's
# Figs. 2-9 and the validation table per dx (both name the gate) -> one resolution-sensitivity
# summary (results/validation/summary.{nc,csv}: attribute gate, column T_gate_open) and its figure.
# A study run with exactly the same case (gate included: a study with case.gate_law = speed) is
# reused, not simulated again; the others are simulations of rule simulate
# (results/validation/runs/dx~<dx>/).
VALIDATION_SNAPSHOTS = VALIDATION.snapshot_names()


wildcard_constraints:
    vdx=_alternatives(VALIDATION.dx_ids),


localrules:
    validation_summary,
    validation_summary_figure,
    validation_levels_figure,


VALIDATION_OUTPUTS = [
    *(
        f"{VDIR}/dx~{v}/{name}"
        for v in VALIDATION.dx_ids
        for name in (
            "fig2_sensor_pressure.png",
            "fig3_force.png",
            "fig4_wall_pressure.png",
            "validation.csv",
            *VALIDATION_SNAPSHOTS,
        )
    ),
    f"{VDIR}/summary.nc",
    f"{VDIR}/summary.csv",
    f"{VDIR}/resolution_sensitivity.png",
    *(f"{VDIR}/dx~{v}/levels.csv" for v in VALIDATION.dx_ids),
    f"{VDIR}/levels.png",
]


rule validation:
    input:
        VALIDATION_OUTPUTS,


# Time filter eq. (8) at every validation.tau into one file (Fig. 3 shows them all).
rule validation_filter:
    input:
        run=lambda w: validation_run_file(w.vdx),
    output:
        f"{VDIR}/dx~{{vdx}}/filtered.nc",
    log:
        "logs/validation/filter/dx~{vdx}.log",
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=20,
        mem_mb=4000,
    params:
        taus=[VALIDATION.taus],  # one output, every tau
        code=CODE["validation_filter"],
    script:
        "../scripts/filter.py"


# Paper Figs. 2-4 (at validation.figure_tau; Fig. 3 every tau), Figs. 5-9 (snapshots) and the
# snapshot figures of one dx.
rule validation_figures:
    input:
        filtered=f"{VDIR}/dx~{{vdx}}/filtered.nc",
        run=lambda w: validation_run_file(w.vdx),
    output:
        fig2=report(
            f"{VDIR}/dx~{{vdx}}/fig2_sensor_pressure.png",
            caption="../report/validation_fig2.rst",
            **_vcategory("Fig. 2: P1-P4 vs experiment"),
        ),
        fig3=report(
            f"{VDIR}/dx~{{vdx}}/fig3_force.png", caption="../report/validation_fig3.rst", **_vcategory("Fig. 3: force")
        ),
        fig4=report(
            f"{VDIR}/dx~{{vdx}}/fig4_wall_pressure.png",
            caption="../report/validation_fig4.rst",
            **_vcategory("Fig. 4: P(Y, T)"),
        ),
        snapshots=[
            report(
                f"{VDIR}/dx~{{vdx}}/{name}",
                caption="../report/validation_snapshot.rst",
                **_vcategory(f"snapshot T = {T:g}"),
            )
            for name, T in zip(VALIDATION_SNAPSHOTS, VALIDATION.snapshot_T())
        ],
    log:
        "logs/validation/figures/dx~{vdx}.log",
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=20,
        mem_mb=4000,
    params:
        tau=VALIDATION.figure_tau,
        dpi=config["figures"]["dpi"],
        code=CODE["validation_figures"],
    script:
        "../scripts/plot_validation.py"


# The validation table of one dx at validation.figure_tau (python -m solver validate).
rule validation_table:
    input:
        filtered=f"{VDIR}/dx~{{vdx}}/filtered.nc",
    output:
        f"{VDIR}/dx~{{vdx}}/validation.csv",
    log:
        "logs/validation/table/dx~{vdx}.log",
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    params:
        tau=VALIDATION.figure_tau,
        code=CODE["validation_table"],
    script:
        "../scripts/validation_table.py"


# One row per dx x tau x sensor: simulation and experiment metrics (solver.validation.validate).
rule validation_summary:
    input:
        filtered=[f"{VDIR}/dx~{v}/filtered.nc" for v in VALIDATION.dx_ids],
    output:
        nc=f"{VDIR}/summary.nc",
        csv=report(
            f"{VDIR}/summary.csv",
            caption="../report/validation_summary_table.rst",
            category="Validation",
            subcategory="Resolution sensitivity",
            labels={"figure": "summary table"},
        ),
    log:
        "logs/validation/summary.log",
    conda:
        SOLVER_ENV
    params:
        dx=[VALIDATION.dx_value(v) for v in VALIDATION.dx_ids],
        taus=VALIDATION.taus,
        code=CODE["validation_summary"],
    script:
        "../scripts/validation_summary.py"


rule validation_summary_figure:
    input:
        f"{VDIR}/summary.nc",
    output:
        report(
            f"{VDIR}/resolution_sensitivity.png",
            caption="../report/validation_summary.rst",
            category="Validation",
            subcategory="Resolution sensitivity",
            labels={"figure": "metrics vs dx"},
        ),
    log:
        "logs/validation/summary_figure.log",
    conda:
        SOLVER_ENV
    params:
        dpi=config["figures"]["dpi"],
        code=CODE["validation_summary_figure"],
    script:
        "../scripts/validation_summary_figure.py"


# An ensemble of the Lobovsky case against the experiment's run-to-run scatter (Table 2, the P2
# band): `snakemake --cores 2 ensemble_validation --configfile config/lobovsky_ensemble.yaml`.
ENSEMBLE_VALIDATION = STUDY.lobovsky_members()


rule ensemble_validation:
    input:
        [f"{VDIR}/ensemble_dx~{d}.{ext}" for d in ENSEMBLE_VALIDATION for ext in ("nc", "md")],


rule ensemble_compare:
    input:
        lambda w: [FILTERED.format(run=r, tau=FIGURE_TAU) for r in ENSEMBLE_VALIDATION[w.edx]],
    output:
        nc=f"{VDIR}/ensemble_dx~{{edx}}.nc",
        md=report(
            f"{VDIR}/ensemble_dx~{{edx}}.md",
            caption="../report/ensemble_validation.rst",
            category="Validation",
            subcategory="Ensemble",
            labels={"figure": "dx = {edx} m"},
        ),
    log:
        "logs/validation/ensemble_dx~{edx}.log",
    wildcard_constraints:
        edx=_alternatives(ENSEMBLE_VALIDATION) or "none",
    conda:
        SOLVER_ENV
    params:
        tau=STUDY.figure_tau,
        code=CODE["ensemble_compare"],
    script:
        "../scripts/ensemble_compare.py"


# Water levels at the flow gauges against the experiment (Fig. 16, gauges H1 and H3):
# one table per dx (solver.post.level_validation) and one figure over every dx with Ritter's
# solution where it holds (solver.plots.levels). Part of rule validation.
rule validation_levels:
    input:
        filtered=f"{VDIR}/dx~{{vdx}}/filtered.nc",
    output:
        report(
            f"{VDIR}/dx~{{vdx}}/levels.csv",
            caption="../report/validation_levels.rst",
            **_vcategory("water levels (table)"),
        ),
    log:
        "logs/validation/levels/dx~{vdx}.log",
    conda:
        SOLVER_ENV
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    params:
        tau=VALIDATION.figure_tau,
        code=CODE["validation_levels"],
    script:
        "../scripts/validation_levels.py"


rule validation_levels_figure:
    input:
        filtered=[f"{VDIR}/dx~{v}/filtered.nc" for v in VALIDATION.dx_ids],
    output:
        report(
            f"{VDIR}/levels.png",
            caption="../report/validation_levels.rst",
            category="Validation",
            subcategory="Water levels",
            labels={"figure": "levels vs experiment"},
        ),
    log:
        "logs/validation/levels_figure.log",
    conda:
        SOLVER_ENV
    params:
        dx=[VALIDATION.dx_value(v) for v in VALIDATION.dx_ids],
        tau=VALIDATION.figure_tau,
        dpi=config["figures"]["dpi"],
        code=CODE["validation_levels_figure"],
    script:
        "../scripts/plot_levels.py"
