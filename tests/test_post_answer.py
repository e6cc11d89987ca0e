"""solver.post.answer and answer_md on a synthetic study with a known maximum, a known power law,
a known phase change and second-order grid convergence."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from solver.post.answer import build_answer
from solver.post.answer_md import answer_markdown, candidate_table
from solver.post.phases import PHASES

H = 0.3
K_TRUE, A_TRUE = -0.5, 0.9
DX = np.array([0.006, 0.0085, 0.012])
L = np.array([0.15, 0.3, 0.6, 0.9, 1.2, 1.5, 2.1])


def synthetic_study(members=5, spread=0.01, seed=0):
    rng = np.random.default_rng(seed)
    x = L / H
    grid = 1.0 + 40.0 * DX[:, None, None] ** 2                            # second-order in dx
    noise = 1.0 + spread * rng.standard_normal((1, L.size, members))  # per distance and member
    shape = (DX.size, L.size, members)

    def var(profile, long_name):
        data = np.broadcast_to(profile[None, :, None], shape) * grid * noise
        return (("dx", "wall_distance", "member"), data[:, :, :, None] * np.ones(1),
                {"units": "1", "long_name": long_name})

    fallback = 2.0 - 0.5 * (L - 1.2) ** 2                                 # largest at L = 1.2 m (interior)
    impact = np.where(L < 0.45, 3.0, 0.8)                                 # dominates only close to the wall
    data = {
        "Phi_first_peak": var(A_TRUE * x ** K_TRUE, "first peak"),
        "Phi_impact_max": var(impact, "impact peak"),
        "Phi_runup_max": var(0.7 + 0.0 * L, "run-up peak"),
        "Phi_fallback_max": var(fallback, "fall-back peak"),
    }
    for name in data:
        dims, arr, attrs = data[name]
        data[name] = (dims + ("tau",), arr, attrs)
    return xr.Dataset(data, coords={"dx": DX, "wall_distance": L, "member": np.arange(members), "tau": [0.004]},
                      attrs={"column_height": H})


def test_answer_finds_the_interior_maximum_the_power_law_and_the_phase_change():
    ans = build_answer(synthetic_study(), tau=0.004)
    assert float(ans["Phi_fallback_max_L_extreme"]) == pytest.approx(1.2)
    assert float(ans["Phi_fallback_max_extreme_interior"]) == 1.0
    assert float(ans["Phi_fallback_max_L_extreme_lower"]) <= 1.2 <= float(ans["Phi_fallback_max_L_extreme_upper"])
    k, lo, hi = (float(ans[v]) for v in ("power_law_exponent", "power_law_exponent_lower", "power_law_exponent_upper"))
    assert k == pytest.approx(K_TRUE, abs=0.02)
    assert lo < K_TRUE < hi and hi - lo < 0.1
    assert [str(v) for v in ans["dominant_phase"].values] == ["impact", "impact"] + ["fallback"] * 5
    assert float(ans["phase_change_distance"]) == pytest.approx(0.45)
    # second-order convergence in dx: order 2 recovered, small GCI, trend callable
    np.testing.assert_allclose(ans["Phi_fallback_max_order"].values, 2.0, rtol=1e-6)
    assert (ans["Phi_fallback_max_gci"] < 0.05).all()
    assert int(ans["Phi_fallback_max_uncertain"].sum()) == 0
    # median and range over the members at the finest dx
    fine = synthetic_study()["Phi_fallback_max"].sel(dx=0.006, tau=0.004)
    np.testing.assert_allclose(ans["Phi_fallback_max"].values, fine.median("member").values, rtol=1e-12)
    assert (ans["Phi_fallback_max_p2_5"] < ans["Phi_fallback_max"]).all()
    assert (ans["Phi_fallback_max_upper"] >= ans["Phi_fallback_max_p97_5"]).all()
    for name, var in ans.data_vars.items():
        assert "long_name" in var.attrs, name


def test_a_large_spread_flags_the_points_and_an_edge_maximum_is_not_interior():
    st = synthetic_study(spread=0.5)
    ans = build_answer(st, tau=0.004)
    assert int(ans["Phi_fallback_max_uncertain"].sum()) > 0
    edge = build_answer(synthetic_study().sel(wall_distance=[0.15, 0.3, 0.6]), tau=0.004)
    assert float(edge["Phi_fallback_max_extreme_interior"]) == 0.0


def test_single_run_study_has_no_range_and_no_gci_with_two_dx():
    st = synthetic_study(members=1).isel(member=0, drop=True).isel(dx=[0, 1])
    ans = build_answer(st)
    assert np.isnan(ans["Phi_fallback_max_p2_5"]).all() and np.isnan(ans["Phi_fallback_max_gci"]).all()
    assert (ans["Phi_fallback_max_uncertain"] == 1).all()  # no GCI: no trend can be called


def test_answer_markdown_reports_the_numbers_of_the_dataset():
    ans = build_answer(synthetic_study(), tau=0.004)
    text = answer_markdown(ans)
    assert "L = 1.2 m, inside the swept range" in text
    assert f"k = {float(ans['power_law_exponent']):.2f}" in text
    assert "changes at L = 0.45 m" in text
    rows = candidate_table(ans)
    assert rows[0][4] == "converges"
    assert {r[0] for r in rows} == {"Phi_first_peak", *(f"Phi_{p}_max" for p in PHASES)}


def test_no_range_where_only_one_member_ran_at_the_finest_dx():
    st = synthetic_study()
    st = st.where((st["dx"] > 0.006) | (st["member"] == 0))  # members > 0 only at the coarser dx
    ans = build_answer(st, tau=0.004)
    assert np.isnan(ans["Phi_fallback_max_p2_5"]).all() and np.isnan(ans["Phi_fallback_max_p97_5"]).all()
    np.testing.assert_allclose(ans["Phi_fallback_max"].values,
                               st["Phi_fallback_max"].sel(dx=0.006, member=0, tau=0.004).values)
