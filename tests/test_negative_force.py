"""solver.post.negative_force: episodes of Phi < 0 classified on synthetic signals with known causes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic import synthetic_filtered, synthetic_run

from solver.post.filters import gaussian_filter_series
from solver.post.metrics import run_metrics
from solver.post.negative_force import classify, episode_phase, episodes, negative_force_metrics

TAU_T = 0.01
T = np.arange(0.0, 4.0, 0.001)


def _eq8(x):
    return gaussian_filter_series(T, x, TAU_T)


def test_episodes_are_the_contiguous_negative_stretches():
    phi = np.array([0.1, -0.1, -0.2, 0.0, np.nan, -0.1, 0.3, -0.5])
    assert episodes(phi) == [(1, 3), (5, 6), (7, 8)]
    assert episodes(np.ones(4)) == []


def test_a_ringing_filter_on_a_non_negative_force_is_classified_filter():
    raw = np.where(T > 2.0, 1.0, 0.0)  # a step, never negative
    f = np.fft.rfftfreq(T.size, 0.001)
    ringing = np.fft.irfft(np.fft.rfft(raw) * (f < 20.0), T.size)  # a brick-wall low pass: Gibbs undershoot
    (i0, i1), *_ = episodes(ringing)
    assert ringing[i0:i1].min() < 0
    assert classify(T[i0], T[i1 - 1], T, raw, TAU_T) == "filter"


def test_eq8_never_makes_a_negative_force_from_a_non_negative_one():
    rng = np.random.default_rng(1)
    raw = np.abs(rng.standard_normal(T.size)) * (T > 1.0)
    assert episodes(_eq8(raw)) == []


def test_noise_dips_at_a_nearly_unloaded_wall_are_classified_noise():
    rng = np.random.default_rng(2)
    raw = 0.01 + 0.002 * rng.standard_normal(T.size)
    raw[(T > 3.0) & (T < 3.1) & (np.arange(T.size) % 7 == 0)] = -0.5  # rare deep negative spikes
    filt = _eq8(raw)
    eps = episodes(filt)
    assert eps, "the spikes must pull the filtered force below 0"
    for i0, i1 in eps:
        assert np.median(raw[(T >= T[i0]) & (T <= T[i1 - 1])]) >= 0
        assert classify(T[i0], T[i1 - 1], T, raw, TAU_T) == "noise"


@pytest.mark.parametrize("pair_sign, cause", [(-1.0, "tension"), (1.0, "array_only")])
def test_a_sustained_pull_is_tension_when_the_pair_force_agrees(pair_sign, cause):
    raw = np.where((T > 3.0) & (T < 3.3), -0.2, 0.3)
    filt = _eq8(raw)
    pair = _eq8(np.where((T > 3.0) & (T < 3.3), pair_sign * 0.2, 0.3))
    [(i0, i1)] = episodes(filt)
    assert classify(T[i0], T[i1 - 1], T, raw, TAU_T, T, pair) == cause


def test_episode_phase_and_the_per_run_counts():
    bounds = {"impact": (2.0, 2.5), "runup": (2.5, 3.0), "fallback": (3.0, 4.0)}
    assert episode_phase(1.0, 2.0, bounds) == "before"
    assert episode_phase(2.7, 2.0, bounds) == "runup"
    assert episode_phase(3.999, 2.0, bounds) == "fallback"
    raw = np.where((T > 3.2) & (T < 3.4), -0.2, 0.3)
    out = negative_force_metrics(T, _eq8(raw), T, raw, TAU_T, 2.0, bounds, T, _eq8(raw))
    assert out["Phi_neg_episodes"][0] == 1 and out["Phi_neg_tension"][0] == 1 and out["Phi_neg_fallback"][0] == 1
    assert out["Phi_neg_min"][0] == pytest.approx(-0.2, abs=0.01) and 3.2 < out["T_Phi_neg_min"][0] < 3.4


def test_run_metrics_counts_a_tension_episode_of_the_raw_force():
    ds, T_imp = synthetic_filtered(t_end=5.0)
    raw, _ = synthetic_run(t_end=5.0)
    Tr = raw["T"].values
    pull = (Tr > T_imp + 2.0) & (Tr < T_imp + 2.2)
    raw["Phi"] = raw["Phi"].where(~pull, -0.3)
    for name in ("Phi", "Phi_pair"):  # the synthetic filtered file is unfiltered: the same pull
        ds[name] = ds[name].where(~pull, -0.3)
    m = run_metrics(ds, raw=raw, dT=0.01)
    assert float(m["Phi_neg_episodes"]) == 1 and float(m["Phi_neg_tension"]) == 1
    assert float(m["Phi_neg_filter"]) == float(m["Phi_neg_noise"]) == 0
    assert math.isclose(float(m["Phi_neg_min"]), -0.3, abs_tol=1e-9)


def test_run_episodes_filters_a_run_file_and_finds_the_pull(tmp_path, capsys):
    from solver.io import write_dataset
    from solver.post.negative_force import main, run_episodes

    raw, T_imp = synthetic_run(t_end=5.0)
    pull = (raw["T"] > T_imp + 2.0) & (raw["T"] < T_imp + 2.2)
    for name in ("Phi", "Phi_pair"):
        raw[name] = raw[name].where(~pull, -0.3)
    [e] = run_episodes(raw, 0.002, dT=0.01)
    assert e["cause"] == "tension" and T_imp + 2.0 < e["T_min"] < T_imp + 2.2
    assert e["raw_median"] == pytest.approx(-0.3) and e["pair_mean"] < 0
    write_dataset(raw, tmp_path / "run.nc")
    assert main([str(tmp_path / "run.nc"), "--tau", "0.002"]) == 0
    assert "1 runs, 1 with Phi < 0, 1 episodes; by cause: filter 0, noise 0, tension 1" in capsys.readouterr().out
