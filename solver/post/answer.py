"""The study's answer: wall loads per phase versus the wall distance, with their uncertainty.

From ``results/study.nc`` at one filter period tau, for each candidate metric (:data:`CANDIDATES`:
the per-phase force peaks and impulses of both forces, the first force peak, the corner pressure
and ``Phi_max``), along ``wall_distance`` (and L/H):

* ``<m>``, ``<m>_p2_5``, ``<m>_p97_5``: the ensemble median and 2.5-97.5 % range at the finest dx
  (no ``member`` dimension: the single run and NaN range);
* ``<m>_gci``, ``<m>_order``: the grid-convergence index (relative, Celik et al. 2008) and the
  observed order over the three finest dx of the ensemble median (NaN with fewer than 3 dx or where
  :func:`solver.post.convergence.grid_convergence` does not apply);
* ``<m>_lower``/``<m>_upper``: the combined band (ensemble range and +-GCI around the median);
* ``<m>_uncertain``: 1 where there is no GCI, or the GCI or the relative half-range exceeds
  :data:`UNCERTAIN_LIMIT`, i.e. a trend through that point cannot be called;
* for every force metric: the distance of its extreme (largest median) and an interval: the
  distances whose upper band reaches the extreme's lower band (``<m>_L_extreme``,
  ``_L_extreme_lower``, ``_L_extreme_upper``, ``_extreme_interior``: 0 when it lies at an end of
  the sweep, so that no extreme inside the swept range was found);
* the power law Phi_first_peak = a (L/H)^k fitted in log-log to the medians, with the exponent's
  interval from the members' own fits (>= 3 members) or +-2 standard errors of the fit;
* ``dominant_phase``: the phase whose force peak is largest at each distance, and
  ``phase_change_distance``: where it changes (the "qualitative change" the paper asks about).

Numpy/xarray only; :func:`solver.post.answer_md.answer_markdown` writes the same in sentences and a table.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import xarray as xr

from .convergence import FLAGS, convergence_over_dx
from .phases import PHASES
from .signals import select_tau

#: Candidate force metrics (the phase peaks and impulses of both forces, the first peak, Phi_max).
FORCE_CANDIDATES = tuple(f"{f}_{p}_{k}" for f in ("Phi", "Phi_pair") for p in PHASES
                         for k in ("max", "impulse")) + ("Phi_first_peak", "Phi_pair_first_peak", "Phi_max")
#: Every candidate metric of the answer.
CANDIDATES = FORCE_CANDIDATES + tuple(f"P_corner_{p}_max" for p in PHASES)
#: Relative GCI or relative half-range above which a point's trend cannot be called.
UNCERTAIN_LIMIT = 0.2
#: Metric of the power-law fit.
POWER_LAW_METRIC = "Phi_first_peak"


def _finest_stats(da: xr.DataArray) -> tuple[xr.DataArray, xr.DataArray, xr.DataArray]:
    fine = da.sel(dx=da["dx"].min())
    if "member" in fine.dims and fine.sizes["member"] > 1:
        q = fine.quantile([0.025, 0.5, 0.975], dim="member", skipna=True)
        several = fine.notnull().sum("member") >= 2  # a range needs two members that ran here
        return (q.sel(quantile=0.5, drop=True), q.sel(quantile=0.025, drop=True).where(several),
                q.sel(quantile=0.975, drop=True).where(several))
    if "member" in fine.dims:
        fine = fine.isel(member=0, drop=True)
    return fine, xr.full_like(fine, np.nan), xr.full_like(fine, np.nan)


def _gci(da: xr.DataArray) -> tuple[xr.DataArray, xr.DataArray, xr.DataArray]:
    med = da.median("member", skipna=True) if "member" in da.dims else da
    conv = convergence_over_dx(med)
    return conv["gci_fine"], conv["order"], conv["flag"]


def _extreme(L: np.ndarray, med: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float, float, float]:
    ok = np.isfinite(med)
    if not ok.any():
        return (math.nan,) * 4
    k = int(np.nanargmax(np.where(ok, med, -np.inf)))
    floor = lo[k] if np.isfinite(lo[k]) else med[k]
    top = np.where(np.isfinite(hi), hi, med)
    reach = ok & (top >= floor)
    return float(L[k]), float(L[reach].min()), float(L[reach].max()), float(0 < k < L.size - 1)


def _fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """log y = log a + k log x: (k, a, standard error of k); NaN with fewer than 3 points."""
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if ok.sum() < 3:
        return math.nan, math.nan, math.nan
    X, Y = np.log(x[ok]), np.log(y[ok])
    A = np.vstack([X, np.ones_like(X)]).T
    (k, b), *_ = np.linalg.lstsq(A, Y, rcond=None)
    n = X.size
    se = math.nan
    if n > 2:
        resid = Y - (k * X + b)
        se = float(math.sqrt(np.sum(resid ** 2) / (n - 2) / np.sum((X - X.mean()) ** 2)))
    return float(k), float(math.exp(b)), se


def _attrs(units, long_name):
    return {"units": units, "long_name": long_name}


def build_answer(study: xr.Dataset, tau=None, candidates: Sequence[str] = CANDIDATES) -> xr.Dataset:
    """The answer dataset of the module docstring from a study dataset (at filter period ``tau``
    [s], exact, default the study's first tau; see :func:`solver.post.signals.select_tau`)."""
    st, tau_used = select_tau(study, tau)
    H = float(st.attrs.get("column_height", 0.3))
    L = np.asarray(st["wall_distance"].values, dtype=float)
    out = xr.Dataset(coords={"wall_distance": ("wall_distance", L, _attrs("m", "distance from the water "
                                                                           "column to the downstream wall")),
                             "L_over_H": ("wall_distance", L / H, _attrs("1", "wall distance over the column "
                                                                          "height L/H"))})
    out.attrs.update({
        "title": "dambreak-sph: wall loads per phase versus wall distance, with uncertainty",
        "Conventions": "CF-1.8", "tau": tau_used, "tau_units": "s",
        "finest_dx": float(st["dx"].min()), "finest_dx_units": "m", "n_dx": int(st.sizes["dx"]),
        "n_members": int(st.sizes.get("member", 1)), "uncertain_limit": UNCERTAIN_LIMIT,
        "source": "solver.post.answer.build_answer from results/study.nc",
        "comment": "medians and 2.5-97.5 % ranges over ensemble members at the finest dx; GCI over the "
                   "three finest dx (Celik et al. 2008); phases: solver.post.phases",
    })
    present = [m for m in candidates if m in st]
    for m in present:
        da = st[m]
        long = da.attrs.get("long_name", m)
        med, lo, hi = _finest_stats(da)
        gci, order, flag = _gci(da)
        out[m] = med.assign_attrs(_attrs("1", f"{long}: ensemble median at the finest dx"))
        out[f"{m}_p2_5"] = lo.assign_attrs(_attrs("1", f"{long}: 2.5 % of the ensemble at the finest dx"))
        out[f"{m}_p97_5"] = hi.assign_attrs(_attrs("1", f"{long}: 97.5 % of the ensemble at the finest dx"))
        out[f"{m}_gci"] = gci.assign_attrs(_attrs("1", f"grid convergence index of {m} (relative, fine grid)"))
        out[f"{m}_order"] = order.assign_attrs(_attrs("1", f"observed order of convergence of {m} in dx"))
        out[f"{m}_convergence_flag"] = flag.assign_attrs({
            "long_name": f"grid-convergence class of {m} over the three finest dx",
            "flag_values": np.array(sorted(FLAGS), "i1"), "flag_meanings": " ".join(FLAGS[k] for k in sorted(FLAGS))})
        band = np.abs(med) * gci.fillna(0.0)
        out[f"{m}_lower"] = xr.concat([lo, med - band], "k").min("k", skipna=True).assign_attrs(
            _attrs("1", f"lower end of {m}'s band: ensemble 2.5 % and median - GCI |median|"))
        out[f"{m}_upper"] = xr.concat([hi, med + band], "k").max("k", skipna=True).assign_attrs(
            _attrs("1", f"upper end of {m}'s band: ensemble 97.5 % and median + GCI |median|"))
        half = 0.5 * (hi - lo) / np.abs(med)
        uncertain = gci.isnull() | (gci > UNCERTAIN_LIMIT) | (half > UNCERTAIN_LIMIT)
        out[f"{m}_uncertain"] = uncertain.astype("i1").assign_attrs(
            {"long_name": f"1: the GCI or the ensemble spread of {m} exceeds uncertain_limit (or no GCI)",
             "flag_values": np.array([0, 1], "i1"), "flag_meanings": "trend_callable too_uncertain"})
        if m in FORCE_CANDIDATES and out[m].dims == ("wall_distance",):
            Ls, lo_L, hi_L, interior = _extreme(L, out[m].values, out[f"{m}_lower"].values, out[f"{m}_upper"].values)
            out[f"{m}_L_extreme"] = xr.DataArray(Ls, attrs=_attrs("m", f"wall distance of the largest {m}"))
            out[f"{m}_L_extreme_lower"] = xr.DataArray(lo_L, attrs=_attrs("m", f"smallest distance whose band "
                                                                               f"reaches the largest {m}"))
            out[f"{m}_L_extreme_upper"] = xr.DataArray(hi_L, attrs=_attrs("m", f"largest distance whose band "
                                                                               f"reaches the largest {m}"))
            out[f"{m}_extreme_interior"] = xr.DataArray(interior, attrs={
                "units": "1", "long_name": f"1: the largest {m} lies inside the swept distances, 0: at an end"})
    _power_law(st, out, L / H)
    _dominant_phase(out, L)
    return out


def _power_law(st: xr.Dataset, out: xr.Dataset, x: np.ndarray) -> None:
    nan = math.nan
    k = a = lo = hi = nan
    if POWER_LAW_METRIC in out and out[POWER_LAW_METRIC].dims == ("wall_distance",):
        k, a, se = _fit(x, out[POWER_LAW_METRIC].values)
        fine = st[POWER_LAW_METRIC].sel(dx=st["dx"].min())
        if "member" in fine.dims and fine.sizes["member"] >= 3:
            ks = [_fit(x, fine.isel(member=j).values)[0] for j in range(fine.sizes["member"])]
            ks = np.asarray([v for v in ks if np.isfinite(v)])
            if ks.size >= 3:
                lo, hi = (float(v) for v in np.percentile(ks, [2.5, 97.5]))
        elif math.isfinite(se):
            lo, hi = k - 2 * se, k + 2 * se
    out["power_law_exponent"] = xr.DataArray(k, attrs=_attrs("1", f"exponent k of {POWER_LAW_METRIC} = a (L/H)^k "
                                                                  "(log-log least squares on the medians)"))
    out["power_law_exponent_lower"] = xr.DataArray(lo, attrs=_attrs("1", "lower end of k's interval (2.5 % of "
                                                                         "the members' fits, or k - 2 SE)"))
    out["power_law_exponent_upper"] = xr.DataArray(hi, attrs=_attrs("1", "upper end of k's interval"))
    out["power_law_prefactor"] = xr.DataArray(a, attrs=_attrs("1", "prefactor a of the power law"))


def _dominant_phase(out: xr.Dataset, L: np.ndarray) -> None:
    peaks = [f"Phi_{p}_max" for p in PHASES]
    if not all(p in out and out[p].dims == ("wall_distance",) for p in peaks):
        return
    vals = np.stack([out[p].values for p in peaks])  # phase, wall_distance
    has = np.isfinite(vals).any(axis=0)
    idx = np.argmax(np.where(np.isfinite(vals), vals, -np.inf), axis=0)
    names = np.array([PHASES[i] if ok else "" for i, ok in zip(idx, has)], dtype=object)
    out["dominant_phase"] = xr.DataArray(names, dims="wall_distance", attrs={
        "long_name": "phase whose force peak Phi_<phase>_max (median) is the largest at this distance"})
    change = math.nan
    for j in range(1, L.size):
        if names[j] and names[j - 1] and names[j] != names[j - 1]:
            change = 0.5 * (L[j] + L[j - 1])
            break
    out["phase_change_distance"] = xr.DataArray(change, attrs=_attrs(
        "m", "first distance where the dominant phase changes (midpoint of the two distances; NaN: none)"))
