"""solver.post.ensemble: an ensemble's peak percentiles and P2 band against the experiment's."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import synthetic_filtered

from solver.post.ensemble import compare, compare_markdown
from solver.post.validation import validate


def _members(amps):
    out = []
    for a in amps:
        ds, _ = synthetic_filtered(tau=0.002, t_end=8.0, dt=2e-3)
        ds["P"] = ds["P"] * a
        out.append(ds)
    return out


def test_ensemble_percentiles_are_those_of_the_members_peaks():
    amps = np.linspace(0.8, 1.2, 9)
    members = _members(amps)
    c = compare(members, tau=0.002)
    peaks = np.stack([validate(m, tau=0.002)["max_P"].sel(source="sim").values for m in members])
    np.testing.assert_allclose(c["peak_P_members"].values, peaks)
    np.testing.assert_allclose(c["peak_P_sim"].sel(stat="median").values, np.percentile(peaks, 50, axis=0))
    # the peaks scale with the amplitude: the 2.5-97.5 % range is ~ (1.19 - 0.81) x the mean peak
    p1 = c["peak_P_sim"].sel(sensor="P1").values
    assert p1[2] / p1[0] == pytest.approx(np.percentile(amps, 97.5) / np.percentile(amps, 2.5), rel=1e-9)
    exp = c["peak_P_exp"].sel(sensor="P2").values
    assert exp == pytest.approx([1.82, 1.95, 2.16], abs=0.02)  # Table 2 (README of the data)
    assert 0.0 <= float(c["P2_median_inside"]) <= 1.0
    assert float(c["P2_band_width_sim"]) > 0 and float(c["P2_band_width_exp"]) > 0
    assert "| P1 |" in compare_markdown(c)


def test_identical_members_have_no_spread_and_one_member_is_refused():
    c = compare(_members([1.0, 1.0, 1.0]), tau=0.002)
    np.testing.assert_allclose(c["range_width_ratio"].values, 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="at least 2"):
        compare(_members([1.0]), tau=0.002)
