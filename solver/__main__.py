"""``python -m solver run | config | filter | validate | warmup``."""

import os
import sys

# a project-local Numba cache (must be set before numba is imported)
os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(os.getcwd(), ".numba_cache"))

from .cli import main  # noqa: E402

sys.exit(main())
