"""Tait equation of state, eq. (4): p = c0^2 rho0 / gamma * ((rho/rho0)^gamma - 1)."""

from ._numba import JIT, njit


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


@njit(**JIT)
def integer_gamma(gamma):
    """gamma as an integer 1 ... 16 where it is one (the default 7), else 0 (for :func:`tait_fast`)."""
    k = int(gamma)
    return k if k == gamma and 1 <= k <= 16 else 0


@njit(**JIT)
def tait_fast(rho, rho0, c0, gamma, k):
    """p [Pa] of eq. (4); for an integer gamma k = :func:`integer_gamma` (> 0) (rho/rho0)^gamma is a
    product of k - 1 multiplications (within a few ulp of ``pow``, ~10x cheaper and SIMD), else ``pow``."""
    if k == 0:
        return tait_pressure(rho, rho0, c0, gamma)
    s = rho / rho0
    r = s
    for _ in range(k - 1):
        r *= s
    return c0 * c0 * rho0 / gamma * (r - 1.0)
