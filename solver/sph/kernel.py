"""Truncated Gaussian weight function, eq. (1), in two dimensions.

W(R, h) = pi^(-d/2) h^(-d) exp(-R^2) for R = r/h < 3, else 0, with d = 2 here.
Its integral over the plane is 1 - exp(-9) (the truncation).
"""

import math

import numpy as np

from ._numba import JIT, njit

#: the kernel support in units of h (eq. 1: W = 0 for R >= 3)
SUPPORT = 3.0

#: exp(-(k + 1/2) / EXP_STEPS) for k = 0 .. EXP_TABLE_SIZE - 1: the table of :func:`exp_neg`
EXP_STEPS = 8
EXP_TABLE_SIZE = 128  # covers q2 < 16 (the support is q2 < 9; lists reach (3 + skin)^2)
_EXP_TABLE = np.exp(-(np.arange(EXP_TABLE_SIZE) + 0.5) / EXP_STEPS)
#: Taylor coefficients 1/k! of exp(-s) = sum_k (-s)^k / k!, k = 0 .. 8
_C = [1.0 / math.factorial(k) for k in range(9)]
C0, C1, C2, C3, C4, C5, C6, C7, C8 = _C


@njit(**JIT)
def exp_neg(q2):
    """exp(-q2) for 0 <= q2 < 16 (eq. 1's Gaussian), within 3 ulp of math.exp and cheaper.

    exp(-q2) = exp(-c_k) exp(s) with c_k = (k + 1/2)/8 the nearest table node (k = floor(8 q2)),
    s = c_k - q2 in (-1/16, 1/16], and exp(s) by its Taylor polynomial of degree 8 (remainder
    < 1/16^9/9! = 4e-17). Measured 1.7 ms of 7.9 ms less in :func:`solver.sph.equations.fluid_rates`
    at dx = 3 mm than math.exp (glibc), one thread. Out-of-range q2 clamps to the table (values for q2 >= 16 are wrong,
    callers only use q2 < 9 or mask the pair).
    """
    kf = min(math.floor(q2 * EXP_STEPS), EXP_TABLE_SIZE - 1.0)
    s = (kf + 0.5) * (1.0 / EXP_STEPS) - q2  # exp(-q2) = exp(-c_k) exp(s)
    s2 = s * s
    s4 = s2 * s2
    # Estrin's scheme: a short dependency chain
    poly = ((C0 + C1 * s) + s2 * (C2 + C3 * s)) + s4 * (((C4 + C5 * s) + s2 * (C6 + C7 * s)) + s4 * C8)
    return _EXP_TABLE[int(kf)] * poly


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


@njit(**JIT)
def w_and_grad(rx, ry, r2, wnorm, inv_h2, inside=True):
    """W_ij [m-2] of eq. (1) and nabla_i W_ij [m-3] for (rx, ry) = x_i - x_j.

    ``wnorm`` = 1/(pi h^2), ``inv_h2`` = 1/h^2 (hoisted by the caller); the hot-loop form of
    :func:`w_gauss_r2` and :func:`grad_w_gauss`. ``inside`` = r2 < (3h)^2 (the caller's test):
    outside, W and its gradient are exactly 0 (a select, no branch, so pair loops vectorise).
    """
    w = wnorm * exp_neg(r2 * inv_h2) if inside else 0.0
    fac = -2.0 * inv_h2 * w
    return w, fac * rx, fac * ry
