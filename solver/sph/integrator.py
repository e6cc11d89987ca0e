"""Time integration: the Verlet scheme (Monaghan 1989; as in DualSPHysics) with an Euler step
every ``euler_every`` steps, the time-step limits, and the Shepard density re-initialisation, eq. (6).

Verlet step n -> n+1 with rates F^n, R^n evaluated once per step:
    x^{n+1} = x^n + dt v^n + dt^2/2 F^n,
    v^{n+1} = v^{n-1} + 2 dt F^n,     rho^{n+1} = rho^{n-1} + 2 dt R^n,
and every ``euler_every``-th step the Euler form v^{n+1} = v^n + dt F^n, rho^{n+1} = rho^n + dt R^n
(decouples the odd/even solutions of the leapfrog). Density and velocity are not updated at the
same half instant as in a kick-drift-kick leapfrog (which is unstable with eq. 2).
"""

import math

import numpy as np

from ._numba import JIT, JIT_PAIRS, JIT_PARALLEL, njit, prange
from .kernel import SUPPORT, exp_neg


@njit(**JIT_PARALLEL)
def verlet_step(x, y, u, v, rho, u_old, v_old, rho_old, acc_x, acc_y, drho, dt, euler,
                x_new, y_new, u_new, v_new, rho_new):
    """Fill the state at n+1 [SI] from the state at n (x, u, rho), n-1 (u_old, rho_old) and the rates."""
    half_dt2 = 0.5 * dt * dt
    for i in prange(x.shape[0]):
        x_new[i] = x[i] + dt * u[i] + half_dt2 * acc_x[i]
        y_new[i] = y[i] + dt * v[i] + half_dt2 * acc_y[i]
        if euler:
            u_new[i] = u[i] + dt * acc_x[i]
            v_new[i] = v[i] + dt * acc_y[i]
            rho_new[i] = rho[i] + dt * drho[i]
        else:
            u_new[i] = u_old[i] + 2.0 * dt * acc_x[i]
            v_new[i] = v_old[i] + 2.0 * dt * acc_y[i]
            rho_new[i] = rho_old[i] + 2.0 * dt * drho[i]


@njit(**JIT)
def time_step(acc_x, acc_y, visc_rate, rho, rhow, h, c0, rho0, gamma, cfl):
    """dt [s] = cfl * min( min_i sqrt(h/|a_i|), h / (c_max + max_i visc_rate_i) ) (Monaghan & Kos 1999).

    c_max = c0 (rho_max/rho0)^((gamma-1)/2) is the largest local sound speed of eq. (4) over the
    fluid (rho) and wall (rhow) densities (at 2-5 % compression 6-16 % above c0).
    """
    amax = 0.0
    vmax = 0.0
    rmax = rho0
    for i in range(acc_x.shape[0]):
        a2 = acc_x[i] * acc_x[i] + acc_y[i] * acc_y[i]
        if a2 > amax:
            amax = a2
        if visc_rate[i] > vmax:
            vmax = visc_rate[i]
        if rho[i] > rmax:
            rmax = rho[i]
    for i in range(rhow.shape[0]):
        if rhow[i] > rmax:
            rmax = rhow[i]
    c_max = c0 * (rmax / rho0) ** (0.5 * (gamma - 1.0))
    dt_cv = h / (c_max + vmax)
    dt_f = math.sqrt(h / math.sqrt(amax)) if amax > 0.0 else np.inf
    return cfl * min(dt_f, dt_cv)


@njit(**JIT_PAIRS)
def shepard_density(x, y, rho, nbr, cnt, xw, yw, rhow, nbrw, cntw, m, vol_w, h, rho_out):
    """Density re-initialisation, eq. (6): rho_i = sum_j m_j W_ij / sum_j (m_j/rho_j) W_ij [kg m-3].

    The sums run over fluid (masses m[j]) and wall neighbours (mass rhow[j] vol_w, volume vol_w)
    within 3h, the self term included (W_ii = 1 in the units where the W normalisation cancels);
    candidates are the Verlet lists nbr[i, :cnt[i]] and nbrw[i, :cntw[i]] (:mod:`solver.sph.neighbours`).
    """
    supp2 = (SUPPORT * h) ** 2
    inv_h2 = 1.0 / (h * h)
    n = x.shape[0]
    vol = np.empty(n)
    for i in prange(n):
        vol[i] = m[i] / rho[i]
    for i in prange(n):
        xi = x[i]
        yi = y[i]
        num = m[i]
        den = vol[i]
        # branch-free (SIMD) loops: w = 0 outside the support
        for k in range(cnt[i]):
            j = nbr[i, k]
            rx = xi - x[j]
            ryy = yi - y[j]
            r2 = rx * rx + ryy * ryy
            w = exp_neg(r2 * inv_h2) if r2 < supp2 else 0.0
            num += m[j] * w
            den += vol[j] * w
        for k in range(cntw[i]):
            j = nbrw[i, k]
            rx = xi - xw[j]
            ryy = yi - yw[j]
            r2 = rx * rx + ryy * ryy
            w = exp_neg(r2 * inv_h2) if r2 < supp2 else 0.0
            num += rhow[j] * vol_w * w
            den += vol_w * w
        rho_out[i] = num / den
