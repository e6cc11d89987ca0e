"""Physics of whole runs: hydrostatic tank (pressure, sensors, force, energy), dam-break front, determinism."""

import numba
import numpy as np
import pytest

from solver.config import Case
from solver.post.filters import filter_run
from solver.sph import geometry
from solver.sph.simulate import simulate

HYDRO = {
    "geometry": {"dx": 0.015, "column_length": 0.3, "wall_distance": 0.0, "tank_height": 0.45},
    "numerics": {"t_end": 4.0},
    "output": {"snapshot_T": [0.0, 1.0, 2.0, 3.0, 4.0]},
}


@pytest.fixture(scope="module")
def hydro():
    case = Case.from_dict(HYDRO)
    return case, simulate(case, progress=False)


def test_hydrostatic_bottom_pressure(hydro):
    case, ds = hydro
    rho0, g, H = case.physics.rho0, case.physics.g, case.geometry.column_height
    late = ds["T"] > 2.0
    # the lowest wall-array sensor sits at dx/2 above the bed: p = rho0 g (H - dx/2)
    y0 = float(ds.y_wall[0])
    p_bottom = float(ds.p_wall.isel(y_wall=0).where(late).mean())
    assert p_bottom == pytest.approx(rho0 * g * (H - y0), rel=0.03)
    # and the particle pressures follow rho0 g (H - y) in the interior
    k = -1
    y, p = ds.y_snap[k].values, ds.p_snap[k].values
    interior = (y > 3 * float(ds.attrs["h"])) & (y < H - 3 * float(ds.attrs["h"]))
    np.testing.assert_allclose(p[interior], rho0 * g * (H - y[interior]), atol=0.03 * rho0 * g * H)


def test_hydrostatic_sensors_and_force_raw_and_filtered(hydro):
    case, ds = hydro
    late = ds["T"] > 2.0
    Y = ds["Y"].values
    P = ds["P"].where(late).mean("time").values
    np.testing.assert_allclose(P, 1.0 - Y, rtol=0.03)
    Phi = float(ds["Phi"].where(late).mean())
    assert Phi == pytest.approx(1.0, abs=0.03)
    f = filter_run(ds, [0.01 * case.time_scale])
    Pf = f["P"].isel(tau=0).where(late).mean("time").values
    np.testing.assert_allclose(Pf, 1.0 - Y, rtol=0.03)
    assert float(f["Phi"].isel(tau=0).where(late).mean()) == pytest.approx(1.0, abs=0.03)
    # no invalid readings below the surface
    assert np.all(np.isfinite(ds["P"].where(late, 0.0).values))


def test_hydrostatic_pair_force_is_one_within_one_percent(hydro):
    """The pair force (momentum exchange with the wall's dummy particles, no sensors) of a column
    at rest against the wall: Phi_pair = 1 within 1 %, raw and filtered, and steady."""
    case, ds = hydro
    late = ds["T"] > 2.0
    phi = ds["Phi_pair"].where(late, drop=True)
    assert float(phi.mean()) == pytest.approx(1.0, abs=0.01)
    assert float(phi.std()) < 0.01
    f = filter_run(ds, [0.01 * case.time_scale])
    assert float(f["Phi_pair"].isel(tau=0).where(late).mean()) == pytest.approx(1.0, abs=0.01)
    force = ds["force_pair"].where(late, drop=True)
    rho0, g, H = case.physics.rho0, case.physics.g, case.geometry.column_height
    np.testing.assert_allclose(2 * force / (rho0 * g * H * H), phi, rtol=1e-12)


def _energy(case, ds, k):
    ph = case.physics
    m = geometry.build(case).mass
    u, v, y, rho = (ds[n][k].values for n in ("u_snap", "v_snap", "y_snap", "rho_snap"))
    B = case.c0**2 * ph.rho0 / ph.gamma
    e_int = B / ((ph.gamma - 1) * ph.rho0**ph.gamma) * rho ** (ph.gamma - 1) + B / rho
    return np.sum(m * (0.5 * (u * u + v * v) + ph.g * y + e_int))


def test_hydrostatic_energy_does_not_grow(hydro):
    """Total (kinetic + potential + compressional) energy may only fall (viscous loss)."""
    case, ds = hydro
    E = np.array([_energy(case, ds, k) for k in range(ds.sizes["snapshot"])])
    m_total = geometry.build(case).mass.sum()
    scale = m_total * case.physics.g * case.geometry.column_height  # ~ potential energy
    assert np.all(np.diff(E) <= 1e-4 * scale)
    assert E[0] - E[-1] < 0.01 * scale
    # the column stays at rest
    speed = np.hypot(ds.u_snap[-1].values, ds.v_snap[-1].values)
    assert speed.max() < 0.02 * case.v_ref


