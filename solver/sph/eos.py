"""Tait equation of state, eq. (4): p = c0^2 rho0 / gamma * ((rho/rho0)^gamma - 1)."""

from ._numba import JIT, JIT_PARALLEL, njit, prange


@njit(**JIT)
def tait_pressure(rho, rho0, c0, gamma):
    """Pressure p [Pa] of eq. (4) from density rho [kg m-3]."""
    return c0 * c0 * rho0 / gamma * ((rho / rho0) ** gamma - 1.0)


@njit(**JIT)
def tait_density(p, rho0, c0, gamma):
    """Inverse of eq. (4): density rho [kg m-3] from pressure p [Pa] (p > -c0^2 rho0/gamma)."""
    base = 1.0 + gamma * p / (c0 * c0 * rho0)
    if base < 1e-6:
        base = 1e-6
    return rho0 * base ** (1.0 / gamma)


@njit(**JIT_PARALLEL)
def pressure_field(rho, rho0, c0, gamma, p):
    """Fill p[i] [Pa] from rho[i] by eq. (4).

    For an integer gamma (1 ... 16; the default 7) (rho/rho0)^gamma is a product of gamma - 1
    multiplications (within a few ulp of ``pow``, ~10x cheaper and SIMD); else ``pow``.
    """
    k = int(gamma)
    if k == gamma and 1 <= k <= 16:
        b = c0 * c0 * rho0 / gamma
        for i in prange(rho.shape[0]):
            s = rho[i] / rho0
            r = s
            for _ in range(k - 1):
                r *= s
            p[i] = b * (r - 1.0)
    else:
        for i in prange(rho.shape[0]):
            p[i] = tait_pressure(rho[i], rho0, c0, gamma)
