# Study figures (PNG, into the report with captions).
_FIG = dict(dpi=config["figures"]["dpi"], tau=STUDY.figure_tau)


rule fig_peaks_vs_distance:
    input:
        STUDY_FILE,
    output:
        report("results/figures/peaks_vs_distance.png", caption="../report/peaks_vs_distance.rst",
               category="Study", subcategory="Peaks"),
    params:
        figure="peaks_vs_distance",
        options=_FIG,
        code=PLOTS_HASH,
    log:
        "logs/figures/peaks_vs_distance.log",
    script:
        "../scripts/plot_study.py"


rule fig_force_history:
    input:
        STUDY_FILE,
    output:
        report("results/figures/force_history.png", caption="../report/force_history.rst",
               category="Study", subcategory="Force"),
    params:
        figure="force_history",
        options=_FIG,
        code=PLOTS_HASH,
    log:
        "logs/figures/force_history.log",
    script:
        "../scripts/plot_study.py"


rule fig_tau_sensitivity:
    input:
        STUDY_FILE,
    output:
        report("results/figures/tau_sensitivity.png", caption="../report/tau_sensitivity.rst",
               category="Study", subcategory="Sensitivity"),
    params:
        figure="tau_sensitivity",
        options=_FIG,
        code=PLOTS_HASH,
    log:
        "logs/figures/tau_sensitivity.log",
    script:
        "../scripts/plot_study.py"


rule fig_dx_convergence:
    input:
        STUDY_FILE,
    output:
        report("results/figures/dx_convergence.png", caption="../report/dx_convergence.rst",
               category="Study", subcategory="Convergence"),
    params:
        figure="dx_convergence",
        options=_FIG,
        code=PLOTS_HASH,
    log:
        "logs/figures/dx_convergence.log",
    script:
        "../scripts/plot_study.py"


# One figure per dx group; all share the colour scale and Y range (computed from every run's
# filtered file, `scale`), and each job deletes the maps of groups no longer swept (`current`).
rule fig_pressure_map:
    input:
        runs=lambda w: [FILTERED.format(run=r, tau=FIGURE_TAU) for r in STUDY.group_runs(w.group)],
        scale=[FILTERED.format(run=r, tau=FIGURE_TAU) for r in STUDY.run_ids],
    output:
        report("results/figures/pressure_maps/{group}.png", caption="../report/pressure_map.rst",
               category="Pressure maps", labels={"runs": "{group}", "figure": "P(Y, T)"}),
    params:
        figure="pressure_maps",
        labels=lambda w: STUDY.group_labels(w.group),
        title=lambda w: STUDY.group_title(w.group),
        options=dict(_FIG, vmax=config["figures"]["pressure_map_vmax"]),
        current=[f for f in FIGURES if "/pressure_maps/" in f],
        code=PLOTS_HASH,
    log:
        "logs/figures/pressure_maps/{group}.log",
    script:
        "../scripts/plot_study.py"
