"""Speed table of the WCSPH solver (not a test): python benchmarks/bench_solver.py [--full] [--quick]

Columns: dx, fluid and total particles, neighbours per fluid particle, threads, ms per step,
particle-steps per second (fluid + wall), pair evaluations per second, JIT (compile) time.
--full adds one complete run to T = 8 at dx = 6 mm.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

from solver.sph import geometry
from solver.config import Case
from solver.sph.kernel import SUPPORT
from solver.sph.neighbours import Grid, pairs_within
from solver.sph.simulate import simulate


def neighbours_per_particle(case):
    P = geometry.build(case)
    grid = Grid(-P.n_layers * P.dx - 1e-9, -P.n_layers * P.dx - 1e-9, P.x_wall + P.n_layers * P.dx + 1e-9,
                2 * case.geometry.tank_height, SUPPORT * P.h)
    x = np.r_[P.x, P.xw]
    y = np.r_[P.y, P.yw]
    o, cs, _ = grid.sort(x, y)
    pairs = pairs_within(x[o], y[o], cs, *grid.args, SUPPORT * P.h)
    fluid = o < P.x.size
    return np.count_nonzero(fluid[pairs[:, 0]]) / P.x.size


def jit_time():
    """Seconds to compile every kernel from scratch (empty cache) in a fresh process."""
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "solver", "warmup"], env=env, check=True, capture_output=True)
        return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--full", action="store_true", help="also a full run to T = 8 at dx = 6 mm")
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    jt = jit_time()
    simulate(Case.from_dict({"geometry": {"dx": 0.03}, "numerics": {"t_end": 0.05}}), progress=False)
    rows = []
    for dx in (0.006, 0.003):
        base = Case.from_dict({"geometry": {"dx": dx}})
        dt = base.numerics.cfl * base.h / base.c0
        t_end = args.steps * dt / base.time_scale
        case = base.replace(t_end=t_end, snapshot_T=[])
        nb = neighbours_per_particle(case)
        for threads in (1, 2):
            if threads > numba.config.NUMBA_NUM_THREADS:
                continue
            numba.set_num_threads(threads)
            ds = simulate(case, progress=False)
            a = ds.attrs
            ms = 1e3 * a["wall_time_s"] / a["n_steps"]
            rows.append((dx, a["n_fluid"], a["n_fluid"] + a["n_boundary"], nb, threads, ms,
                         a["particle_steps_per_s"], nb * a["n_fluid"] * a["n_steps"] / a["wall_time_s"], jt))
    hdr = ("dx [m]", "fluid", "total", "nbrs/fluid", "threads", "ms/step", "M p-steps/s", "M pairs/s", "JIT [s]")
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for r in rows:
        print(f"| {r[0]:g} | {r[1]} | {r[2]} | {r[3]:.1f} | {r[4]} | {r[5]:.2f} | {r[6] / 1e6:.2f} | "
              f"{r[7] / 1e6:.1f} | {r[8]:.1f} |")
    if args.full:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        case = Case.from_dict({"geometry": {"dx": 0.006}})
        t0 = time.perf_counter()
        ds = simulate(case, progress=False)
        total = time.perf_counter() - t0
        a = ds.attrs
        print(f"\nfull run dx = 6 mm to T = 8: {a['n_steps']} steps, loop {a['wall_time_s']:.1f} s "
              f"(total {total:.1f} s), {a['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s, "
              f"max Mach {a['mach_max']:.3f}")


if __name__ == "__main__":
    main()
