"""Time filter eq. (8) of one run (rules filter, validation_filter), in one process:
python -m solver filter RUN --tau S [S ...] --output FILTERED for each output and its list of taus
(rule filter: one file per tau of the sweep; validation_filter: every validation.tau in one file)."""

import sys

from solver.cli import main
from solver.study import redirect_output

with redirect_output(snakemake.log[0]):
    rc = 0
    for out, taus in zip(snakemake.output, snakemake.params.taus, strict=True):
        rc = main(["filter", snakemake.input.run, "--tau", *(repr(float(t)) for t in taus), "--output", out])
        if rc:
            break
sys.exit(rc)
