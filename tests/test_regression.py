"""Today's solver against the stored regression reference tests/data/regression.npz.

The reference is the 12 mm default case (``python -m solver run --set dx=0.012``, T = 0 -> 8) as
written by tests/create_data/regression.py: sample times, P, Phi, Phi_pair, the step count and
every scalar metric at tau = 4 ms. The bound is the one documented for round-off (docs/speed.md,
"Identity"; ``tests/test_physics.py::test_simd_sums_move_the_12mm_default_run_only_at_round_off``):
the same steps and valid readings, P, Phi and Phi_pair within 1e-9 up to T = 2.5 and within 1e-3
over the run, every scalar metric within 1e-3 relative.

Bit-equality is not expected, and not tested: the same kernels compiled fresh and loaded from
Numba's cache differ in the last bits (measured: the reference is reproduced bit for bit with a
cold NUMBA_CACHE_DIR, and differs by up to 3.8e-5 in P after T = 5 with a warm one).

When the numerics change on purpose (a new boundary treatment, another default), this test
fails by design: regenerate the reference with the one command

    python tests/create_data/regression.py

and commit tests/data/regression.npz with the change, saying why in CHANGELOG.md.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("create_regression", HERE / "create_data" / "regression.py")
create = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(create)

#: P, Phi, Phi_pair agree to this up to T = EARLY_T (impact and run-up) ...
EARLY_TOL, EARLY_T = 1e-9, 2.5
#: ... and to this over the whole run; scalar metrics to LATE_TOL relative
LATE_TOL = 1e-3


@pytest.fixture(scope="module")
def reference():
    if not create.REFERENCE.exists():
        pytest.fail(f"{create.REFERENCE} missing: python tests/create_data/regression.py")
    with np.load(create.REFERENCE) as ref:
        return {k: ref[k] for k in ref.files}


@pytest.fixture(scope="module")
def today(default_run_12mm):
    return create.reference_arrays(default_run_12mm)


def test_reference_is_the_documented_case(reference):
    assert int(reference["n_steps"]) > 10_000
    assert reference["P"].shape == (4, reference["T"].size)
    assert reference["T"][-1] == pytest.approx(8.0, abs=0.01)


def test_same_steps_and_sample_times(reference, today):
    assert int(today["n_steps"]) == int(reference["n_steps"])
    np.testing.assert_allclose(today["T"], reference["T"], rtol=1e-6)


@pytest.mark.parametrize("name", create.SERIES)
def test_series_within_the_round_off_bound(reference, today, name):
    ref, now, T = reference[name], today[name], reference["T"]
    np.testing.assert_array_equal(np.isnan(now), np.isnan(ref), err_msg=f"{name}: valid readings differ")
    d = np.abs(np.nan_to_num(now) - np.nan_to_num(ref)).reshape(-1, T.size).max(axis=0)
    assert d[T < EARLY_T].max() < EARLY_TOL, f"{name}: max |diff| {d[T < EARLY_T].max():.3g} up to T = {EARLY_T}"
    assert d.max() < LATE_TOL, f"{name}: max |diff| {d.max():.3g} over the run"


def test_scalar_metrics_within_the_bound(reference, today):
    now = dict(zip(today["metric_names"].tolist(), today["metric_values"]))
    names = reference["metric_names"].tolist()
    assert len(names) > 20
    missing = sorted(set(names) - set(now))
    assert not missing, f"metrics of the reference no longer computed: {missing}"
    for name, value in zip(names, reference["metric_values"]):
        np.testing.assert_allclose(now[name], value, rtol=LATE_TOL, err_msg=name)


def test_the_bound_catches_a_change(reference):
    """The comparison could fail: a relative change of 1e-6 in Phi after the impact is caught."""
    ref, T = reference["Phi"], reference["T"]
    moved = np.where(T > 2.0, ref * (1 + 1e-6), ref)
    d = np.abs(np.nan_to_num(moved) - np.nan_to_num(ref))
    assert d[T < EARLY_T].max() >= EARLY_TOL
