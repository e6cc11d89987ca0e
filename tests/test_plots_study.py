"""solver.plots.study and solver.plots.answer: every figure from synthetic study data, read back (its
panels, the data drawn, the labels and legends)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from synthetic import synthetic_filtered, synthetic_metrics

from solver.answer.aggregate import aggregate
from solver.io import write_dataset


# ---------------------------------------------------------------------------------------------
# figures (Agg, from synthetic study data)
# ---------------------------------------------------------------------------------------------
def test_figures_draw_the_study_data(tmp_path):
    """Each study figure, read back: its panels are the catalog's (solver.post.catalog, role
    study_figure), and the lines it draws are the study's values."""
    from solver.plots import study as figures

    st = aggregate(synthetic_metrics(dxs=(0.03, 0.025, 0.02), taus=(0.002, 0.004)), ["dx", "wall_distance"])
    st.attrs["sweep_dims"] = "dx wall_distance tau"
    fig = figures.peaks_vs_distance(st, tmp_path / "peaks_vs_distance.png", tau=0.004, dpi=50)
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == [
        r"largest pair force $\Phi_{pair,max}$: per dx, tau = 4 ms",
        r"largest force $\Phi_{max}$: per dx, tau = 4 ms",
        r"largest pair force $\Phi_{pair,max}$: per tau, dx = 20 mm",
        r"largest force $\Phi_{max}$: per tau, dx = 20 mm",
    ]
    line = next(ln for ln in fig.axes[1].get_lines() if ln.get_label() == "dx = 25 mm")  # one line per dx
    np.testing.assert_array_equal(line.get_ydata(), st["Phi_max"].sel(dx=0.025, tau=0.004).values)
    np.testing.assert_array_equal(line.get_xdata(), st["wall_distance"].values)
    line = next(ln for ln in fig.axes[2].get_lines() if ln.get_label() == "tau = 2 ms")  # one line per tau
    np.testing.assert_array_equal(line.get_ydata(), st["Phi_pair_max"].sel(dx=0.02, tau=0.002).values)
    assert max(len(ax.get_lines()) for ax in fig.axes) <= 4  # thinned: never 9 curves in a panel
    fig = figures.tau_sensitivity(st, tmp_path / "tau_sensitivity.png", dpi=50)
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == [
        r"largest pair force $\Phi_{pair,max}$",
        r"largest force $\Phi_{max}$",
        "largest pressure on the wall",
    ]
    line = next(ln for ln in fig.axes[2].get_lines() if ln.get_label() == "L = 0.8 m")
    np.testing.assert_array_equal(line.get_ydata(), st["P_corner_max"].sel(dx=0.02, wall_distance=0.8).values)
    np.testing.assert_array_equal(line.get_xdata(), 1e3 * st["tau"].values)
    one = figures.tau_sensitivity(st.isel(tau=[0]), tmp_path / "tau1.png", dpi=50)
    assert not any(ax.get_lines() for ax in one.axes)  # one tau: no column of dots
    assert all("one tau swept (2 ms)" in ax.texts[0].get_text() for ax in one.axes)
    fig = figures.dx_convergence(st, tmp_path / "dx_convergence.png", tau=0.002, dpi=50)
    line = fig.axes[1].get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), 1e3 * st["dx"].values)
    np.testing.assert_array_equal(line.get_ydata(), st["Phi_max"].sel(tau=0.002, wall_distance=0.8).values)
    assert fig.axes[1].texts[0].get_text() == "L = 0.8 m: too few dx (3 dx)"  # the verdict in the panel
    fig = figures.force_history(st, tmp_path / "force_history.png", tau=0.004, dpi=50)
    assert len(fig.axes) == 2 * st.sizes["dx"] and fig.axes[0].get_title() == "dx = 30 mm, tau = 4 ms, one run"
    first = fig.axes[0].get_lines()[0]  # the coarsest dx first, the closest wall first
    np.testing.assert_array_equal(first.get_ydata(), st["Phi"].sel(dx=0.03, tau=0.004, wall_distance=0.8).values)
    runs = []
    for k, L in enumerate((0.8, 1.01)):
        ds, _ = synthetic_filtered(wall_distance=L)
        path = tmp_path / f"f{k}.nc"
        write_dataset(ds, path)
        runs.append(path)
    fig = figures.pressure_maps(runs, tmp_path / "map.png", labels=["L = 0.8 m", "L = 1.01 m"], tau=0.002, dpi=50)
    assert [ax.get_title() for ax in fig.axes[:2]] == ["L = 0.8 m", "L = 1.01 m"]
    for p in ("peaks_vs_distance", "tau_sensitivity", "dx_convergence", "force_history", "map"):
        assert (tmp_path / f"{p}.png").read_bytes()[:4] == b"\x89PNG"


