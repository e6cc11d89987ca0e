"""Resolution sensitivity of the validation (rule validation_summary): solver.validation.validate
per (dx, tau) -> solver.study.validation_summary -> summary.nc and summary.csv."""
# ruff: noqa: F821  (snakemake is injected by Snakemake)
from solver import study, validation

with study.redirect_output(snakemake.log[0]):
    tables, dxs, attrs = [], [], []
    for path, dx in zip(snakemake.input.filtered, snakemake.params.dx):
        filtered = study.open_dataset(path, variables=["P"])  # coords (T, Y, tau_T) and attrs come along
        for tau in snakemake.params.taus:
            table = validation.validate(filtered, tau=tau)
            print(f"dx = {dx:g} m, tau = {tau:g} s:\n{validation.format_table(table)}\n")
            tables.append(table)
            dxs.append(dx)
            attrs.append(filtered.attrs)
    summary = study.validation_summary(tables, dxs, attrs)
    study.write_dataset(summary, snakemake.output.nc)
    study.validation_summary_csv(summary, snakemake.output.csv)
    print(f"wrote {snakemake.output.nc}, {snakemake.output.csv}: {dict(summary.sizes)}")
