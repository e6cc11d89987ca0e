"""results/study.nc (+ the free-flow inflow files) -> results/answer.nc and results/answer.md (rule
answer): solver.post.answer."""
import xarray as xr

from solver.io import open_dataset, write_dataset, write_text
from solver.post.answer import add_inflow, build_answer
from solver.post.answer_md import answer_markdown
from solver.post.validation_bias import read_csv
from solver.study import redirect_output

with redirect_output(snakemake.log[0]):
    study = open_dataset(snakemake.input.study)
    ans = build_answer(study, tau=snakemake.params.tau, bias=read_csv(snakemake.input.bias))
    if snakemake.input.inflow:
        inflow = xr.merge([open_dataset(f) for f in snakemake.input.inflow], combine_attrs="drop_conflicts")
        if "member" not in study.dims:
            inflow = inflow.isel(member=0, drop=True)
        ans = add_inflow(ans, study, inflow)
    write_dataset(ans, snakemake.output.nc)
    text = answer_markdown(ans)
    write_text(snakemake.output.md, text)
    print(text)
