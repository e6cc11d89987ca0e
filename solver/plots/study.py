"""Parameter-study figures from ``results/study.nc`` (the P(Y, T) maps of the filtered runs:
:mod:`solver.plots.maps`, here under the name the workflow calls).

Every function draws on a :class:`matplotlib.figure.Figure` rendered by the Agg canvas (no
pyplot, no global backend switch), writes a PNG and returns the Figure. Non-dimensional
variables as in the paper (eqs. 10-13). The grid verdicts are the answer's
(:func:`solver.answer.stats.point_stats`: the medians over >= 4 dx judged against their noise).
"""

from __future__ import annotations

import itertools
from typing import Sequence

import matplotlib
import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from ..answer import stats as AS
from ..post import catalog
from ..post.signals import median_tau, select_tau
from .base import figure as _figure
from .base import save as _save
from .maps import map_scale, pressure_maps  # noqa: F401  (the workflow's fig_pressure_map calls them here)

LINESTYLES = ("-", "--", ":", "-.")
MARKERS = ("o", "s", "^", "D", "v", "P", "X")


def _other_dims(ds: xr.Dataset) -> list[str]:
    """Swept case keys besides dx and wall_distance (an ensemble's member is not one: figures
    show the members' median, :func:`_median_members`)."""
    dims = str(ds.attrs.get("sweep_dims", "dx wall_distance tau")).split()
    # a dimension the figure's dataset no longer has (c0_factor after :func:`_base`) is none of them
    return [d for d in dims if d not in ("dx", "wall_distance", "tau", "member") and d in ds.dims]


def _median_members(da: xr.DataArray) -> tuple[xr.DataArray, xr.DataArray | None, xr.DataArray | None]:
    """(median, lower, upper) over the ensemble members: the order-statistic interval of the median
    (:func:`solver.answer.stats.median_and_interval`, NaN with fewer than 2 members); no member
    dimension: (da, None, None)."""
    if "member" not in da.dims:
        return da, None, None
    if da.sizes["member"] == 1:
        return da.isel(member=0, drop=True), None, None
    med, lo, hi, _ = AS.median_and_interval(da)
    return med, lo, hi


def _base(study: xr.Dataset) -> xr.Dataset:
    """The study at its base c0 (the first of a swept c0_factor)."""
    return study.isel(c0_factor=0, drop=True) if "c0_factor" in study.dims else study


def _combos(da: xr.DataArray, dims: Sequence[str]):
    """(label, selection dict) for every combination of the values of ``dims``."""
    dims = [d for d in dims if d in da.dims]
    for vals in itertools.product(*(da[d].values for d in dims)):
        sel = dict(zip(dims, vals))
        yield ", ".join(_label(d, v) for d, v in sel.items()), sel


def _label(dim: str, value) -> str:
    if dim == "dx":
        return f"dx = {float(value) * 1e3:g} mm"
    if dim == "tau":
        return f"tau = {float(value) * 1e3:g} ms"
    if dim == "wall_distance":
        return f"L = {float(value):g} m"
    return f"{dim} = {float(value):g}"


def _tau(ds: xr.Dataset, tau) -> float:
    """The figure's single tau: ``tau`` (must be one of the study's), default the median."""
    if tau is None:
        return median_tau(ds["tau"].values)
    return select_tau(ds, tau)[1]


def _finest(ds: xr.Dataset) -> float:
    return float(ds["dx"].min())


PHI_LABEL = r"force $\Phi = 2F/(\rho_0 g H^2)$ [1]"
P_LABEL = r"pressure $P = p/(\rho_0 g H)$ [1]"
T_LABEL = r"time $T = t\sqrt{g/H}$ [1]"


def _legend_outside(fig, ax=None, **kw):
    """The legend of ``ax`` (default: the first axes' handles) to the right of the axes, outside
    the data."""
    ax = ax if ax is not None else fig.axes[0]
    handles, labels = ax.get_legend_handles_labels()
    return fig.legend(handles, labels, loc="outside right upper", fontsize=7, **kw)


