"""Speed table of the WCSPH solver (not a test): python benchmarks/bench_solver.py [options]

Two modes, each row a fresh process (so that its peak memory is its own):

* ``rest``: ``--steps`` steps of the Lobovsky case from rest (no list rebuild after the first,
  almost no motion: the pair loop's speed);
* ``sustained``: a whole run of the Lobovsky case from T = 0 to ``--t-end`` (default 8) with the
  defaults in force: list rebuilds in the moving flow, sampling, re-initialisations.

Columns: mode, dx, fluid and total (fluid + wall) particles, threads, steps, list builds, loop
seconds, ms per step, particle-steps per second (fluid + wall), peak resident memory of the
process. ``--dx`` and ``--threads`` choose the rows; ``--t-end`` may be given per dx
(``--t-end 8 8 1 1``). Compile first (``python -m solver warmup``) so that no row pays the JIT.

    python benchmarks/bench_solver.py --mode rest sustained --dx 0.006 0.003 --threads 1 2
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys


def child(mode: str, dx: float, threads: int, steps: int, t_end: float) -> dict:
    """One row, in this process: run and return the attributes that the table needs."""
    import numba

    from solver.config import Case
    from solver.sph.simulate import simulate

    numba.set_num_threads(threads)
    simulate(Case.from_dict({"geometry": {"dx": 0.03}, "numerics": {"t_end": 0.05}}), progress=False)
    base = Case.from_dict({"geometry": {"dx": dx}, "output": {"snapshot_T": []}})
    if mode == "rest":
        t_end = steps * base.numerics.cfl * base.h / base.c0 / base.time_scale
    case = base.replace(t_end=t_end)
    a = simulate(case, progress=False).attrs
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB -> MiB (Linux)
    return dict(mode=mode, dx=dx, threads=threads, t_end=t_end, n_fluid=int(a["n_fluid"]),
                n_total=int(a["n_fluid"] + a["n_boundary"]), steps=int(a["n_steps"]),
                builds=int(a["n_list_builds"]), loop_s=float(a["wall_time_s"]),
                rate=float(a["particle_steps_per_s"]), peak_mib=peak)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mode", nargs="+", choices=("rest", "sustained"), default=["rest", "sustained"])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.006, 0.003, 0.002, 0.0015])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=300, help="steps of the rest mode")
    ap.add_argument("--t-end", type=float, nargs="+", default=[8.0],
                    help="T_end of the sustained mode: one value, or one per --dx")
    ap.add_argument("--json", help="also write the rows to this JSON file")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(**json.loads(args.child))))
        return
    t_ends = args.t_end if len(args.t_end) == len(args.dx) else [args.t_end[0]] * len(args.dx)
    rows = []
    hdr = ("mode", "dx [mm]", "T_end", "fluid", "total", "threads", "steps", "list builds", "loop [s]",
           "ms/step", "M particle-steps/s", "peak RSS [MiB]")
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr), flush=True)
    for mode in args.mode:
        for dx, t_end in zip(args.dx, t_ends):
            for threads in args.threads:
                spec = dict(mode=mode, dx=dx, threads=threads, steps=args.steps, t_end=t_end)
                out = subprocess.run([sys.executable, __file__, "--child", json.dumps(spec)], check=True,
                                     capture_output=True, text=True, env=dict(os.environ))
                r = json.loads(out.stdout.strip().splitlines()[-1])
                rows.append(r)
                print(f"| {mode} | {1e3 * dx:g} | {r['t_end']:.3g} | {r['n_fluid']} | {r['n_total']} | {threads} | "
                      f"{r['steps']} | {r['builds']} | {r['loop_s']:.1f} | {1e3 * r['loop_s'] / r['steps']:.2f} | "
                      f"{r['rate'] / 1e6:.2f} | {r['peak_mib']:.0f} |", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