@pytest.fixture(scope="module")
def dambreak():
    case = Case.from_dict({"geometry": {"dx": 0.012}, "numerics": {"t_end": 2.7}, "output": {"snapshot_T": []}})
    return case, simulate(case, progress=False)


def test_front_reaches_downstream_wall_at_T_2_4(dambreak):
    case, ds = dambreak
    reached = ds["front_x"].values >= ds.attrs["x_wall"] - 1e-9
    assert reached.any()
    T_hit = float(ds["T"].values[np.argmax(reached)])
    assert T_hit == pytest.approx(2.4, abs=0.2)
    # front starts at the column face and moves monotonically downstream at first
    fx = ds["front_x"].values
    assert fx[0] == pytest.approx(case.geometry.column_length, abs=1e-9)
    first = ds["T"].values < 2.0
    assert np.all(np.diff(fx[first]) > -2 * case.geometry.dx)
    # the column at the upstream wall falls
    hl = ds["column_height_left"].values
    assert hl[0] == pytest.approx(case.geometry.column_height, abs=1e-9)
    assert hl[-1] < 0.8 * hl[0]


def test_impact_shows_on_lowest_sensor(dambreak):
    case, ds = dambreak
    P1 = ds["P"].sel(sensor="P1")
    T = ds["T"]
    assert float(P1.where(T < 2.2).max()) < 0.05 or np.isnan(float(P1.where(T < 2.2).max()))
    assert float(P1.where(T > 2.4).max()) > 1.0
    assert 0.0 < ds.attrs["mach_max"] < 0.3


def test_same_case_same_threads_is_bit_identical():
    case = Case.from_dict(
        {"geometry": {"dx": 0.02, "wall_distance": 0.3}, "numerics": {"t_end": 1.0}, "output": {"snapshot_T": [1.0]}}
    )
    a = simulate(case, progress=False)
    b = simulate(case, progress=False)
    for name in ("p_sensor", "p_wall", "force", "front_x", "x_snap", "p_snap", "time"):
        np.testing.assert_array_equal(a[name].values, b[name].values)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 threads")
def test_same_case_one_or_two_threads_is_bit_identical():
    """Every kernel computes particle i alone (its sums in an order set by its own ranges, whatever
    thread runs it; maxima are order-free; the pair force is summed serially), so the thread
    count does not change the output."""
    case = Case.from_dict(
        {"geometry": {"dx": 0.02, "wall_distance": 0.3}, "numerics": {"t_end": 1.0}, "output": {"snapshot_T": [1.0]}}
    )
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        a = simulate(case, progress=False)
        numba.set_num_threads(2)
        b = simulate(case, progress=False)
    finally:
        numba.set_num_threads(before)
    for name in ("p_sensor", "p_wall", "force", "force_pair", "front_x", "x_snap", "p_snap", "time"):
        np.testing.assert_array_equal(a[name].values, b[name].values)


def _cli_run(cache, out, *sets, env=None):
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), **(env or {}))
    env["PYTHONPATH"] = os.pathsep.join(
        filter(None, [str(Path(__file__).resolve().parents[1]), os.environ.get("PYTHONPATH")])
    )
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "solver",
            "run",
            *(a for s in sets for a in ("--set", s)),
            "--threads",
            "1",
            "--quiet",
            "--output",
            str(out),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert r.returncode == 0, r.stderr


#: attributes that say when and how fast a run was, not what it computed
_TIMING_ATTRS = {"wall_time_s", "particle_steps_per_s", "history"}


def test_cold_and_warm_numba_cache_give_bit_identical_run_files(tmp_path):
    """The README's promise across compile paths: the same case on the same thread count gives
    bit-identical run files whether its kernels were compiled for this run (an empty
    NUMBA_CACHE_DIR) or loaded from the cache. (Before the one compile path the cold-cache run executed the
    once-optimised prange gufunc and the warm one the cached copy: front_x 3e-15 apart from
    T = 0.29, Phi 5e-14 and P 2.5e-13 from T = 2.86 in this case; solver.sph.kernel_cache.)"""
    import os
    import subprocess
    import sys

    from solver.io import open_dataset

    cache = tmp_path / "cache"
    sets = ("dx=0.03", "t_end=3", "snapshot_T=[2.9]")
    _cli_run(cache, tmp_path / "cold.nc", *sets)  # empty cache: kernels compiled for this run
    assert list(cache.rglob("*.nbi"))
    # every kernel the time loop may call is now in the cache (solver.sph.kernel_cache.kernels): a
    # later run spawns no compiling child (one that was never called, max_displacement2, made every
    # run of a study start one, 1.4 s each, until 2026-12-18)
    code = "from solver.sph import kernel_cache; print(kernel_cache.missing())"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr
    _cli_run(cache, tmp_path / "warm.nc", *sets)  # the same kernels loaded from the cache
    a, b = open_dataset(tmp_path / "cold.nc"), open_dataset(tmp_path / "warm.nc")
    assert a["T"].values[-1] == pytest.approx(3.0) and float(a["Phi"].max()) > 0.1  # past the impact
    assert set(a.variables) == set(b.variables) and "x_snap" in a
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert set(a.attrs) == set(b.attrs)
    for key in set(a.attrs) - _TIMING_ATTRS:
        np.testing.assert_array_equal(a.attrs[key], b.attrs[key], err_msg=key)


