"""Grid convergence over the particle spacing dx (Celik et al. 2008): order, extrapolation, GCI."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import xarray as xr


def grid_convergence(h: Sequence[float], f: Sequence[float], safety: float = 1.25,
                     max_iter: int = 100) -> dict[str, float]:
    """Observed order, Richardson extrapolation and fine-grid GCI of the three finest grids.

    Celik et al. (2008, J. Fluids Eng. 130, 078001) procedure for possibly non-constant refinement
    ratios: h1 < h2 < h3, r21 = h2/h1, r32 = h3/h2, e21 = f2 - f1, e32 = f3 - f2,
    p = |ln|e32/e21| + q(p)| / ln r21 with q(p) = ln((r21^p - s)/(r32^p - s)), s = sign(e32/e21);
    f_ext = (r21^p f1 - f2)/(r21^p - 1); GCI_fine = Fs |(f1 - f2)/f1| / (r21^p - 1).
    Returns NaNs (and ``oscillatory`` = 1 for s < 0) where it does not apply.
    """
    nan = float("nan")
    res = {"order": nan, "extrapolated": nan, "gci_fine": nan, "oscillatory": nan}
    pts = sorted((float(a), float(b)) for a, b in zip(h, f) if np.isfinite(a) and np.isfinite(b))
    if len(pts) < 3:
        return res
    (h1, f1), (h2, f2), (h3, f3) = pts[:3]
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    if r21 <= 1 or r32 <= 1 or e21 == 0 or e32 == 0:
        return res
    s = float(np.sign(e32 / e21))
    res["oscillatory"] = float(s < 0)
    p = abs(math.log(abs(e32 / e21))) / math.log(r21)
    for _ in range(max_iter):
        try:
            q = math.log((r21 ** p - s) / (r32 ** p - s))
        except (ValueError, ZeroDivisionError):
            return res
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-10:
            p = p_new
            break
        p = p_new
    if not math.isfinite(p) or p <= 0:
        return res
    rp = r21 ** p
    res["order"] = p
    res["extrapolated"] = (rp * f1 - f2) / (rp - 1)
    res["gci_fine"] = safety * abs((f1 - f2) / f1) / (rp - 1) if f1 != 0 else nan
    return res


CONVERGENCE_VARIABLES = ("Phi_max", "Phi_first_peak", "P_corner_max")


def add_convergence(study: xr.Dataset, variables: Sequence[str] = CONVERGENCE_VARIABLES) -> xr.Dataset:
    """Add ``<var>_order``, ``<var>_extrapolated``, ``<var>_gci`` (over dx) when >= 3 dx are swept."""
    if study.sizes.get("dx", 0) < 3:
        return study
    for var in variables:
        if var not in study:
            continue
        da = study[var]
        others = [d for d in da.dims if d != "dx"]
        stacked = da.transpose("dx", *others).values.reshape(da.sizes["dx"], -1)
        h = study["dx"].values
        out = {k: np.full(stacked.shape[1], np.nan) for k in ("order", "extrapolated", "gci_fine")}
        for j in range(stacked.shape[1]):
            r = grid_convergence(h, stacked[:, j])
            for k in out:
                out[k][j] = r[k]
        shape = [da.sizes[d] for d in others]
        u = da.attrs.get("units", "1")
        study[f"{var}_order"] = (others, out["order"].reshape(shape), {
            "units": "1", "long_name": f"observed order of convergence of {var} in dx (three finest dx, "
            "Celik et al. 2008)"})
        study[f"{var}_extrapolated"] = (others, out["extrapolated"].reshape(shape), {
            "units": u, "long_name": f"Richardson extrapolation of {var} to dx -> 0"})
        study[f"{var}_gci"] = (others, out["gci_fine"].reshape(shape), {
            "units": "1", "long_name": f"grid convergence index of {var} on the finest dx (relative, "
            "safety factor 1.25)"})
    return study