def panels(study: xr.Dataset, forces_only: bool = False) -> list[tuple[str, str, str]]:
    """(variable, title, y label) of the study figures' panels: the metrics of role ``study_figure``
    (:mod:`solver.post.catalog`) in the study, a force's in Phi, a pressure's in P."""
    out = []
    for m in catalog.names("study_figure"):
        d = catalog.get(m)
        if m in study and not (forces_only and d.force is None):
            out.append((m, d.label, PHI_LABEL if d.force is not None else P_LABEL))
    return out


def _lines_by(ax, study, var, over, sel_fixed, colors, styles):
    """One line per value of ``over`` (dx or tau) of ``var`` vs wall distance at ``sel_fixed``, the
    members' median with their interval shaded where more than one member ran."""
    da, lo, hi = _median_members(study[var].sel(sel_fixed))
    runs = study[var].sel(sel_fixed).notnull().sum("member") if "member" in study[var].dims else None
    L = study["wall_distance"].values
    for v in da[over].values:
        y = da.sel({over: v})
        ax.plot(L, y.values, color=colors[v], ls=styles.get(v, "-"), marker="o", ms=3, label=_label(over, v))
        if lo is not None and int(runs.sel({over: v}).max()) > 1:
            ax.fill_between(L, lo.sel({over: v}).values, hi.sel({over: v}).values, color=colors[v], alpha=0.12, lw=0)


