"""Every jitted kernel against the naive numpy reference (tests/reference.py), plus EOS and momentum."""

import numpy as np
import pytest

import reference as ref
from solver import boundary, eos, equations, geometry, integrator, sensors
from solver.config import Case
from solver.kernel import SUPPORT
from solver.neighbours import SKIN_FACTOR, Grid, VerletLists


@pytest.fixture(scope="module")
def state():
    """A small tank with a perturbed fluid state, arrays sorted by cell as in the solver."""
    case = Case.from_dict({"geometry": {"dx": 0.03, "column_length": 0.3, "wall_distance": 0.09,
                                        "tank_height": 0.45}})
    P = geometry.build(case)
    rng = np.random.default_rng(7)
    n = P.x.size
    x = P.x + rng.uniform(-0.2, 0.2, n) * P.dx
    y = P.y + rng.uniform(-0.2, 0.2, n) * P.dx
    u = rng.normal(0, 0.5, n)
    v = rng.normal(0, 0.5, n)
    rho = P.rho * (1 + rng.normal(0, 2e-3, n))
    ph = case.physics
    skin = SKIN_FACTOR * P.h
    grid = Grid(-P.n_layers * P.dx - 1e-9, -P.n_layers * P.dx - 1e-9, P.x_wall + P.n_layers * P.dx + 1e-9,
                1.0, SUPPORT * P.h + skin)
    o, cs, out = grid.sort(x, y)
    ow, csw, outw = grid.sort(P.xw, P.yw)
    assert out == 0 and outw == 0
    s = dict(case=case, P=P, grid=grid, cs=cs, csw=csw, x=x[o], y=y[o], u=u[o], v=v[o], rho=rho[o],
             m=P.mass[o], xw=P.xw[ow], yw=P.yw[ow], txw=P.txw[ow], tyw=P.tyw[ow])
    lists = VerletLists(grid, SUPPORT * P.h, skin, P.dx, s["xw"], s["yw"], csw)
    lists.build(s["x"], s["y"], cs)
    s["lists"] = lists
    s["p"] = np.empty(n)
    eos.pressure_field(s["rho"], ph.rho0, case.c0, ph.gamma, s["p"])
    nw = s["xw"].size
    s["uw"], s["vw"], s["rhow"], s["pw"] = (np.zeros(nw) for _ in range(4))
    boundary.wall_state(s["xw"], s["yw"], s["txw"], s["tyw"], s["x"], s["y"], s["u"], s["v"], s["rho"],
                        s["p"], lists.wnbr, lists.wcnt, P.h, ph.g, ph.rho0, case.c0, ph.gamma,
                        s["uw"], s["vw"], s["rhow"], s["pw"])
    return s


def test_eos_round_trip():
    rho0, c0, gamma = 997.0, 24.0, 7.0
    for rho in np.linspace(980.0, 1030.0, 11):
        p = eos.tait_pressure(rho, rho0, c0, gamma)
        assert p == pytest.approx(ref.tait(rho, rho0, c0, gamma), rel=1e-12)
        assert eos.tait_density(p, rho0, c0, gamma) == pytest.approx(rho, rel=1e-13)
    assert eos.tait_pressure(rho0, rho0, c0, gamma) == 0.0


