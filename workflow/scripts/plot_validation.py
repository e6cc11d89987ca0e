"""Snakemake script: paper Figs. 2-9 (and the validation table) from a filtered and a run file.

Thin wrapper around :mod:`solver.plotting` / :mod:`solver.validation`; all logic lives there.

snakemake.input:  filtered (filtered file), run (run file; optional, needed for snapshots)
snakemake.output: fig2, fig3, fig4 (PNG paths); snapshots (optional: one PNG per snapshot of
                  the run file, or a single directory() output that receives snapshot_<i>_T<T>.png);
                  table (optional: validation table, .csv or .nc)
snakemake.params: tau (optional, s; default the first tau of the filtered file)
snakemake.log[0]: log file
"""

import logging
from pathlib import Path

from solver import plotting, validation
from solver.io import open_dataset


def main(smk) -> None:
    log = logging.getLogger("plot_validation")
    handler = logging.FileHandler(smk.log[0])
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    try:
        _run(smk, log)
    except Exception:
        log.exception("plot_validation failed")
        raise
    finally:
        log.removeHandler(handler)
        handler.close()


def _run(smk, log) -> None:
    tau = smk.params.get("tau", None) if hasattr(smk.params, "get") else getattr(smk.params, "tau", None)
    filtered = open_dataset(smk.input.filtered)
    log.info("filtered file %s, tau = %s", smk.input.filtered, tau)

    out = smk.output
    plotting.sensor_pressure_figure(filtered, out.fig2, tau=tau, experiment=validation.load_experiment(),
                                    band=validation.load_sensor2_band())
    plotting.force_figure(filtered, out.fig3)
    plotting.wall_pressure_map_figure(filtered, out.fig4, tau=tau)
    log.info("wrote %s %s %s", out.fig2, out.fig3, out.fig4)

    if "snapshots" in out.keys():
        run = open_dataset(smk.input.run)
        targets = list(out.snapshots) if not isinstance(out.snapshots, str) else [out.snapshots]
        if len(targets) == 1 and not targets[0].endswith(".png"):
            folder = Path(targets[0])
            folder.mkdir(parents=True, exist_ok=True)
            targets = [folder / f"snapshot_{i}_T{float(t):.2f}.png"
                       for i, t in enumerate(run["T_snapshot"].values)]
        for path in plotting.snapshot_figures(run, targets):
            log.info("wrote %s", path)

    if "table" in out.keys():
        table = validation.validate(filtered, tau=tau)
        log.info("validation:\n%s", validation.format_table(table))
        validation.write_table(table, out.table)
        log.info("wrote %s", out.table)


if "snakemake" in globals():  # injected by Snakemake's script: directive
    main(snakemake)  # noqa: F821
