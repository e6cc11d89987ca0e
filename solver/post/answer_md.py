"""``results/answer.md``: the answer dataset (:mod:`solver.post.answer`) in sentences and tables.

Every number is read from the dataset; nothing is written by hand.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .answer import CANDIDATES, FORCE_CANDIDATES, UNCERTAIN_LIMIT
from .phases import PHASES


def _f(v, spec=".2f") -> str:
    v = float(v)
    return "n/a" if not math.isfinite(v) else format(v, spec)


def _band(ans, m, j) -> str:
    lo, hi = float(ans[f"{m}_lower"][j]), float(ans[f"{m}_upper"][j])
    if math.isfinite(lo) and math.isfinite(hi) and hi > lo:
        return f"{_f(ans[m][j])} [{_f(lo)}, {_f(hi)}]"
    return _f(ans[m][j])


def candidate_table(ans: xr.Dataset) -> list[tuple[str, float, float, int, str]]:
    """(metric, median GCI, median relative half-range, uncertain points, verdict), best first."""
    rows = []
    for m in CANDIDATES:
        if m not in ans or ans[m].dims != ("wall_distance",):
            continue
        gci = float(np.nanmedian(ans[f"{m}_gci"].values)) if np.isfinite(ans[f"{m}_gci"].values).any() else math.nan
        half = 0.5 * (ans[f"{m}_p97_5"] - ans[f"{m}_p2_5"]) / np.abs(ans[m])
        spread = float(np.nanmedian(half.values)) if np.isfinite(half.values).any() else math.nan
        n_unc = int(ans[f"{m}_uncertain"].sum())
        ok_gci = math.isfinite(gci) and gci <= UNCERTAIN_LIMIT
        ok_spread = not math.isfinite(spread) or spread <= UNCERTAIN_LIMIT
        verdict = "converges" if ok_gci and ok_spread else ("no GCI" if not math.isfinite(gci) else "too uncertain")
        rows.append((m, gci, spread, n_unc, verdict))
    rows.sort(key=lambda r: (r[4] != "converges", r[1] if math.isfinite(r[1]) else math.inf))
    return rows


def answer_markdown(ans: xr.Dataset) -> str:
    """The answer in a few sentences, the candidate metrics' convergence and a per-distance table."""
    L = ans["wall_distance"].values
    LH = ans["L_over_H"].values
    a = ans.attrs
    lines = ["# Wall loads after a dam break versus the wall distance", "",
             f"Study: {a.get('n_dx')} particle spacings "
             f"(finest dx = {1e3 * float(a.get('finest_dx', math.nan)):g} mm), "
             f"{a.get('n_members')} ensemble member(s), "
             f"filter period tau = {1e3 * float(a.get('tau', math.nan)):g} ms, "
             f"wall distances L = {L.min():g} ... {L.max():g} m (L/H = {LH.min():.2f} ... {LH.max():.2f}). "
             f"Phi = 2F/(rho0 g H^2); phases as in solver.post.phases (impact, run-up, fall-back).", ""]
    lines.append("## What it says")
    lines.append("")
    if "dominant_phase" in ans:
        names = [str(v) for v in ans["dominant_phase"].values]
        kinds = sorted(set(n for n in names if n))
        change = float(ans["phase_change_distance"])
        if len(kinds) == 1:
            lines.append(f"* The largest force comes in the **{kinds[0]}** phase at every distance studied.")
        elif math.isfinite(change):
            lines.append(f"* The phase carrying the largest force changes at L = {change:.2f} m "
                         f"(L/H = {change / (L[0] / LH[0]):.2f}): "
                         f"{', '.join(f'{x:g} m: {n}' for x, n in zip(L, names))}.")
    for m in ("Phi_fallback_max", "Phi_runup_max", "Phi_impact_max", "Phi_pair_fallback_max", "Phi_max"):
        if f"{m}_L_extreme" not in ans:
            continue
        Ls = float(ans[f"{m}_L_extreme"])
        if not math.isfinite(Ls):
            continue
        j = int(np.argmin(np.abs(L - Ls)))
        where = "inside the swept range" if float(ans[f"{m}_extreme_interior"]) > 0.5 else \
            "at an end of the swept range (no interior extreme found)"
        lines.append(f"* Largest `{m}` = {_band(ans, m, j)} at L = {Ls:g} m, {where}; distances whose band "
                     f"reaches it: {float(ans[f'{m}_L_extreme_lower']):g} ... "
                     f"{float(ans[f'{m}_L_extreme_upper']):g} m.")
    k = float(ans["power_law_exponent"])
    if math.isfinite(k):
        lo, hi = float(ans["power_law_exponent_lower"]), float(ans["power_law_exponent_upper"])
        lines.append(f"* First force peak: Phi_first_peak = {_f(ans['power_law_prefactor'], '.3g')} (L/H)^k with "
                     f"k = {_f(k)} [{_f(lo)}, {_f(hi)}].")
    lines += ["", "## Candidate metrics: grid convergence and ensemble spread", "",
              f"GCI over the three finest dx (relative; a metric 'converges' when its median GCI and its median "
              f"relative half-range are <= {UNCERTAIN_LIMIT:g}). Best first:", "",
              "| metric | median GCI | median relative half-range | points too uncertain | verdict |",
              "|---|---|---|---|---|"]
    for m, gci, spread, n_unc, verdict in candidate_table(ans):
        lines.append(f"| `{m}` | {_f(gci, '.3f')} | {_f(spread, '.3f')} | {n_unc} / {L.size} | {verdict} |")
    cols = [f"Phi_{p}_max" for p in PHASES if f"Phi_{p}_max" in ans] + \
        [m for m in ("Phi_first_peak", "P_corner_impact_max") if m in ans]
    lines += ["", "## Per distance (median [band] at the finest dx)", "",
              "| L [m] | L/H | " + " | ".join(f"`{c}`" for c in cols) + " | dominant phase |",
              "|---|---|" + "---|" * len(cols) + "---|"]
    for j in range(L.size):
        dom = str(ans["dominant_phase"].values[j]) if "dominant_phase" in ans else ""
        lines.append(f"| {L[j]:g} | {LH[j]:.2f} | " + " | ".join(_band(ans, c, j) for c in cols) + f" | {dom} |")
    lines += ["", "Bands: the ensemble's 2.5-97.5 % range and +-GCI around the median, whichever is wider. "
              "Force metrics are listed in FORCE_CANDIDATES of solver.post.answer "
              f"({len(FORCE_CANDIDATES)} candidates)."]
    return "\n".join(lines) + "\n"
