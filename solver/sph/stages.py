"""The named stages of a time step, each calling its kernels through one function.

:class:`Run` builds a run's objects (particles, walls, grid, neighbours, sampler); the driver
(:func:`solver.sph.simulate.simulate`) then repeats :func:`rebuild` (when stale), :func:`walls`,
:func:`reinit` (every ``reinit_every`` steps), :func:`sample` (every ``sample_every`` steps),
:func:`rates` and :func:`step`. The kernels are a backend's (:mod:`solver.sph.loops` on the
CPU); a second backend replaces them here, not the driver nor the physics.

Moving walls: :class:`solver.sph.boundary.Walls` has the hooks (:func:`step` moves its moving
particles by their body velocity, :func:`rebuild` re-bins them, the rebuild criterion includes
their displacement). The gate (:mod:`solver.sph.gate`) moves its own block: :func:`move_walls`
places it at each step's time and counts its lift in the criterion, :func:`rebuild` re-sorts it
in place or drops it once it has left the water, :func:`walls` gives it its acceleration.
"""

from __future__ import annotations

import math

import numpy as np

from ..config import Case
from . import geometry, integrator, loops, overtopping, wallforce
from .boundary import Walls
from .equations import PairParams
from .gate import Gate, GateLaw
from .kernel import SUPPORT
from .neighbours import SKIN_FACTOR, Neighbours, cell_origins, max_displacement2
from .sampling import Sampler, SimulationError
from .state import Fluid


class Run:
    """Everything one run carries between its stages (SI units)."""

    def __init__(self, case: Case):
        ph, nu = case.physics, case.numerics
        self.case = case
        self.parts = parts = geometry.build(case)
        h, c0, g = parts.h, case.c0, ph.g
        self.prm = PairParams(
            h=h,
            c0=c0,
            alpha=ph.alpha,
            beta=ph.beta,
            delta=ph.delta,
            delta_wall=ph.delta * ph.delta_wall_weight,
            k_hydro=ph.delta_hydrostatic * ph.rho0 * g / (c0 * c0),  # drho_H of a pair = k_hydro (y_i - y_j)
            g=g,
            vol_w=parts.vol_w,
            rho0=ph.rho0,
            gamma=ph.gamma,
        )
        skin = SKIN_FACTOR * h
        self.grid = geometry.tank_grid(parts, 2.0 * case.geometry.tank_height, SUPPORT * h + skin)
        self.walls = Walls(parts.xw, parts.yw, parts.txw, parts.tyw, wallforce.downstream_wall(parts.xw, parts.x_wall))
        if self.walls.bin(self.grid):
            raise SimulationError("wall particles outside the neighbour grid (internal error)")
        # the gate (solver.sph.gate): its block joins the wall arrays until it has left the water
        self.law = GateLaw.from_case(case)
        self.gate, self.fixed_walls, self.t_gate_clear = None, self.walls, math.nan
        if self.law is not None:
            w = self.walls
            self.gate = Gate(self.law, parts, self.grid, SUPPORT * h + skin, w.x, w.y, w.tx, w.ty)
            self.walls = Walls.shared(*self.gate.arrays[:4], self.gate.on_wall, self.gate.cs_w)
        self.n_gate, self.n_walls0 = (0 if self.gate is None else self.gate.n), self.walls.n
        self.fluid = Fluid(parts.x, parts.y, parts.rho, parts.mass)
        self.nb = Neighbours(self.grid, SUPPORT * h, skin)
        self.sampler = Sampler(case, parts, self.grid)
        self.lost = overtopping.Overtopped(np.sum(parts.mass), nu.max_overtopped_fraction)
        self.order = np.arange(parts.x.size)  # the fluid's cell sort (identity after a rebuild)
        self.cell_start = None
        self.t, self.n_steps, self.d2 = 0.0, 0, np.inf  # d2: largest squared displacement since the rebuild
        self.rho_max = self.rhow_max = ph.rho0
        self.a2max = self.visc_max = 0.0
        self.dts = []
        self.pen_max, self.pen_at = 0.0, (math.nan,) * 3  # deepest fluid centre in a wall [m], its x, y [m], T

    def stale(self) -> bool:
        """The neighbour ranges must be rebuilt (a fluid or moving wall particle moved > skin/2)."""
        return self.nb.stale(self.fluid.x, self.fluid.y, self.d2, self.walls.displacement2())

    def terms(self):
        """p, 1/rho, m/rho, p/rho^2 of the fluid by eq. (4); sets the largest fluid density."""
        f, ph = self.fluid, self.case.physics
        self.rho_max = loops.fluid_terms(
            f.rho, f.m, ph.rho0, self.case.c0, ph.gamma, f.p, f.inv_rho, f.vol, f.prho2, f.x, f.y, f.u, f.v, f.xo, f.yo,
            *f.terms32(),
        )  # fmt: skip


