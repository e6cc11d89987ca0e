"""Rates of change of the fluid particles: continuity eq. (2) with diffusion eq. (5), momentum eq. (3).

Pair terms are small inlined functions (suffix ``_ij``); :func:`fluid_rates` gathers them over
the neighbours j of every fluid particle i (``prange`` over i, writing only index i). The loop
over j is branch-free and SIMD-vectorised (``JIT_PAIRS``: 4 partial sums per particle sum, in an
order fixed by the particle's own list, so the result is deterministic and independent of the
thread count; docs/speed.md, "Identity"). Wall
(dummy) particles enter with the state set by :mod:`solver.sph.boundary`.

Units: positions m, velocities m s-1, densities kg m-3, pressures Pa, masses kg (unit depth).
"""

import math

import numpy as np

from ._numba import JIT, JIT_PAIRS, fmax, njit, prange
from .kernel import SUPPORT, w_and_grad

#: eta^2 = ETA2_FACTOR * h^2 regularises 1/r^2 in Pi and the time-step limit
ETA2_FACTOR = 0.01
#: particles per scheduling chunk for the pair loops (``numba.parallel_chunksize``, set by the
#: caller: set in jitted code it would stop the caching). The list lengths vary (free surface,
#: walls), chunks taken in turn balance the threads; each i is computed alone, so the result does
#: not depend on it. Measured at dx = 3 mm: 1 -> 2 threads 1.93x with 64, 1.68x with the default
#: even split (benchmarks/micro_rates.py)
PAIR_CHUNK = 64


@njit(**JIT)
def continuity_ij(rho_i, vol_j, uij, vij, gx, gy):
    """Term of eq. (2): rho_i * (m_j/rho_j) * (v_i - v_j) . nabla_i W_ij  [kg m-3 s-1]."""
    return rho_i * vol_j * (uij * gx + vij * gy)


@njit(**JIT)
def diffusion_ij(rho_i, m_j, drho_h, vol_j, w_ij, delta, h, c0):
    """Term of eq. (5): 2 delta h c0 psi_ij (x_j - x_i).nabla_i W_ij / |x_ij|^2 * m_j/rho_j.

    psi_ij = (rho_j - rho_i) - drho_h with drho_h = rho^H_j - rho^H_i the hydrostatic density
    difference of the pair (Fourtakas et al. 2019, Comput. Fluids 190, 346; drho_h = 0 gives the
    plain Molteni & Colagrossi 2009 form of the paper). For the Gaussian of eq. (1),
    (x_j - x_i).nabla_i W_ij / |x_ij|^2 = 2 W_ij / h^2 exactly, so the term needs no division;
    psi_ij vol_j is written m_j - (rho_i + drho_h) vol_j (vol_j = m_j/rho_j: no rho_j per pair).
    ``delta`` is dimensionless; the paper's dimensional delta [m2] is delta * m_j/rho_j.
    Units kg m-3 s-1.
    """
    return 4.0 * delta * c0 / h * (m_j - (rho_i + drho_h) * vol_j) * w_ij


@njit(**JIT)
def artificial_viscosity_ij(mu_ij, m_j, inv_rho_i, vol_j, c0, alpha, beta):
    """m_j times the Monaghan artificial viscosity Pi_ij [m5 kg-1 s-2] (Monaghan & Gingold 1983)
    of eq. (3), in kg m3 kg-1 s-2 per unit depth = m_j Pi_ij.

    Pi = (-alpha c0 mu + beta mu^2) / rho_ij with mu = min(h v_ij.x_ij / (r^2 + eta^2), 0), so
    Pi = 0 for receding pairs (branch-free). The pair density enters as the mean of 1/rho
    (= 1/rho_ij to second order in the ~1 % density variation, and no division per pair):
    m_j / rho_ij = (m_j / rho_i + vol_j) / 2. The pair-mean sound speed is c0
    (|rho/rho0 - 1| ~ 1 % changes c by ~ 3 %).
    """
    return (-alpha * c0 * mu_ij + beta * mu_ij * mu_ij) * 0.5 * (m_j * inv_rho_i + vol_j)


@njit(**JIT)
def momentum_ij(mprho2_j, m_j, prho2_i, mpi_ij, gx, gy):
    """Term of eq. (3): -m_j (p_j/rho_j^2 + p_i/rho_i^2 + Pi_ij) nabla_i W_ij  [m s-2].

    prho2 = p / rho^2 [m5 kg-1 s-2] and mprho2_j = m_j p_j / rho_j^2 are precomputed per
    particle, mpi_ij = m_j Pi_ij comes from :func:`artificial_viscosity_ij`.
    """
    f = -(mprho2_j + m_j * prho2_i + mpi_ij)
    return f * gx, f * gy


