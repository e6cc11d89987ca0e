"""The cell-linked list returns exactly the brute-force pair set."""

import numpy as np
import pytest

from solver.neighbours import Grid, pairs_within


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pairs_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    n, radius = 600, 0.07
    x = rng.uniform(0, 1.0, n)
    y = rng.uniform(0, 0.6, n)
    # a few exact duplicates and points on cell edges
    x[:5] = x[5:10]
    y[:5] = y[5:10]
    x[10:15] = 0.21
    grid = Grid(-0.01, -0.01, 1.01, 0.61, radius)
    order, cs, outside = grid.sort(x, y)
    assert outside == 0
    xs, ys = x[order], y[order]
    got = {(int(order[i]), int(order[j])) for i, j in pairs_within(xs, ys, cs, *grid.args, radius)}
    d2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
    bi, bj = np.nonzero(d2 < radius * radius)
    brute = {(int(i), int(j)) for i, j in zip(bi, bj) if i != j}
    assert got == brute


def test_sort_is_a_stable_permutation_and_reports_outside_points():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 1, 300)
    y = rng.uniform(0, 1, 300)
    grid = Grid(0, 0, 1, 1, 0.1)
    order, cs, outside = grid.sort(x, y)
    assert outside == 0
    assert sorted(order) == list(range(300))
    cells = (np.floor(y[order] * grid.inv_cell).astype(int) * grid.ncx
             + np.floor(x[order] * grid.inv_cell).astype(int))
    assert np.all(np.diff(cells) >= 0)
    assert cs[-1] == 300
    x[7] = 1.5
    y[8] = np.nan
    assert grid.sort(x, y)[2] == 2