def test_initial_jitter_is_reproducible_distinct_and_bounded():
    """Ensemble members: perturbation 0 is the regular lattice; the same seed gives the same
    positions, another seed others; every particle stays within perturbation dx of its site."""
    base = {"geometry": {"dx": 0.03}}
    lattice = geometry.build(Case.from_dict(base))
    zero = geometry.build(Case.from_dict({"geometry": {"dx": 0.03, "perturbation": 0.0}, "numerics": {"seed": 5}}))
    np.testing.assert_array_equal(zero.x, lattice.x)
    a = geometry.build(Case.from_dict({"geometry": {"dx": 0.03, "perturbation": 0.1}, "numerics": {"seed": 1}}))
    b = geometry.build(Case.from_dict({"geometry": {"dx": 0.03, "perturbation": 0.1}, "numerics": {"seed": 1}}))
    c = geometry.build(Case.from_dict({"geometry": {"dx": 0.03, "perturbation": 0.1}, "numerics": {"seed": 2}}))
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.y, b.y)
    assert np.abs(a.x - c.x).max() > 0.01 * a.dx
    assert np.abs(a.x - lattice.x).max() <= 0.1 * a.dx + 1e-15
    assert np.abs(a.y - lattice.y).max() <= 0.1 * a.dx + 1e-15
    assert np.abs(a.x - lattice.x).max() > 0.05 * a.dx  # really jittered
    np.testing.assert_array_equal(a.xw, lattice.xw)  # the walls stay where they are


def test_simd_sums_move_the_12mm_default_run_only_at_round_off(monkeypatch, default_run_12mm):
    """The pair loops keep SIMD partial sums (``JIT_PAIRS``: fastmath ``reassoc``), so a run is
    not bit-equal to one with sequential sums (nor to the runs before the SIMD pair loops). The documented
    bound (docs/speed.md, "Identity"): the default case at dx = 12 mm to T = 8 with the same kernels
    recompiled without reassociation (sequential sums) takes the same number of steps (sample times equal to
    1e-6), has the same valid sensor readings, P and Phi agree to 1e-9 up to T = 2.5 (impact and run-up)
    and to 1e-3 over the whole run, and every scalar metric to 1e-3 relative (measured: 8e-13, 4e-5, 0)."""
    from numba import njit

    from solver.post.metrics import run_metrics
    from solver.sph import loops
    from solver.sph._numba import JIT_PARALLEL

    case = Case.from_dict({"geometry": {"dx": 0.012}})
    simd = default_run_12mm  # the same case, shared with tests/test_regression.py
    sequential = dict(JIT_PARALLEL, cache=False)
    for name in ("fluid_rates", "wall_state", "shepard_density"):
        monkeypatch.setattr(loops, name, njit(**sequential)(getattr(loops, name).py_func))
    seq = simulate(case, progress=False)
    assert simd.attrs["n_steps"] == seq.attrs["n_steps"]
    T = simd["T"].values
    np.testing.assert_allclose(seq["T"].values, T, rtol=1e-6)  # dt follows the accelerations
    for name in ("P", "Phi", "Phi_pair"):
        a, b = simd[name].values, seq[name].values
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        d = np.abs(np.nan_to_num(a) - np.nan_to_num(b))
        d = d.reshape(-1, T.size).max(axis=0)
        assert d[T < 2.5].max() < 1e-9, name
        assert d.max() < 1e-3, name
    tau = 0.004
    ma = run_metrics(filter_run(simd, [tau]), tau=tau, raw=simd)
    mb = run_metrics(filter_run(seq, [tau]), tau=tau, raw=seq)
    scalars = [v for v in ma.data_vars if ma[v].ndim == 0 and v not in ("wall_time_s", "particle_steps_per_s")]
    assert len(scalars) > 20
    for v in scalars:
        np.testing.assert_allclose(float(mb[v]), float(ma[v]), rtol=1e-3, err_msg=v)