@njit(**JIT_PAIRS)
def fluid_rates(x, y, u, v, rho, p, nbr, cnt,
                xw, yw, uw, vw, rhow, pw, nbrw, cntw,
                m, vol_w, h, c0, alpha, beta, delta, g, delta_wall, k_hydro,
                acc_x, acc_y, drho, visc_rate):
    """Fill the rates of every fluid particle i (eqs. 2, 3, 5) from fluid and wall neighbours.

    Diffusion eq. (5): coefficient ``delta`` for fluid pairs and ``delta_wall`` for fluid-wall
    pairs (0: walls take no part); the hydrostatic density difference of a pair is
    drho_h = k_hydro (y_i - y_j) (k_hydro = rho0 g / c0^2: the inverse of eq. (4) for the
    pressure rho0 g (y_i - y_j) to first order, Fourtakas et al. 2019; 0: the plain form).

    m[j] [kg m-1] are the fluid masses; a wall particle has the fixed volume vol_w [m2 per m]
    (its lattice cell) and the mass rhow[j] * vol_w. acc_x, acc_y [m s-2] include gravity (0, -g);
    drho [kg m-3 s-1] includes the diffusion term D_i (fluid and wall neighbours; wall densities carry the
    hydrostatic extrapolation); visc_rate[i] = max_j |h v_ij.x_ij / (r^2 + eta^2)|
    [m s-1] for the viscous time-step limit. The candidates j are the Verlet lists nbr[i, :cnt[i]]
    (fluid) and nbrw[i, :cntw[i]] (wall) of :mod:`solver.sph.neighbours`; only pairs with r < 3h enter.
    """
    supp2 = (SUPPORT * h) ** 2
    inv_h2 = 1.0 / (h * h)
    wnorm = 1.0 / (math.pi * h * h)
    eta2 = ETA2_FACTOR * h * h
    n = x.shape[0]
    nw = xw.shape[0]
    # per-particle factors (7 gathered values per fluid pair: x, y, u, v, vol, m, m p/rho^2)
    # (wall particles: m = rhow vol_w, vol = vol_w)
    inv_rho, vol, prho2, mprho2 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    mw, mprho2w = np.empty(nw), np.empty(nw)
    for i in prange(n):
        inv_rho[i] = 1.0 / rho[i]
        vol[i] = m[i] * inv_rho[i]
        prho2[i] = p[i] * inv_rho[i] * inv_rho[i]
        mprho2[i] = m[i] * prho2[i]
    for k in prange(nw):
        mw[k] = rhow[k] * vol_w
        mprho2w[k] = vol_w * pw[k] / rhow[k]
    for i in prange(n):
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi = v[i]
        rhoi = rho[i]
        inv_rhoi = inv_rho[i]
        pri = prho2[i]
        ax = 0.0
        ay = 0.0
        dr = 0.0
        vmax = 0.0
        # branch-free (SIMD) loops: a candidate outside the support gets w = 0, so every term of
        # the pair is exactly 0 and |mu| is masked out of the max
        for k in range(cnt[i]):
            j = nbr[i, k]
            rx = xi - x[j]
            ryy = yi - y[j]
            r2 = rx * rx + ryy * ryy
            inside = r2 < supp2
            w, gx, gy = w_and_grad(rx, ryy, r2, wnorm, inv_h2, inside)
            volj = vol[j]
            mj = m[j]
            uij = ui - u[j]
            vij = vi - v[j]
            dr += continuity_ij(rhoi, volj, uij, vij, gx, gy)
            dr += diffusion_ij(rhoi, mj, k_hydro * ryy, volj, w, delta, h, c0)
            mu = h * (uij * rx + vij * ryy) / (r2 + eta2)
            vmax = fmax(vmax, abs(mu) if inside else 0.0)
            mpij = artificial_viscosity_ij(min(mu, 0.0), mj, inv_rhoi, volj, c0, alpha, beta)
            fx, fy = momentum_ij(mprho2[j], mj, pri, mpij, gx, gy)
            ax += fx
            ay += fy
        for k in range(cntw[i]):
            j = nbrw[i, k]
            rx = xi - xw[j]
            ryy = yi - yw[j]
            r2 = rx * rx + ryy * ryy
            inside = r2 < supp2
            w, gx, gy = w_and_grad(rx, ryy, r2, wnorm, inv_h2, inside)
            mj = mw[j]
            dr += continuity_ij(rhoi, vol_w, ui, vi, gx, gy)  # the wall is at rest
            dr += diffusion_ij(rhoi, mj, k_hydro * ryy, vol_w, w, delta_wall, h, c0)
            uij = ui - uw[j]
            vij = vi - vw[j]
            mu = h * (uij * rx + vij * ryy) / (r2 + eta2)
            vmax = fmax(vmax, abs(mu) if inside else 0.0)
            mpij = artificial_viscosity_ij(min(mu, 0.0), mj, inv_rhoi, vol_w, c0, alpha, beta)
            fx, fy = momentum_ij(mprho2w[j], mj, pri, mpij, gx, gy)
            ax += fx
            ay += fy
        acc_x[i] = ax
        acc_y[i] = ay - g
        drho[i] = dr
        visc_rate[i] = vmax