def test_answer_figure_draws_the_pair_force_with_bands_the_array_dotted_and_the_load_in_n_per_m(tmp_path):
    from synthetic import (
        PAIR_PEAKS,
        headline_profiles,
        synthetic_inflow,
        synthetic_load_duration,
        synthetic_shallow,
        truth_study,
    )

    from solver.answer.build import build_answer
    from solver.answer.duration import add_load_duration
    from solver.answer.inflow import add_inflow, add_shallow
    from solver.plots.answer import answer_figure

    st = truth_study(headline_profiles(), sd=0.003)
    ans = add_shallow(add_inflow(build_answer(st, tau=0.004), st, synthetic_inflow(st)), synthetic_shallow())
    ans = add_load_duration(ans, synthetic_load_duration())
    fig = answer_figure(ans, tmp_path / "answer.png", dpi=50)
    assert (tmp_path / "answer.png").read_bytes()[:4] == b"\x89PNG"
    peaks, over, dur = (ax for ax in fig.axes if ax.get_title())
    lines = peaks.get_lines()
    solid = [ln for ln in lines if ln.get_linestyle() == "-"]
    dotted = [ln for ln in lines if ln.get_linestyle() == ":"]
    for m, ln in zip(PAIR_PEAKS, solid):  # the pair force, solid, in the order of the phases
        np.testing.assert_allclose(ln.get_ydata(), ans[m].values)
    for m, ln in zip(PAIR_PEAKS, dotted):  # its sensor-array counterpart dotted in the same colour
        np.testing.assert_allclose(ln.get_ydata(), ans[m.replace("Phi_pair", "Phi")].values)
    assert [ln.get_color() for ln in solid] == [ln.get_color() for ln in dotted]
    styles = {
        str(ln.get_linestyle()) + str(ln.get_color()) for ln in lines if ln.get_linestyle() not in ("-", ":", "None")
    }
    assert len(styles) == 4  # one style per reference: shallow water, free flow, FEMA, surge
    assert len(peaks.collections) >= 3  # a band per headline peak
    sec = [c for ax in (peaks, dur) for c in ax.child_axes if "N per m" in c.get_ylabel()]
    assert len(sec) == 2  # the load in N/m on a second axis of the peaks and of the load-duration panel
    np.testing.assert_allclose(over.get_lines()[0].get_ydata(), ans[PAIR_PEAKS[0]].values / ans["Phi_sw_max"].values)
    assert dur.get_xscale() == "log" and dur.get_lines()[0].get_xdata().max() >= 50.0  # past the acoustic period
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[0] == "impact: pair force" and "the same phase: sensor-array force (eqs. 9, 13)" in legend
    assert any("FEMA" in t and "not a wall" in t for t in legend)
    fig.canvas.draw()
    for ax in fig.axes:  # the legend sits off the data
        assert not fig.legends[0].get_window_extent().overlaps(ax.get_window_extent())


def _varied_study():
    """4 dx and 5 members: Phi_max converges slowly (p = 0.6: its limit far below the data), at
    L = 1.01 m it oscillates; the study figures' other variables from the synthetic runs."""
    from synthetic import converging, oscillating, truth_study

    base = aggregate(synthetic_metrics(dxs=(0.02, 0.014, 0.01, 0.007), taus=(0.002, 0.004)), ["dx", "wall_distance"])
    base.attrs["sweep_dims"] = "dx wall_distance tau"
    prof = {
        "Phi_max": converging(lambda L: 0.2 + 0.0 * L, alpha=0.5, p=0.6),
        "Phi_pair_max": oscillating(lambda L: 1.0 + 0.0 * L, alpha=0.1),
    }
    st = truth_study(prof, dx=(0.007, 0.01, 0.014, 0.02), L=(0.8, 1.01), members=5, sd=0.002, taus=(0.002, 0.004))
    st["Phi_max"].loc[dict(wall_distance=1.01)] = st["Phi_pair_max"].sel(wall_distance=1.01)
    out = base.drop_vars(["Phi_max", "Phi_pair_max"]).expand_dims(member=st["member"].values).copy()
    for v in ("Phi_max", "Phi_pair_max"):
        out[v] = st[v].transpose(*out["T_impact"].dims, ...)
    out.attrs = base.attrs
    return out


