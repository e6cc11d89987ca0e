"""solver.plots.study: every study figure renders from synthetic study data."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from solver.io import write_dataset
from solver.post.aggregate import aggregate

from synthetic import *  # noqa: F403

# ---------------------------------------------------------------------------------------------
# figures (Agg, from synthetic study data)
# ---------------------------------------------------------------------------------------------
def test_figures(tmp_path):
    from solver.plots import study as figures

    st = aggregate(synthetic_metrics(dxs=(0.03, 0.025, 0.02), taus=(0.002, 0.004)), ["dx", "wall_distance"])
    st.attrs["sweep_dims"] = "dx wall_distance tau"
    for name in ("peaks_vs_distance", "force_history", "tau_sensitivity", "dx_convergence"):
        p = getattr(figures, name)(st, tmp_path / f"{name}.png", dpi=50)
        assert p.stat().st_size > 1000
    runs = []
    for k, L in enumerate((0.8, 1.01)):
        ds, _ = synthetic_filtered(wall_distance=L)
        path = tmp_path / f"f{k}.nc"
        write_dataset(ds, path)
        runs.append(path)
    p = figures.pressure_maps(runs, tmp_path / "map.png", labels=["L = 0.8 m", "L = 1.01 m"], tau=0.002, dpi=50)
    assert p.stat().st_size > 1000