def test_wall_state_matches_reference(state):
    s, c, ph = state, state["case"], state["case"].physics
    uw, vw, rhow, pw = ref.wall_state(s["xw"], s["yw"], s["txw"], s["tyw"], s["x"], s["y"], s["u"], s["v"],
                                      s["rho"], s["p"], s["P"].h, ph.g, ph.rho0, c.c0, ph.gamma)
    np.testing.assert_allclose(s["pw"], pw, rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(s["rhow"], rhow, rtol=1e-12)
    np.testing.assert_allclose(s["uw"], uw, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(s["vw"], vw, rtol=1e-10, atol=1e-12)
    assert np.count_nonzero(s["pw"]) > 0


def test_fluid_rates_match_reference(state):
    s, c, ph = state, state["case"], state["case"].physics
    n = s["x"].size
    ax, ay, dr, vis = (np.empty(n) for _ in range(4))
    nbr, cnt, nbrw, cntw = s["lists"].fluid_args
    args = (s["x"], s["y"], s["u"], s["v"], s["rho"], s["p"], nbr, cnt, s["xw"], s["yw"], s["uw"], s["vw"],
            s["rhow"], s["pw"], nbrw, cntw, s["m"], s["P"].vol_w, s["P"].h, c.c0,
            0.1, 0.05, ph.delta, ph.g, 0.5 * ph.delta, 0.8 * ph.rho0 * ph.g / c.c0 ** 2)
    equations.fluid_rates(*args, ax, ay, dr, vis)
    rax, ray, rdr = ref.rates(s["x"], s["y"], s["u"], s["v"], s["rho"], s["p"], s["m"], s["xw"], s["yw"],
                              s["uw"], s["vw"], s["rhow"], s["pw"], s["P"].vol_w, s["P"].h, c.c0, 0.1, 0.05,
                              ph.delta, ph.g, 0.5 * ph.delta, 0.8 * ph.rho0 * ph.g / c.c0 ** 2)
    scale_a = np.abs(rax).max() + np.abs(ray).max()
    np.testing.assert_allclose(ax, rax, atol=1e-10 * scale_a)
    np.testing.assert_allclose(ay, ray, atol=1e-10 * scale_a)
    np.testing.assert_allclose(dr, rdr, atol=1e-10 * np.abs(rdr).max())
    # the same through the pure-Python function
    pax, pay, pdr, pvis = (np.empty(n) for _ in range(4))
    equations.fluid_rates.py_func(*args, pax, pay, pdr, pvis)
    np.testing.assert_allclose(pax, ax, rtol=1e-12, atol=1e-12 * scale_a)
    np.testing.assert_allclose(pvis, vis, rtol=1e-12)


def test_shepard_matches_reference(state):
    s = state
    out = np.empty(s["x"].size)
    nbr, cnt, nbrw, cntw = s["lists"].fluid_args
    integrator.shepard_density(s["x"], s["y"], s["rho"], nbr, cnt, s["xw"], s["yw"], s["rhow"], nbrw, cntw,
                               s["m"], s["P"].vol_w, s["P"].h, out)
    np.testing.assert_allclose(out, ref.shepard(s["x"], s["y"], s["rho"], s["m"], s["xw"], s["yw"],
                                                s["rhow"], s["P"].vol_w, s["P"].h), rtol=1e-12)


def test_sensor_readings_match_reference(state):
    s = state
    xs = np.array([s["P"].x_wall, s["P"].x_wall - 0.05, 0.1, 2.0])
    ys = np.array([0.003, 0.1, 0.2, 0.2])
    ps, ns = np.empty(4), np.empty(4, np.int64)
    order = np.arange(s["x"].size)  # the fixture's arrays are sorted by cell already
    sensors.sensor_readings(xs, ys, s["x"], s["y"], s["p"], order, s["cs"], *s["grid"].args, s["P"].h, ps, ns)
    rp, rn = ref.sensor(xs[:3], ys[:3], s["x"], s["y"], s["p"], s["P"].h)
    np.testing.assert_allclose(ps[:3], rp, rtol=1e-12)
    np.testing.assert_array_equal(ns[:3], rn)
    assert np.isnan(ps[3]) and ns[3] == 0  # outside the grid: no particles, NaN


def test_momentum_conserved_without_gravity_and_walls():
    """Gravity-free, wall-free box: sum m a = 0 and sum m v constant to round-off (Verlet + Euler)."""
    rng = np.random.default_rng(11)
    dx, h, c0, rho0, gamma = 0.01, 0.01, 20.0, 1000.0, 7.0
    ix, iy = np.meshgrid(np.arange(20), np.arange(15), indexing="ij")
    x = (ix.ravel() + 0.5) * dx + rng.uniform(-0.1, 0.1, ix.size) * dx
    y = (iy.ravel() + 0.5) * dx + rng.uniform(-0.1, 0.1, ix.size) * dx
    n = x.size
    u, v = rng.normal(0, 0.3, n), rng.normal(0, 0.3, n)
    rho = rho0 * (1 + rng.normal(0, 1e-3, n))
    m = rho * dx * dx
    u_old, v_old, rho_old = u.copy(), v.copy(), rho.copy()
    skin = SKIN_FACTOR * h
    grid = Grid(-1.0, -1.0, 1.2, 1.2, 3 * h + skin)
    empty = np.zeros(0)
    cs_w = np.zeros(grid.ncx * grid.ncy + 1, np.int64)
    lists = VerletLists(grid, 3 * h, skin, dx, empty, empty, cs_w)
    p = np.empty(n)
    p0 = np.array([np.sum(m * u), np.sum(m * v)])
    scale = np.sum(m * np.hypot(u, v))
    for step in range(60):
        if lists.stale(x, y):  # re-sort and rebuild the Verlet lists as the solver does
            o, cs, out = grid.sort(x, y)
            assert out == 0
            x, y, u, v, rho, m = x[o], y[o], u[o], v[o], rho[o], m[o]
            u_old, v_old, rho_old = u_old[o], v_old[o], rho_old[o]
            lists.build(x, y, cs)
        eos.pressure_field(rho, rho0, c0, gamma, p)
        ax, ay, dr, vis = (np.empty(n) for _ in range(4))
        nbr, cnt, nbrw, cntw = lists.fluid_args
        equations.fluid_rates(x, y, u, v, rho, p, nbr, cnt, empty, empty, empty, empty, empty, empty, nbrw,
                              cntw, m, dx * dx, h, c0, 0.1, 0.1, 0.1, 0.0, 0.1, 0.0, ax, ay, dr, vis)
        force_scale = np.sum(m * np.hypot(ax, ay))
        assert abs(np.sum(m * ax)) < 1e-12 * force_scale and abs(np.sum(m * ay)) < 1e-12 * force_scale
        dt = integrator.time_step(ax, ay, vis, rho, empty, h, c0, rho0, gamma, 0.25)
        new = [np.empty(n) for _ in range(5)]
        integrator.verlet_step(x, y, u, v, rho, u_old, v_old, rho_old, ax, ay, dr, dt, step % 40 == 0, *new)
        u_old, v_old, rho_old = u, v, rho
        x, y, u, v, rho = new
    p1 = np.array([np.sum(m * u), np.sum(m * v)])
    np.testing.assert_allclose(p1, p0, atol=1e-12 * scale)
