"""All per-run metrics -> results/study.nc (rule aggregate): solver.study.aggregate."""
# ruff: noqa: F821  (snakemake is injected by Snakemake)
from solver import study

with study.redirect_output(snakemake.log[0]):
    dims = list(snakemake.params.run_dims)
    metrics = [study.open_dataset(p) for p in snakemake.input.metrics]
    ds = study.aggregate(metrics, dims)
    study.write_dataset(ds, snakemake.output[0])
    print(f"wrote {snakemake.output[0]}: {dict(ds.sizes)}")
