"""Parameter-study figures from ``results/study.nc`` (and filtered runs for the P(Y, T) maps).

Every function draws on a :class:`matplotlib.figure.Figure` rendered by the Agg canvas (no
pyplot, no global backend switch), writes a PNG and returns its path. Non-dimensional
variables as in the paper (eqs. 10-13).
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Sequence

import matplotlib
import numpy as np
import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from ..post.convergence import grid_convergence
from ..post.signals import common_grid, median_tau, on_grid, select_tau
from .base import figure as _figure
from .base import save as _save

LINESTYLES = ("-", "--", ":", "-.")
MARKERS = ("o", "s", "^", "D", "v", "P", "X")


def _other_dims(ds: xr.Dataset) -> list[str]:
    """Swept case keys besides dx and wall_distance."""
    dims = str(ds.attrs.get("sweep_dims", "dx wall_distance tau")).split()
    return [d for d in dims if d not in ("dx", "wall_distance", "tau")]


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


def peaks_vs_distance(study: xr.Dataset, path, *, dpi: int = 120, **_) -> Path:
    """Largest force Phi_max and first-peak force Phi_first_peak vs wall distance, one line per
    (dx, tau) [and other swept keys]."""
    fig = _figure(10, 4.2, dpi)
    axes = fig.subplots(1, 2, sharex=True)
    dxs = np.sort(study["dx"].values)[::-1]
    taus = np.sort(study["tau"].values)
    colors = {dx: f"C{k}" for k, dx in enumerate(dxs)}
    styles = {t: LINESTYLES[k % len(LINESTYLES)] for k, t in enumerate(taus)}
    for ax, var, title in ((axes[0], "Phi_max", r"largest force $\Phi_{max}$"),
                           (axes[1], "Phi_first_peak", r"first force peak after impact")):
        da = study[var]
        for label, sel in _combos(da, ["dx", "tau", *_other_dims(study)]):
            y = da.sel(sel)
            ax.plot(study["wall_distance"].values, y.values, color=colors[sel["dx"]],
                    ls=styles[sel["tau"]], marker="o", ms=3, label=label)
        ax.set_title(title)
        ax.set_xlabel("wall distance L [m]")
        ax.set_ylabel(r"$\Phi = 2F/(\rho_0 g H^2)$")
        ax.axvline(1.01, color="0.7", lw=0.8, zorder=0)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7, ncol=1 if len(dxs) * len(taus) < 8 else 2)
    return _save(fig, path, dpi)


def force_history(study: xr.Dataset, path, *, tau=None, dpi: int = 120, **_) -> Path:
    """Phi(T) for every wall distance (one panel per dx; lower row aligned at T_impact)."""
    tau = _tau(study, tau)
    s = study.sel(tau=tau)
    others = _other_dims(study)
    if others:  # other swept keys: their first value
        s = s.isel({d: 0 for d in others})
    dxs = np.sort(s["dx"].values)[::-1]
    fig = _figure(4.2 * len(dxs) + 1, 6.5, dpi)
    axes = np.atleast_2d(fig.subplots(2, len(dxs), sharey=True, squeeze=False))
    Ls = s["wall_distance"].values
    cmap = matplotlib.colormaps["viridis"]
    for j, dx in enumerate(dxs):
        for k, L in enumerate(Ls):
            r = s.sel(dx=dx, wall_distance=L)
            color = cmap(k / max(len(Ls) - 1, 1))
            T = s["T"].values
            axes[0, j].plot(T, r["Phi"].values, color=color, lw=1, label=_label("wall_distance", L))
            T0 = float(r["T_impact"])
            if np.isfinite(T0):
                axes[1, j].plot(T - T0, r["Phi"].values, color=color, lw=1)
                axes[1, j].plot(float(r["T_first_peak"]) - T0, float(r["Phi_first_peak"]), "v",
                                color=color, ms=5)
                axes[1, j].plot(float(r["T_Phi_max"]) - T0, float(r["Phi_max"]), "^", color=color, ms=5)
        axes[0, j].set_title(f"{_label('dx', dx)}, {_label('tau', tau)}")
        axes[0, j].set_xlabel(r"$T = t\sqrt{g/H}$")
        axes[1, j].set_xlabel(r"$T - T_{impact}$  (v first peak, ^ maximum)")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
            ax.axhline(1.0, color="0.7", lw=0.8, zorder=0)
    axes[0, 0].set_ylabel(r"$\Phi$")
    axes[1, 0].set_ylabel(r"$\Phi$")
    axes[0, -1].legend(fontsize=7)
    return _save(fig, path, dpi)


TAU_PANELS = (("Phi_max", r"$\Phi_{max}$"), ("Phi_first_peak", r"$\Phi$ first peak"),
              ("P_max", r"$P_{max}$ at P1"), ("P_corner_max", r"$P$ max on the wall"))


def tau_sensitivity(study: xr.Dataset, path, *, dpi: int = 120, **_) -> Path:
    """Peaks vs the filter period tau, finest dx, one line per wall distance."""
    s = study.sel(dx=_finest(study))
    fig = _figure(12, 3.6, dpi)
    axes = fig.subplots(1, len(TAU_PANELS))
    taus = s["tau"].values * 1e3
    for ax, (var, title) in zip(axes, TAU_PANELS):
        da = s[var].isel(sensor=0) if "sensor" in s[var].dims else s[var]
        for k, (label, sel) in enumerate(_combos(da, ["wall_distance", *_other_dims(study)])):
            ax.plot(taus, da.sel(sel).transpose("tau").values, marker=MARKERS[k % len(MARKERS)], ms=4,
                    label=label)
        ax.set_xscale("log")
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xticks(taus, [f"{t:g}" for t in taus])
        ax.set_xlabel(r"$\tau$ [ms]")
        ax.set_title(title)
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"filter-period sensitivity ({_label('dx', _finest(study))})", fontsize=10)
    return _save(fig, path, dpi)


CONV_PANELS = (("Phi_max", r"$\Phi_{max}$"), ("Phi_first_peak", r"$\Phi$ first peak"),
               ("P_corner_max", r"$P$ max on the wall"))


def dx_convergence(study: xr.Dataset, path, *, tau=None, dpi: int = 120, **_) -> Path:
    """Peaks vs dx at one tau, one line per wall distance; with >= 3 dx the observed order p
    and the fine-grid GCI (Celik et al. 2008) per line, and the Richardson extrapolation."""
    tau = _tau(study, tau)
    s = study.sel(tau=tau)
    fig = _figure(12, 4.2, dpi)
    axes = fig.subplots(1, len(CONV_PANELS))
    dx = s["dx"].values
    for ax, (var, title) in zip(axes, CONV_PANELS):
        da = s[var]
        for k, (label, sel) in enumerate(_combos(da, ["wall_distance", *_other_dims(study)])):
            y = da.sel(sel).transpose("dx").values
            text = label
            if len(dx) >= 3:
                r = grid_convergence(dx, y)
                if np.isfinite(r["order"]):
                    text += f": p = {r['order']:.2f}, GCI = {100 * r['gci_fine']:.1f} %"
                    ax.plot([0.0], [r["extrapolated"]], marker=MARKERS[k % len(MARKERS)], color=f"C{k}",
                            mfc="none", ms=6)
                else:
                    text += ": p n/a" + (" (oscillatory)" if r["oscillatory"] == 1 else "")
            ax.plot(dx * 1e3, y, marker=MARKERS[k % len(MARKERS)], color=f"C{k}", ms=4, label=text)
        if len(dx) >= 3:
            ax.set_xlim(left=0)
        ax.set_xlabel("dx [mm]")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    note = ("open markers at dx = 0: Richardson extrapolation" if len(dx) >= 3
            else "observed order needs >= 3 dx")
    fig.suptitle(f"grid convergence ({_label('tau', tau)}); {note}", fontsize=10)
    return _save(fig, path, dpi)


def pressure_maps(runs: Sequence[xr.Dataset | str | Path], path, *, labels: Sequence[str] | None = None,
                  tau=None, vmax=None, title: str = "", dpi: int = 120, dT: float = 0.005, **_) -> Path:
    """P(Y, T) on the downstream wall (the paper's Fig. 4), one panel per run (wall distance).

    ``runs`` are filtered files (docs/data-model.md) or their paths (opened lazily: only P_on_wall is
    read); the panels share the colour scale (0 .. ``vmax``, default the largest value)."""
    panels = []
    for r in runs:
        ds = xr.open_dataset(r, engine="netcdf4", decode_times=False) if isinstance(r, (str, Path)) else r
        try:
            pw = ds["P_on_wall"]
            if "tau" in pw.dims:
                pw = pw.sel(tau=tau, method="nearest") if tau is not None else pw.isel(tau=0)
            T = np.asarray(ds["T"].values, dtype=float)
            Yw = np.asarray(ds["Y_on_wall"].values if "Y_on_wall" in ds.coords else
                            ds["y_wall"].values / float(ds.attrs["column_height"]), dtype=float)
            vals = np.asarray(pw.transpose("y_wall", "time").values, dtype=float)
        finally:
            if isinstance(r, (str, Path)):
                ds.close()
        grid = common_grid(float(T[-1]), dT)
        img = np.stack([on_grid(T, row, grid) for row in vals])
        wet = np.flatnonzero(np.isfinite(img).any(axis=1))
        panels.append((grid, Yw, img, wet))
    finite = [p[2][np.isfinite(p[2])] for p in panels if np.isfinite(p[2]).any()]
    top = float(vmax) if vmax is not None else (max(float(f.max()) for f in finite) if finite else 1.0)
    ymax = max((p[1][p[3][-1]] for p in panels if p[3].size), default=1.0)
    n = len(panels)
    ncol = min(n, 3)
    nrow = math.ceil(n / ncol)
    fig = _figure(4.3 * ncol + 0.8, 3.0 * nrow + 0.6, dpi)
    axes = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False).ravel())
    im = None
    for k, (grid, Yw, img, _) in enumerate(panels):
        ax = axes[k]
        dy = float(np.median(np.diff(Yw))) if Yw.size > 1 else 1.0
        im = ax.imshow(np.ma.masked_invalid(img), origin="lower", aspect="auto", cmap="turbo", vmin=0.0,
                       vmax=top, interpolation="nearest",
                       extent=(grid[0], grid[-1], Yw[0] - dy / 2, Yw[-1] + dy / 2))
        ax.set_ylim(0, min(ymax * 1.05, Yw[-1] + dy / 2))
        wet_T = np.flatnonzero(np.isfinite(img).any(axis=0))
        if wet_T.size:  # start shortly before the first valid reading (the surge impact)
            ax.set_xlim(max(grid[0], grid[wet_T[0]] - 0.3), grid[-1])
        ax.set_title(labels[k] if labels else f"run {k + 1}", fontsize=9)
        ax.set_xlabel(r"$T$")
        ax.set_ylabel(r"$Y = y/H$")
    for ax in axes[n:]:
        ax.set_visible(False)
    if im is not None:
        fig.colorbar(im, ax=axes[:n].tolist(), label=r"$P = p/(\rho_0 g H)$", shrink=0.9)
    tau_text = f", tau = {float(tau) * 1e3:g} ms" if tau is not None else ""
    fig.suptitle(f"pressure on the downstream wall P(Y, T){': ' + title if title else ''}{tau_text}",
                 fontsize=10)
    return _save(fig, path, dpi)
