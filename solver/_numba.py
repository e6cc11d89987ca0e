"""The one shared option set for every jitted kernel."""

from numba import njit, prange  # noqa: F401  (re-exported for the kernel modules)

#: options for serial kernels
JIT = dict(cache=True, nogil=True, error_model="numpy")
#: options for prange kernels (gather over neighbours j, write only index i)
JIT_PARALLEL = dict(JIT, parallel=True)
