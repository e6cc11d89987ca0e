"""Compile the Numba kernels once into the project-local cache (rule warmup)."""
# ruff: noqa: F821  (snakemake is injected by Snakemake)
import os
import sys


from solver import study  # noqa: E402
from solver.cli import main  # noqa: E402

with study.redirect_output(snakemake.log[0]):
    rc = main(["warmup", "--flag", snakemake.output[0]])
sys.exit(rc)
