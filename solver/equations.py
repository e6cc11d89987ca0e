"""Rates of change of the fluid particles: continuity eq. (2) with diffusion eq. (5), momentum eq. (3).

Pair terms are small inlined functions (suffix ``_ij``); :func:`fluid_rates` gathers them over
the neighbours j of every fluid particle i (``prange`` over i, writing only index i). Wall
(dummy) particles enter with the state set by :mod:`solver.boundary`.

Units: positions m, velocities m s-1, densities kg m-3, pressures Pa, masses kg (unit depth).
"""

import math

from ._numba import JIT, JIT_PARALLEL, njit, prange
from .kernel import SUPPORT
from .neighbours import cell_of, row_range

#: eta^2 = ETA2_FACTOR * h^2 regularises 1/r^2 in Pi and the time-step limit
ETA2_FACTOR = 0.01


@njit(**JIT)
def continuity_ij(rho_i, vol_j, uij, vij, gx, gy):
    """Term of eq. (2): rho_i * (m_j/rho_j) * (v_i - v_j) . nabla_i W_ij  [kg m-3 s-1]."""
    return rho_i * vol_j * (uij * gx + vij * gy)


@njit(**JIT)
def diffusion_ij(rho_i, rho_j, vol_j, rx, ry, r2, gx, gy, delta, h, c0):
    """Term of eq. (5): 2 delta h c0 (rho_j - rho_i) (x_j - x_i).nabla_i W_ij / |x_ij|^2 * m_j/rho_j.

    ``delta`` is dimensionless (Molteni & Colagrossi 2009); the paper's dimensional delta [m2]
    is delta * m_j/rho_j. Units kg m-3 s-1.
    """
    return 2.0 * delta * h * c0 * (rho_j - rho_i) * (-(rx * gx + ry * gy)) / r2 * vol_j


@njit(**JIT)
def artificial_viscosity_ij(uij, vij, rx, ry, r2, rho_i, rho_j, c0, h, alpha, beta):
    """Monaghan artificial viscosity Pi_ij [m5 kg-1 s-2] (Monaghan & Gingold 1983), used in eq. (3).

    Pi = (-alpha c0 mu + beta mu^2) / rho_ij for approaching pairs (v_ij . x_ij < 0), else 0,
    with mu = h v_ij.x_ij / (r^2 + eta^2) and rho_ij the pair mean. The pair-mean sound speed
    is taken as c0 (weakly compressible: |rho/rho0 - 1| ~ 1 % changes c by ~ 3 %).
    """
    vr = uij * rx + vij * ry
    if vr >= 0.0:
        return 0.0
    mu = h * vr / (r2 + ETA2_FACTOR * h * h)
    return (-alpha * c0 * mu + beta * mu * mu) / (0.5 * (rho_i + rho_j))


@njit(**JIT)
def momentum_ij(m_j, p_i, rho_i, p_j, rho_j, pi_ij, gx, gy):
    """Term of eq. (3): -m_j (p_j/rho_j^2 + p_i/rho_i^2 + Pi_ij) nabla_i W_ij  [m s-2]."""
    f = -m_j * (p_j / (rho_j * rho_j) + p_i / (rho_i * rho_i) + pi_ij)
    return f * gx, f * gy


@njit(**JIT_PARALLEL)
def fluid_rates(x, y, u, v, rho, p, cell_start,
                xw, yw, uw, vw, rhow, pw, cell_start_w,
                x0, y0, inv_cell, ncx, ncy,
                m, vol_w, h, c0, alpha, beta, delta, g,
                acc_x, acc_y, drho, visc_rate):
    """Fill the rates of every fluid particle i (eqs. 2, 3, 5) from fluid and wall neighbours.

    m[j] [kg m-1] are the fluid masses; a wall particle has the fixed volume vol_w [m2 per m]
    (its lattice cell) and the mass rhow[j] * vol_w. acc_x, acc_y [m s-2] include gravity (0, -g); drho [kg m-3 s-1] includes the diffusion
    term D_i (fluid and wall neighbours; wall densities carry the hydrostatic extrapolation); visc_rate[i] = max_j |h v_ij.x_ij / (r^2 + eta^2)|
    [m s-1] for the viscous time-step limit. Both particle sets must be sorted by cell.
    """
    supp2 = (SUPPORT * h) ** 2
    inv_h2 = 1.0 / (h * h)
    wnorm = 1.0 / (math.pi * h * h)
    eta2 = ETA2_FACTOR * h * h
    for i in prange(x.shape[0]):
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi = v[i]
        rhoi = rho[i]
        pi_ = p[i]
        ax = 0.0
        ay = 0.0
        dr = 0.0
        vmax = 0.0
        cx, cy = cell_of(xi, yi, x0, y0, inv_cell, ncx, ncy)
        for ry in range(max(cy - 1, 0), min(cy + 2, ncy)):
            j0, j1 = row_range(cell_start, cx, ry, ncx)
            for j in range(j0, j1):
                rx = xi - x[j]
                ryy = yi - y[j]
                r2 = rx * rx + ryy * ryy
                if r2 >= supp2 or r2 == 0.0:
                    continue
                fac = -2.0 * inv_h2 * wnorm * math.exp(-r2 * inv_h2)
                gx = fac * rx
                gy = fac * ryy
                rhoj = rho[j]
                mj = m[j]
                volj = mj / rhoj
                uij = ui - u[j]
                vij = vi - v[j]
                dr += continuity_ij(rhoi, volj, uij, vij, gx, gy)
                dr += diffusion_ij(rhoi, rhoj, volj, rx, ryy, r2, gx, gy, delta, h, c0)
                pij = artificial_viscosity_ij(uij, vij, rx, ryy, r2, rhoi, rhoj, c0, h, alpha, beta)
                fx, fy = momentum_ij(mj, pi_, rhoi, p[j], rhoj, pij, gx, gy)
                ax += fx
                ay += fy
                mu = abs(h * (uij * rx + vij * ryy) / (r2 + eta2))
                if mu > vmax:
                    vmax = mu
            j0, j1 = row_range(cell_start_w, cx, ry, ncx)
            for j in range(j0, j1):
                rx = xi - xw[j]
                ryy = yi - yw[j]
                r2 = rx * rx + ryy * ryy
                if r2 >= supp2 or r2 == 0.0:
                    continue
                fac = -2.0 * inv_h2 * wnorm * math.exp(-r2 * inv_h2)
                gx = fac * rx
                gy = fac * ryy
                rhoj = rhow[j]
                volj = vol_w
                dr += continuity_ij(rhoi, volj, ui, vi, gx, gy)  # the wall is at rest
                uij = ui - uw[j]
                vij = vi - vw[j]
                dr += diffusion_ij(rhoi, rhoj, volj, rx, ryy, r2, gx, gy, delta, h, c0)
                pij = artificial_viscosity_ij(uij, vij, rx, ryy, r2, rhoi, rhoj, c0, h, alpha, beta)
                fx, fy = momentum_ij(rhoj * vol_w, pi_, rhoi, pw[j], rhoj, pij, gx, gy)
                ax += fx
                ay += fy
                mu = abs(h * (uij * rx + vij * ryy) / (r2 + eta2))
                if mu > vmax:
                    vmax = mu
        acc_x[i] = ax
        acc_y[i] = ay - g
        drho[i] = dr
        visc_rate[i] = vmax
