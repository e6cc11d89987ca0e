"""Fluid leaving the open tank over a wall top (overtopping), and the wall-penetration check.

The tank is open: a fluid particle whose centre is past a wall face (x < 0 or x > x_wall) by more
than it is below the wall top (y = tank_height) has gone over that wall (:func:`over_the_top`). It leaves the
simulation (as DualSPHysics excludes the particles that leave its domain) and is counted: its mass
goes to the overtopped mass, a result of the run, not an error. The time loop checks at every
Verlet-list rebuild (a particle has moved at most skin/2 = 0.15 h since the last one) and drops the
overtopped particles from its arrays before it sorts them by cell; a run stops only when the
overtopped mass exceeds ``numerics.max_overtopped_fraction`` of the column's mass.

Before issue 18 an overtopped particle stayed in the neighbour grid (whose cells reach past the
walls' outer faces and up to twice the tank height), fell down the outer face of the downstream
wall and was reported "through the bed" when it dropped below the bed layers: the wall itself
did not leak. A particle below the wall top and beyond a wall's dummy layers (x < -n_l dx,
x > x_wall + n_l dx or y < -n_l dx) that is not over the top has gone *through* that wall or the
bed: still an error.
"""

from __future__ import annotations

import math

import numpy as np


def over_the_top(x, y, x_wall, top):
    """Mask of the fluid particles [x, y in m] that have passed over a wall top: past a wall face
    (x < 0 or x > x_wall) by more than they are below the top, b > max(top - y, 0) with
    b = max(-x, x - x_wall): above the top (y >= top), or round the crest, the convex corner of
    a wall n_l dx thick, on the far side of its diagonal from the inner top corner. Before issue
    18's fix a jet that wrapped round the crest with its centre 0.1-0.9 dx below the top, then slid
    down the outer face, was taken for a particle through the wall."""
    b = np.maximum(-x, x - x_wall)
    return (b > 0.0) & (b > top - y)


def through_a_wall(x, y, x_wall, depth):
    """Mask of the fluid particles beyond the dummy layers of a wall or the bed (``depth`` = n_l dx
    behind each face): a numerical failure (NaN positions included)."""
    inside = (x >= -depth) & (x <= x_wall + depth) & (y >= -depth)
    return ~inside


def penetration(x, y, x_wall, top):
    """Deepest fluid particle centre inside a wall or the bed [m]: the largest distance from a
    centre to the region the fluid may occupy (the tank, 0 <= x <= x_wall, y >= 0, and everything
    above the wall tops, y >= top); 0 when all centres lie there. Behind a side wall below its top
    the depth is min(distance behind the face, distance below the top); in a corner block it is the
    distance to the corner. A centre on a face reads 0; the initial lattice keeps dx/2 from it.
    Returns (depth, index of the deepest particle; -1 when there are none)."""
    bx = np.maximum(np.maximum(-x, x - x_wall), 0.0)  # behind a side wall's face
    by = np.maximum(-y, 0.0)                          # below the bed
    side = np.where(by > 0.0, bx, np.minimum(bx, np.maximum(top - y, 0.0)))
    depth = np.hypot(side, by)
    if not depth.size:
        return 0.0, -1
    k = int(np.argmax(depth))
    return float(depth[k]), k


class Overtopped:
    """Running total of the fluid that left over a wall top: mass [kg m-1] (per unit depth), count,
    and the time of the first loss."""

    def __init__(self, mass_total, max_fraction):
        self.mass_total = float(mass_total)
        self.max_fraction = float(max_fraction)
        self.mass = 0.0
        self.count = 0
        self.t_first = math.nan

    def remove(self, gone, t, m):
        """Count the particles of mask ``gone`` (masses ``m``) lost at time ``t`` [s]; returns
        the index array of the particles that stay."""
        self.mass += float(np.sum(m[gone]))
        self.count += int(np.count_nonzero(gone))
        if not self.t_first == self.t_first:
            self.t_first = float(t)
        return np.flatnonzero(~gone)

    @property
    def fraction(self):
        """Overtopped mass / the column's mass."""
        return self.mass / self.mass_total

    def exceeded(self):
        """True when the overtopped mass exceeds max_fraction of the column's."""
        return self.fraction > self.max_fraction


def in_initial_order(ids, n0, a):
    """``a`` (one value per remaining particle, identities ``ids``) in initial particle order,
    length n0, NaN for the particles that have left over a wall."""
    out = np.full(n0, np.nan)
    out[ids] = a
    return out