def rebuild(run: Run) -> None:
    """Drop the fluid that has left over a wall top (counted), re-bin moving walls, sort the fluid
    by cell and rebuild the candidate ranges; the pair kernels' per-particle values."""
    f, parts, case = run.fluid, run.parts, run.case
    T = run.t / case.time_scale
    gone = np.empty(f.n, np.bool_)
    depth = parts.n_layers * parts.dx
    n_gone, n_through, pen, k = overtopping.wall_check(f.x, f.y, parts.x_wall, case.geometry.tank_height, depth, gone)
    if pen > run.pen_max:
        run.pen_max, run.pen_at = pen, (f.x[k], f.y[k], T)
    if n_gone:  # left the open tank over a wall top: counted, then dropped (solver.sph.overtopping)
        keep = run.lost.remove(gone, run.t, f.m)
        if run.lost.exceeded():
            raise SimulationError(
                f"overtopped mass {run.lost.fraction:.3g} of the column exceeds numerics."
                f"max_overtopped_fraction = {case.numerics.max_overtopped_fraction:g} at T = {T:.4f}"
            )
        f.take(keep)
    if run.gate is not None and run.gate.clear(f.x, f.y):  # left the water: the fixed walls alone from now on
        run.walls, run.gate, run.t_gate_clear = run.fixed_walls, None, run.t
    elif run.gate is not None:
        run.gate.rebin()  # in place: run.walls shares its arrays
    elif run.walls.moving.any() or run.walls.cell_start is None:
        if run.walls.bin(run.grid):
            raise SimulationError(f"a moving wall particle left the neighbour grid at T = {T:.4f}")
    order, cs, outside = run.grid.sort(f.x, f.y)
    if outside or n_through:
        raise SimulationError(_escape_message(f.x, f.y, run.grid, parts, case, T))
    f.take(order)
    run.order, run.cell_start = np.arange(f.n), cs
    cell_origins(f.x, f.y, *run.grid.args[:6], f.xo, f.yo, f.cx32)
    run.nb.build(f.x, f.y, cs, run.walls.x, run.walls.y, run.walls.cell_start)
    run.d2 = 0.0
    run.terms()


def move_walls(run: Run) -> None:
    """Place the moving walls (a gate) at t; their displacement since the rebuild counts in the
    rebuild criterion beside the fluid's."""
    if run.gate is not None:
        run.d2 = max(run.d2, run.gate.move(run.t))


def walls(run: Run) -> None:
    """The wall state (Adami extrapolation) from the fluid at n; sets the largest wall density.
    A gate's particles take its acceleration a_w as g - a_w (:meth:`solver.sph.gate.Gate.accelerate`)."""
    w, f = run.walls, run.fluid
    run.rhow_max = loops.wall_state(w.positions(), f.pair_arrays(), f.p, run.nb.wf, run.prm, *w.state_arrays())
    if run.gate is not None and run.law.accel(run.t) != 0.0:
        run.rhow_max = run.gate.accelerate(run.t, f, w, run.nb.wf, run.prm)


def reinit(run: Run) -> None:
    """Eq. (6): the Shepard density of the fluid at n, then its pressures and the wall state. The
    step that follows is an Euler step (it does not use rho^{n-1}), so both leapfrog chains restart
    from the filtered field."""
    f, w = run.fluid, run.walls
    rho_new = np.empty(f.n)
    loops.shepard_density(f.pair_arrays(), w.pair_arrays(), run.nb.ff, run.nb.fw, run.prm, rho_new)
    f.reinitialised(rho_new)
    run.terms()
    walls(run)


def sample(run: Run) -> None:
    """One sample of the sensors, the pair force, the kinematics and the gauges (and checks)."""
    run.sampler.sample(run.t, run.fluid, run.walls, run.nb.fw, run.prm, run.order, run.cell_start, run.lost)


def rates(run: Run) -> None:
    """The rates of eqs. (2), (3), (5) of every fluid particle and the time step's maxima."""
    f, w = run.fluid, run.walls
    run.a2max, run.visc_max = loops.fluid_rates(
        f.pair_arrays(), f.pair_arrays32(), run.grid.cell, w.pair_arrays(), run.nb.ff, run.nb.fw, run.prm, *f.rates()
    )


