"""dambreak-sph: a Numba 2-D weakly compressible SPH solver for the dam break (Jančík, eqs. 1-13).

Layers (imports point one way: ``sph`` <- ``post`` <- ``plots``; ``study`` needs ``config`` only):

* :mod:`solver.config` -- the case dataclasses and PARAMETERS, the single source of defaults;
* :mod:`solver.io` -- the one reader/writer (atomic netCDF and CSV, provenance);
* :mod:`solver.sph` -- the simulation (kernels, time loop, run file);
* :mod:`solver.post` -- filter, metrics, convergence, aggregation, validation (numpy/xarray);
* :mod:`solver.plots` -- the figures (matplotlib);
* :mod:`solver.study` -- the Snakemake workflow's glue (schema, sweep, jobs);
* :mod:`solver.cli` -- ``python -m solver run | config | filter | validate | warmup``.

The modules of the earlier flat layout (``solver.simulate``, ``solver.filters``,
``solver.validation``, ``solver.kernel`` ...) still import, as aliases of their new homes (with a
DeprecationWarning).
"""

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings

__version__ = "0.1.0"

#: module of the flat layout -> its module now
MOVED_MODULES = {
    **{f"solver.{m}": f"solver.sph.{m}" for m in (
        "_numba", "kernel", "eos", "neighbours", "equations", "boundary", "integrator", "sensors",
        "geometry", "simulate")},
    "solver.filters": "solver.post.filters",
    "solver.validation": "solver.post.validation",
    "solver.figures": "solver.plots.study",
    "solver.plotting": "solver.plots.paper",
}


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Import ``solver.<old>`` as the module it moved to (the same module object)."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname in MOVED_MODULES:
            return importlib.machinery.ModuleSpec(fullname, self)
        return None

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        new = MOVED_MODULES[module.__name__]
        warnings.warn(f"{module.__name__} moved to {new}", DeprecationWarning, stacklevel=2)
        # the import machinery returns what sys.modules holds after exec_module: the real module
        sys.modules[module.__name__] = importlib.import_module(new)


if not any(isinstance(f, _Alias) for f in sys.meta_path):
    sys.meta_path.append(_Alias())
