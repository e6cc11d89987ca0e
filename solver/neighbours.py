"""O(N) neighbour search: a cell-linked list over a uniform grid of cells of size support/reach.

Particles are kept sorted by cell index c = cy * ncx + cx (a counting sort, rebuilt every
step as particles move), so the 2 reach + 1 cells (cx-reach .. cx+reach) of one grid row are
one contiguous index range: a particle's candidates are 2 reach + 1 ranges per particle set.
reach = 1 (cells of 3 h) measured faster than reach = 2 (fewer ranges outweigh 30 % more candidates).
"""

import numpy as np

from ._numba import JIT, njit


@njit(**JIT)
def cell_of(x, y, x0, y0, inv_cell, ncx, ncy):
    """Cell (cx, cy) of a point, or (-1, -1) outside the grid (NaN included)."""
    fx = (x - x0) * inv_cell
    fy = (y - y0) * inv_cell
    if not (fx >= 0.0 and fx < ncx and fy >= 0.0 and fy < ncy):
        return -1, -1
    return int(fx), int(fy)


@njit(**JIT)
def sort_by_cell(x, y, x0, y0, inv_cell, ncx, ncy, order, cell_start):
    """Counting sort of points by cell.

    Fills ``order`` (the permutation that sorts the points, stable) and ``cell_start``
    (length ncx*ncy + 1: points of cell c are order[cell_start[c]:cell_start[c+1]]).
    Returns the number of points outside the grid (they are not sorted in; 0 on success).
    """
    n = x.shape[0]
    ncell = ncx * ncy
    cell = np.empty(n, dtype=np.int64)
    cell_start[:] = 0
    outside = 0
    for i in range(n):
        cx, cy = cell_of(x[i], y[i], x0, y0, inv_cell, ncx, ncy)
        if cx < 0:
            outside += 1
            cell[i] = -1
        else:
            c = cy * ncx + cx
            cell[i] = c
            cell_start[c + 1] += 1
    if outside:
        return outside
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return 0


@njit(**JIT)
def row_range(cell_start, cx, ry, ncx, reach):
    """Index range [j0, j1) of the sorted points in cells (cx-reach .. cx+reach, ry)."""
    lo = cx - reach if cx > reach else 0
    hi = cx + reach if cx + reach < ncx else ncx - 1
    return cell_start[ry * ncx + lo], cell_start[ry * ncx + hi + 1]


@njit(**JIT)
def pairs_within(x, y, cell_start, x0, y0, inv_cell, ncx, ncy, reach, radius):
    """All pairs (i, j), i != j, with |x_i - x_j| < radius of points sorted by cell.

    Returns an (npairs, 2) int64 array. For tests and diagnostics: the kernels use the
    same row ranges inline.
    """
    r2max = radius * radius
    out = []
    for i in range(x.shape[0]):
        cx, cy = cell_of(x[i], y[i], x0, y0, inv_cell, ncx, ncy)
        for ry in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
            j0, j1 = row_range(cell_start, cx, ry, ncx, reach)
            for j in range(j0, j1):
                if j != i:
                    dx = x[i] - x[j]
                    dy = y[i] - y[j]
                    if dx * dx + dy * dy < r2max:
                        out.append((i, j))
    res = np.empty((len(out), 2), dtype=np.int64)
    for k in range(len(out)):
        res[k, 0] = out[k][0]
        res[k, 1] = out[k][1]
    return res


class Grid:
    """Uniform cell grid covering a box, for neighbours within ``radius`` (cells of radius/reach)."""

    def __init__(self, xmin, ymin, xmax, ymax, radius, reach=1):
        cell = radius / reach
        self.reach = int(reach)
        self.ncx = max(int(np.ceil((xmax - xmin) / cell)), 1)
        self.ncy = max(int(np.ceil((ymax - ymin) / cell)), 1)
        self.x0, self.y0 = float(xmin), float(ymin)
        self.inv_cell = 1.0 / cell
        self.xmax = self.x0 + self.ncx * cell
        self.ymax = self.y0 + self.ncy * cell

    @property
    def args(self):
        """(x0, y0, inv_cell, ncx, ncy, reach) as passed to the kernels."""
        return self.x0, self.y0, self.inv_cell, self.ncx, self.ncy, self.reach

    def sort(self, x, y):
        """(order, cell_start, n_outside) for points x, y."""
        order = np.empty(x.shape[0], dtype=np.int64)
        cell_start = np.zeros(self.ncx * self.ncy + 1, dtype=np.int64)
        outside = sort_by_cell(x, y, *self.args[:5], order, cell_start)
        return order, cell_start, outside