def step(run: Run, t_stop: float, euler: bool) -> float:
    """The time step (at most to t_stop [s]) and the Verlet (or Euler) update of the fluid with
    eq. (4); moving walls follow their body velocity. Returns dt [s]."""
    f, nu, prm = run.fluid, run.case.numerics, run.prm
    rho_max = max(run.rho_max, run.rhow_max)
    dt = integrator.time_step(run.a2max, run.visc_max, rho_max, prm.h, prm.c0, prm.rho0, prm.gamma, nu.cfl)
    dt = min(dt, t_stop - run.t)
    if not dt > 0.0:
        raise SimulationError(f"time step collapsed (dt = {dt:g} s) at T = {run.t / run.case.time_scale:.4f}")
    run.d2, run.rho_max = integrator.verlet_step(
        (f.x, f.y, f.u, f.v, f.rho),
        (f.u_old, f.v_old, f.rho_old),
        f.rates(),
        dt,
        euler,
        f.m,
        prm.rho0,
        prm.c0,
        prm.gamma,
        (run.nb.x_ref, run.nb.y_ref),
        (f.xo, f.yo),
        *f.nxt,
        f.p,
        f.inv_rho,
        f.vol,
        f.prho2,
        *f.terms32(),
    )
    f.advance()
    run.walls.move(dt)
    run.t += dt
    run.n_steps += 1
    run.dts.append(dt)
    return dt


def warm_up(run: Run) -> None:
    """Call every kernel once (load it from the cache, or compile it) before the timed loop, on
    the initial state, and leave the run as it was."""
    rebuild(run)
    walls(run)
    f = run.fluid
    loops.shepard_density(f.pair_arrays(), run.walls.pair_arrays(), run.nb.ff, run.nb.fw, run.prm, np.empty(f.n))
    run.sampler.readings(f, run.order, run.cell_start)
    max_displacement2(f.x, f.y, f.x, f.y)  # the rebuild criterion where the integrator gives no d2, moving walls
    run.sampler.gauges.read(f.x, f.y, f.u, f.p, f.rho, f.m, run.order, run.cell_start, run.grid.args, run.prm.h)
    wallforce.wall_pair_force(f.pair_arrays(), run.walls.pair_arrays(), run.nb.fw, run.walls.on_wall, run.prm, f.fx)
    rates(run)
    integrator.time_step(0.0, 0.0, run.prm.rho0, run.prm.h, run.prm.c0, run.prm.rho0, run.prm.gamma, 0.25)
    scratch = tuple(np.empty(f.n) for _ in range(9))
    scratch32 = tuple(np.empty(f.n, np.float32) for _ in range(8))
    integrator.verlet_step(
        (f.x, f.y, f.u, f.v, f.rho),
        (f.u_old, f.v_old, f.rho_old),
        f.rates(),
        1e-9,
        True,
        f.m,
        run.prm.rho0,
        run.prm.c0,
        run.prm.gamma,
        (run.nb.x_ref, run.nb.y_ref),
        (f.xo, f.yo),
        *scratch,
        *scratch32,
    )
    run.nb.reset()  # the timed loop builds its own ranges
    run.d2 = np.inf


def stats(run: Run, wall_time: float) -> dict:
    """The run's statistics (attributes of the run file)."""
    dts, n0, nw = run.dts, run.parts.x.size, run.n_walls0
    return dict(
        n_steps=run.n_steps,
        wall_time_s=wall_time,
        dt_min=min(dts) if dts else 0.0,
        dt_max=max(dts) if dts else 0.0,
        dt_mean=float(np.mean(dts)) if dts else 0.0,
        mach_max=math.sqrt(run.sampler.vmax2) / run.case.c0,
        n_fluid=n0,
        n_boundary=nw,
        n_list_builds=run.nb.n_builds,
        particle_steps_per_s=run.n_steps * (n0 + nw) / wall_time if wall_time > 0 else 0.0,
        overtopped_mass=run.lost.mass,
        n_overtopped=run.lost.count,
        t_overtopped_first=run.lost.t_first,
        wall_penetration_max=run.pen_max,
        wall_penetration_at=run.pen_at,
        gauges=run.sampler.gauges,
        gate=dict(law=run.law, t_clear=run.t_gate_clear, n=run.n_gate),
    )


def _escape_message(x, y, grid, parts, case, T):
    """Where particles left the tank (through a wall or the bed, above the neighbour grid, or NaN)."""
    bad = ~((x >= grid.x0) & (x < grid.xmax) & (y >= grid.y0) & (y < grid.ymax))
    bad |= overtopping.through_a_wall(x, y, parts.x_wall, parts.n_layers * parts.dx)
    k = np.flatnonzero(bad)
    xb, yb = x[k[0]], y[k[0]]
    if not (np.isfinite(xb) and np.isfinite(yb)):
        where = "became NaN"
    elif yb < grid.y0:
        where = f"went through the bed (x = {xb:.4f} m, y = {yb:.4f} m)"
    elif yb >= grid.ymax:
        where = f"flew above y = {grid.ymax:.3f} m"
    else:
        where = f"went through a side wall (x = {xb:.4f} m, y = {yb:.4f} m)"
    return f"{k.size} fluid particle(s) left the tank at T = {T:.4f}: the first {where}"
