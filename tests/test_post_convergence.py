"""solver.post.convergence: observed order, extrapolation and GCI (Celik et al. 2008)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from solver.post.convergence import grid_convergence

# ---------------------------------------------------------------------------------------------
# grid convergence
# ---------------------------------------------------------------------------------------------
def test_grid_convergence_recovers_order():
    h = np.array([0.003, 0.0042, 0.006])
    f = 1.0 + 5.0 * h ** 2
    r = grid_convergence(h, f)
    assert r["order"] == pytest.approx(2.0, rel=1e-6)
    assert r["extrapolated"] == pytest.approx(1.0, rel=1e-9)
    assert r["gci_fine"] > 0 and r["oscillatory"] == 0
    assert np.isnan(grid_convergence(h[:2], f[:2])["order"])


