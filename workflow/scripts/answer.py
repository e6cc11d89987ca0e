"""results/study.nc -> results/answer.nc and results/answer.md (rule answer): solver.post.answer."""
from solver.io import open_dataset, write_dataset, write_text
from solver.post.answer import build_answer
from solver.post.answer_md import answer_markdown
from solver.study import redirect_output

with redirect_output(snakemake.log[0]):
    ans = build_answer(open_dataset(snakemake.input[0]), tau=snakemake.params.tau)
    write_dataset(ans, snakemake.output.nc)
    text = answer_markdown(ans)
    write_text(snakemake.output.md, text)
    print(text)
