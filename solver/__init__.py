"""dambreak-sph: a Numba 2-D weakly compressible SPH solver for the dam break (Jančík, eqs. 1-13).

Layers (imports point one way: ``sph`` <- ``post`` <- ``plots``; ``study`` needs ``config`` only):

* :mod:`solver.config` -- the case dataclasses and PARAMETERS, the single source of defaults;
* :mod:`solver.io` -- the one reader/writer (atomic netCDF and CSV, provenance);
* :mod:`solver.sph` -- the simulation (kernels, time loop, run file);
* :mod:`solver.post` -- filter, metrics, convergence, aggregation, validation (numpy/xarray);
* :mod:`solver.plots` -- the figures (matplotlib);
* :mod:`solver.study` -- the Snakemake workflow's glue (schema, sweep, jobs);
* :mod:`solver.cli` -- ``python -m solver run | config | filter | validate | warmup``.
"""

__version__ = "0.1.0"
