import importlib.util
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
# the Numba target of the stored regression reference, for every test (set on import)
_spec = importlib.util.spec_from_file_location("create_regression", ROOT / "tests" / "create_data" / "regression.py")
_spec.loader.exec_module(importlib.util.module_from_spec(_spec))


@pytest.fixture(scope="session")
def default_run_12mm():
    """The default case at dx = 12 mm, T = 0 -> 8 (``python -m solver run --set dx=0.012``), run
    once per session: the regression reference (tests/test_regression.py) and the SIMD bound
    (tests/test_physics.py) compare against it. Read it, do not modify it."""
    from solver.config import Case
    from solver.sph.simulate import simulate

    return simulate(Case.from_dict({"geometry": {"dx": 0.012}}), progress=False)