def peaks_vs_distance(study: xr.Dataset, path, *, tau=None, dpi: int = 120, **_) -> Figure:
    """The force panels (:func:`panels`) vs wall distance, split so that no panel has more than a few
    lines: the top row one line per dx at the figure's tau, the bottom row (with more than one tau)
    one line per tau at the finest dx; an ensemble: the members' median with its order-statistic
    interval shaded (other swept keys: their first value)."""
    study = _base(study)
    others = _other_dims(study)
    if others:
        study = study.isel({d: 0 for d in others})
    forces = panels(study, forces_only=True)
    tau = _tau(study, tau)
    rows = 2 if study.sizes.get("tau", 1) > 1 else 1
    fig = _figure(5.0 * len(forces) + 1.8, 3.6 * rows + 0.6, dpi)
    axes = np.atleast_2d(fig.subplots(rows, len(forces), squeeze=False))
    dxs, taus = np.sort(study["dx"].values)[::-1], np.sort(study["tau"].values)
    dx_col = {d: f"C{k}" for k, d in enumerate(dxs)}
    tau_col = {t: matplotlib.colormaps["viridis"](0.15 + 0.7 * k / max(len(taus) - 1, 1)) for k, t in enumerate(taus)}
    for c, (var, title, _) in enumerate(forces):
        _lines_by(axes[0, c], study, var, "dx", {"tau": tau}, dx_col, {})
        axes[0, c].set_title(f"{title}: per dx, {_label('tau', tau)}", fontsize=9)
        if rows == 2:
            _lines_by(axes[1, c], study, var, "tau", {"dx": _finest(study)}, tau_col, {})
            axes[1, c].set_title(f"{title}: per tau, {_label('dx', _finest(study))}", fontsize=9)
    for ax in axes.ravel():
        ax.set_xlabel("wall distance L [m]")
        ax.set_ylabel(PHI_LABEL)
        ax.axvline(1.01, color="0.7", lw=0.8, zorder=0)
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
    for r in range(rows):
        handles, labels = axes[r, 0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside right upper" if r == 0 else "outside right lower", fontsize=8)
    shade = "ensemble median, shaded: its order-statistic interval" if "member" in study.dims else "one run per point"
    fig.suptitle(f"peak force vs wall distance ({shade}; grey: L = 1.01 m, the Lobovsky tank)", fontsize=9)
    return _save(fig, path, dpi)


def force_history(study: xr.Dataset, path, *, tau=None, dpi: int = 120, **_) -> Figure:
    """The pair force and the sensor-array force Phi(T) of member 0 for every wall distance (one panel
    per dx; lower row aligned at T_impact): one draw of the ensemble, as the titles say."""
    from matplotlib.lines import Line2D

    study = _base(study)
    tau = _tau(study, tau)
    s = study.sel(tau=tau)
    others = _other_dims(study)
    if others:  # other swept keys: their first value
        s = s.isel({d: 0 for d in others})
    member = "one run"
    if "member" in s.dims:  # an ensemble: member 0 (it runs at every dx)
        s, member = s.isel(member=0), f"member 0 of {study.sizes['member']} (one draw)"
    dxs = np.sort(s["dx"].values)[::-1]
    fig = _figure(4.0 * len(dxs) + 2.2, 6.5, dpi)
    axes = np.atleast_2d(fig.subplots(2, len(dxs), sharey=True, squeeze=False))
    Ls = s["wall_distance"].values
    cmap = matplotlib.colormaps["viridis"]
    T = s["T"].values
    for j, dx in enumerate(dxs):
        for k, L in enumerate(Ls):
            r = s.sel(dx=dx, wall_distance=L)
            color = cmap(k / max(len(Ls) - 1, 1))
            axes[0, j].plot(T, r["Phi"].values, color=color, lw=1, label=_label("wall_distance", L))
            T0 = float(r["T_impact"])
            if np.isfinite(T0):
                axes[1, j].plot(T - T0, r["Phi"].values, color=color, lw=1)
                axes[1, j].plot(float(r["T_first_peak"]) - T0, float(r["Phi_first_peak"]), "v", color=color, ms=5)
                axes[1, j].plot(float(r["T_Phi_max"]) - T0, float(r["Phi_max"]), "^", color=color, ms=5)
        axes[0, j].set_title(f"{_label('dx', dx)}, {_label('tau', tau)}, {member}", fontsize=9)
        axes[0, j].set_xlabel(T_LABEL)
        axes[1, j].set_xlabel(r"time after impact $T - T_{impact}$ [1]")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
            ax.axhline(1.0, color="0.7", lw=0.8, zorder=0)
    axes[0, 0].set_ylabel("sensor-array " + PHI_LABEL)
    axes[1, 0].set_ylabel("sensor-array " + PHI_LABEL)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    handles += [
        Line2D([], [], color="0.3", ls="none", marker="v", ms=5),
        Line2D([], [], color="0.3", ls="none", marker="^", ms=5),
        Line2D([], [], color="0.7", lw=0.8),
    ]
    labels += ["first peak", "maximum", r"$\Phi$ = 1 (hydrostatic, depth H)"]
    fig.legend(handles, labels, loc="outside right upper", fontsize=7)
    return _save(fig, path, dpi)


def tau_sensitivity(study: xr.Dataset, path, *, dpi: int = 120, **_) -> Figure:
    """The peaks of :func:`panels` vs the filter period tau, finest dx, one line per wall distance (an
    ensemble: the members' median). With one tau there is no sensitivity to draw: each panel says so.
    (P_max at P1 is not a panel: P1, Y = 0.01, sits in the corner that the largest wall pressure covers.)"""
    study = _base(study)
    s = study.sel(dx=_finest(study))
    todo = panels(study)
    fig = _figure(3.7 * len(todo), 3.8, dpi)
    axes = np.atleast_1d(fig.subplots(1, len(todo), squeeze=False).ravel())
    taus = s["tau"].values * 1e3
    for ax, (var, title, ylabel) in zip(axes, todo):
        ax.set_xlabel(r"filter period $\tau$ [ms]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        if taus.size < 2:
            ax.text(
                0.5,
                0.5,
                f"one tau swept ({taus[0]:g} ms):\nno sensitivity to draw",
                ha="center",
                va="center",
                transform=ax.transAxes,
                fontsize=9,
            )
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        da = _median_members(s[var].isel(sensor=0) if "sensor" in s[var].dims else s[var])[0]
        for k, (label, sel) in enumerate(_combos(da, ["wall_distance", *_other_dims(study)])):
            ax.plot(taus, da.sel(sel).transpose("tau").values, marker=MARKERS[k % len(MARKERS)], ms=4, label=label)
        ax.set_xscale("log")
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xticks(taus, [f"{t:g}" for t in taus])
        ax.grid(alpha=0.3, which="both")
        ax.ticklabel_format(axis="y", useOffset=False)
    if taus.size >= 2:
        _legend_outside(fig, axes[0])
    fig.suptitle(f"filter-period sensitivity ({_label('dx', _finest(study))})", fontsize=10)
    return _save(fig, path, dpi)


def dx_convergence(study: xr.Dataset, path, *, tau=None, dpi: int = 120, **_) -> Figure:
    """The peaks of :func:`panels` vs dx at one tau, one line per wall distance (the members' median),
    each named in the panel (its colour, at the top) with its distance and the answer's grid
    verdict (:func:`solver.answer.stats.point_stats`: >= 4 dx judged against the medians' noise;
    fewer: too few dx). A converged fit's phi_0 is drawn at dx = 0 (open marker; a triangle on the
    frame when off scale) and never sets the axis range."""
    study = _base(study)
    tau = _tau(study, tau)
    s = study.sel(tau=tau)
    others = _other_dims(study)
    if others:
        s = s.isel({d: 0 for d in others})
    todo = panels(study)
    fig = _figure(5.2 * len(todo), 4.6, dpi)
    axes = np.atleast_1d(fig.subplots(1, len(todo), squeeze=False).ravel())
    dx = s["dx"].values
    Ls = s["wall_distance"].values
    for ax, (var, title, ylabel) in zip(axes, todo):
        raw = s[var].isel(sensor=0) if "sensor" in s[var].dims else s[var]
        da = _median_members(raw)[0].transpose("dx", "wall_distance")
        ps = AS.point_stats(raw)
        texts, zero = [], []
        for k, L in enumerate(Ls):
            y = da.sel(wall_distance=L).values
            ax.plot(dx * 1e3, y, marker=MARKERS[k % len(MARKERS)], color=f"C{k}", ms=4)
            code, g = int(ps["verdict"][k]), ps["grid"][k]
            if g is None:
                continue
            verdict = AS.GRID_VERDICTS[code]
            words = "too few dx" if verdict == "too_few_dx" else AS.GRID_WORDS[verdict]
            if verdict == "converged":
                words += f", p = {g.p:.2g}"
                zero.append((g.phi0, k))
            texts.append((f"L = {L:g} m: {words} ({int(ps['n_dx'][k])} dx)", k))
        lo, hi = ax.get_ylim()  # from the data; the verdicts get the top of the panel
        share = min(0.07 * len(texts) + 0.04, 0.6)
        ylim = (lo, lo + (hi - lo) / (1.0 - share))
        for row, (text, k) in enumerate(texts):
            ax.text(
                0.02, 0.97 - 0.07 * row, text, transform=ax.transAxes, ha="left", va="top", fontsize=8, color=f"C{k}"
            )
        for value, k in zero:
            inside = ylim[0] <= value <= ylim[1]
            ax.plot(
                [0.0],
                [value if inside else (ylim[1] if value > ylim[1] else ylim[0])],
                marker=MARKERS[k % len(MARKERS)] if inside else ("^" if value > ylim[1] else "v"),
                color=f"C{k}",
                mfc="none",
                ms=6,
                clip_on=False,
            )
        ax.set_ylim(ylim)
        ax.set_xlim(left=0, right=1.05e3 * dx.max())
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_xlabel("particle spacing dx [mm]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"grid convergence of the members' median ({_label('tau', tau)}); the verdict per line; open marker at "
        "dx = 0: the converged fit's limit phi_0",
        fontsize=9,
    )
    return _save(fig, path, dpi)
