"""Per-run metrics of one run at every tau of the sweep (rule metrics), one file per tau:
solver.post.metrics.run_metrics of each filtered file."""

from solver.io import open_dataset, write_dataset
from solver.post.metrics import run_metrics
from solver.study import redirect_output

with redirect_output(snakemake.log[0]):
    raw = open_dataset(snakemake.input.run, variables=["P", "Phi"])  # sensor readings, raw force (Phi < 0)
    coords, options = dict(snakemake.params.coords), dict(snakemake.params.options)
    for filtered, tau, out_file in zip(snakemake.input.filtered, snakemake.params.taus, snakemake.output, strict=True):
        out = run_metrics(open_dataset(filtered), tau=tau, coords=coords, raw=raw, **options)
        write_dataset(out, out_file)
        print(
            f"wrote {out_file}: tau = {tau:g} s, Phi_max = {float(out.Phi_max):.3f}, "
            f"Phi_first_peak = {float(out.Phi_first_peak):.3f}, T_impact = {float(out.T_impact):.3f}"
        )
