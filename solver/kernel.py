"""Truncated Gaussian weight function, eq. (1), in two dimensions.

W(R, h) = pi^(-d/2) h^(-d) exp(-R^2) for R = r/h < 3, else 0, with d = 2 here.
Its integral over the plane is 1 - exp(-9) (the truncation).
"""

import math

from ._numba import JIT, njit

#: the kernel support in units of h (eq. 1: W = 0 for R >= 3)
SUPPORT = 3.0


@njit(**JIT)
def w_gauss(r, h):
    """Weight W(r, h) [m-2] of eq. (1), d = 2; r, h in m."""
    R = r / h
    if R >= SUPPORT:
        return 0.0
    return math.exp(-R * R) / (math.pi * h * h)


@njit(**JIT)
def w_gauss_r2(r2, h):
    """Weight W [m-2] of eq. (1) from the squared distance r2 [m2] (no square root)."""
    q2 = r2 / (h * h)
    if q2 >= SUPPORT * SUPPORT:
        return 0.0
    return math.exp(-q2) / (math.pi * h * h)


@njit(**JIT)
def grad_w_gauss(rx, ry, h):
    """Gradient nabla_i W_ij [m-3] of eq. (1) w.r.t. x_i, with (rx, ry) = x_i - x_j [m].

    nabla_i W = -2 (x_i - x_j) / h^2 * W; odd in (rx, ry), zero for R >= 3.
    """
    fac = -2.0 * w_gauss_r2(rx * rx + ry * ry, h) / (h * h)
    return fac * rx, fac * ry
