"""The one shared option set for every jitted kernel."""

from numba import njit, prange  # noqa: F401  (re-exported for the kernel modules)

#: options for serial kernels. fastmath only where results stay deterministic and IEEE-close:
#: FMA contraction, reciprocal for division, no signed zeros (no reassociation, no NaN/inf
#: assumptions, so NaN checks still work and the same case gives bit-identical output)
JIT = dict(cache=True, nogil=True, error_model="numpy", fastmath={"contract", "arcp", "nsz"})
#: options for prange kernels (gather over neighbours j, write only index i)
JIT_PARALLEL = dict(JIT, parallel=True)