@pytest.mark.parametrize("name", ["peaks_vs_distance", "force_history", "tau_sensitivity", "dx_convergence"])
def test_every_axis_has_quantity_and_unit_and_legends_sit_outside(tmp_path, name):
    from solver.plots import study as figures

    fig = getattr(figures, name)(_varied_study(), tmp_path / f"{name}.png", dpi=50)
    fig.canvas.draw()
    for ax in fig.axes:
        assert ax.get_xlabel().endswith("]") and len(ax.get_xlabel()) > 6, ax.get_xlabel()
        if ax.get_ylabel() or name != "force_history":  # shared y: the left column is labelled
            assert ax.get_ylabel().endswith("]"), ax.get_ylabel()
        assert "(v " not in ax.get_xlabel()  # the marker key is in the legend
        leg = ax.get_legend()
        if leg is not None:  # an axes legend must not overlap the data area
            assert not leg.get_window_extent().overlaps(ax.get_window_extent())
    if name != "dx_convergence":
        assert fig.legends, "a figure legend outside the axes"
        for leg in fig.legends:
            for ax in fig.axes:
                assert not leg.get_window_extent().overlaps(ax.get_window_extent())
    if name == "force_history":
        assert {"first peak", "maximum"} <= {t.get_text() for t in fig.legends[0].get_texts()}
    if name == "tau_sensitivity":
        assert len(fig.axes) == 3  # no P1 panel: it repeats the wall maximum


@pytest.mark.parametrize("name", ["peaks_vs_distance", "force_history", "tau_sensitivity", "dx_convergence"])
def test_study_figures_of_a_study_with_a_c0_pair_draw_its_base_c0(tmp_path, name):
    """A study with a swept c0_factor (config/design.yaml's c0 pair: sweep_dims names it): every study
    figure draws the base c0 (the first), as the answer's tables do (the design study's first run
    stopped at dx_convergence: the dimension named in sweep_dims was gone after the base selection)."""
    from solver.plots import study as figures

    base = _varied_study()
    other = base.copy(deep=True)
    for v in ("Phi_max", "Phi_pair_max"):
        other[v] = other[v] + 5.0  # far off: a line drawn from the second c0 would show it
    st = xr.concat([base, other], dim=xr.DataArray([14.142, 28.284], dims="c0_factor", name="c0_factor"))
    st.attrs = {**base.attrs, "sweep_dims": "dx wall_distance tau c0_factor"}

    def drawn(study, out):
        fig = getattr(figures, name)(study, tmp_path / out, dpi=50)
        return [np.asarray(ln.get_ydata(), float) for ax in fig.axes for ln in ax.get_lines()]

    want, got = drawn(base, "base.png"), drawn(st, f"{name}.png")
    assert want and len(got) == len(want)
    for a, b in zip(want, got):
        np.testing.assert_array_equal(a, b)


def test_dx_convergence_says_the_verdict_in_the_panel_and_its_limit_never_sets_the_axis(tmp_path):
    from solver.plots import study as figures

    st = _varied_study()
    ax = next(
        a
        for a in figures.dx_convergence(st, tmp_path / "c.png", tau=0.002, dpi=50).axes
        if "Phi_{max}" in a.get_title()
    )
    med = st["Phi_max"].sel(tau=0.002).median("member").values
    lo, hi = ax.get_ylim()
    assert lo >= np.nanmin(med) - 0.1 * np.ptp(med)  # the limit at dx = 0 (about 0.2) is off scale, below
    texts = [t.get_text() for t in ax.texts]
    assert any(t.startswith("L = 0.8 m: converged, p = 0.") for t in texts), texts
    assert "L = 1.01 m: not converged (oscillating) (4 dx)" in texts
    assert ax.get_legend() is None  # no 6-px legend: the verdict is written in the panel
    zero = [ln for ln in ax.get_lines() if list(ln.get_xdata()) == [0.0]]
    assert len(zero) == 1 and zero[0].get_marker() == "v"  # a triangle on the frame: off scale


def test_pressure_maps_share_a_robust_scale_across_figures(tmp_path):
    from solver.plots import maps as figures

    paths = []
    for k, (dx, L) in enumerate(((0.03, 0.8), (0.03, 1.01), (0.02, 0.8), (0.02, 1.01))):
        ds, _ = synthetic_filtered(dx=dx, wall_distance=L)
        paths.append(write_dataset(ds, tmp_path / f"f{k}.nc"))
    vmax, ymax = figures.map_scale(paths, tau=0.002)
    vals = []
    for p in paths:
        _, _, img = figures._wall_map(p, 0.002, 0.005)
        vals.append(img[np.isfinite(img)])
    allv = np.concatenate(vals)
    assert vmax == pytest.approx(np.percentile(allv, 99)) and vmax < allv.max()  # the corner peak saturates
    saved = [
        figures.pressure_maps(group, tmp_path / "m.png", tau=0.002, scale_runs=paths, dpi=50)
        for group in (paths[:2], paths[2:])
    ]
    ims = [fig.axes[0].images[0] for fig in saved]
    assert ims[0].get_clim() == ims[1].get_clim() == (0.0, vmax)
    assert saved[0].axes[0].get_ylim() == saved[1].axes[0].get_ylim() == (0.0, ymax * 1.05)
    legend_text = " ".join(t.get_text() for fig in saved for leg in fig.legends for t in leg.get_texts())
    assert "invalid" in legend_text
    for fig in saved:
        assert all(ax.get_xlabel().endswith("]") and ax.get_ylabel().endswith("]") for ax in fig.axes[:2])
