"""Time filter eq. (8) of one validation run at every validation.tau into one file
(rule validation_filter): python -m solver filter RUN --tau S1 S2 ... --output FILTERED."""
# ruff: noqa: F821  (snakemake is injected by Snakemake)
import sys

from solver import study
from solver.cli import main

with study.redirect_output(snakemake.log[0]):
    rc = main(["filter", snakemake.input.run, "--tau", *(repr(float(t)) for t in snakemake.params.taus),
               "--output", snakemake.output[0]])
sys.exit(rc)
