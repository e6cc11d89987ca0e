"""Time filter eq. (8) of one run at one tau (rule filter): python -m solver filter."""
# ruff: noqa: F821  (snakemake is injected by Snakemake)
import sys

from solver import study
from solver.cli import main

with study.redirect_output(snakemake.log[0]):
    rc = main(["filter", snakemake.input.run, "--tau", repr(float(snakemake.params.tau)),
               "--output", snakemake.output[0]])
sys.exit(rc)
