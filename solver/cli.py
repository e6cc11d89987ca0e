"""Command-line interface: ``python -m solver run | config | filter | validate | warmup``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .config import Case, ConfigError, parse_override


class UserError(Exception):
    """A user error: printed as one line, exit code 2."""


def _threads(n):
    import numba
    if n is None:
        return numba.config.NUMBA_NUM_THREADS
    if not 1 <= n <= numba.config.NUMBA_NUM_THREADS:
        raise UserError(f"--threads must be in 1..{numba.config.NUMBA_NUM_THREADS}, got {n}")
    numba.set_num_threads(n)
    return n


def load_case(path, sets) -> Case:
    overrides = dict(parse_override(s) for s in (sets or []))
    if path is None:
        return Case.from_dict({}, overrides)
    return Case.from_yaml(path, overrides)


def cmd_run(args):
    from .io import write_dataset
    from .sph.simulate import SimulationError, simulate

    case = load_case(args.case, args.set)
    threads = _threads(args.threads)
    print(f"dambreak-sph: dx = {case.geometry.dx:g} m, wall_distance = {case.geometry.wall_distance:g} m, "
          f"t_end = T {case.numerics.t_end:g}, {threads} thread(s)", file=sys.stderr)
    try:
        ds = simulate(case, progress=not args.quiet)
    except SimulationError as err:
        print(f"error: simulation stopped: {err}; no output written", file=sys.stderr)
        return 1
    ds.attrs["numba_threads"] = threads
    write_dataset(ds, args.output)
    a = ds.attrs
    print(f"wrote {args.output}: {a['n_steps']} steps, {a['n_fluid']} fluid + {a['n_boundary']} wall particles, "
          f"{a['wall_time_s']:.1f} s, {a['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s, "
          f"max Mach {a['mach_max']:.3f}", file=sys.stderr)
    return 0


def cmd_config(args):
    case = load_case(args.case, args.set)
    sys.stdout.write(case.to_yaml())
    return 0


def cmd_filter(args):
    from .post.filters import check_tau, default_tau, filter_run
    from .io import open_dataset, write_dataset

    ds = _open(args.run)
    taus = args.tau if args.tau else [default_tau(ds)]
    for tau in taus:
        if not tau > 0:
            raise UserError(f"--tau must be > 0 s, got {tau}")
        for msg in check_tau(ds, tau):
            print(f"warning: {msg}", file=sys.stderr)
    try:
        out = filter_run(ds, taus)
    except ValueError as err:  # repeated tau, not a run file
        raise UserError(str(err)) from None
    write_dataset(out, args.output)
    print(f"wrote {args.output}: tau = {', '.join(f'{t:g}' for t in taus)} s", file=sys.stderr)
    return 0


def cmd_validate(args):
    from .post.validation import format_table, validate, write_table

    ds = _open(args.filtered)
    try:
        table = validate(ds, tau=args.tau)
    except (ValueError, FileNotFoundError) as err:  # tau not in the file, data folder missing
        raise UserError(str(err)) from None
    print(format_table(table))
    if args.output:
        try:
            write_table(table, args.output)
        except ValueError as err:
            raise UserError(str(err)) from None
    return 0


def cmd_warmup(args):
    """Compile (and cache) every kernel with a tiny case."""
    from .sph.simulate import simulate

    case = Case.from_dict({"geometry": {"dx": 0.03, "wall_distance": 0.1},
                           "numerics": {"t_end": 0.05}})
    simulate(case, progress=False)
    if args.flag:
        Path(args.flag).parent.mkdir(parents=True, exist_ok=True)
        Path(args.flag).write_text(f"numba cache: {os.environ.get('NUMBA_CACHE_DIR', '(default)')}\n")
    print("kernels compiled", file=sys.stderr)
    return 0


def _open(path):
    from .io import open_dataset
    if not Path(path).is_file():
        raise UserError(f"no such file: {path}")
    return open_dataset(path)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m solver", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run one case and write the run file")
    r.add_argument("case", nargs="?", help="case YAML (optional; missing keys take defaults)")
    r.add_argument("--output", "-o", required=True, help="run file (netCDF) to write")
    r.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a case key (dotted or leaf name), repeatable")
    r.add_argument("--threads", type=int, help="Numba threads (default: all cores)")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.set_defaults(func=cmd_run)

    c = sub.add_parser("config", help="print the fully resolved case as YAML")
    c.add_argument("case", nargs="?")
    c.add_argument("--set", action="append", metavar="KEY=VALUE")
    c.set_defaults(func=cmd_config)

    f = sub.add_parser("filter", help="time filter eq. (8) of a run file's sensor and force series")
    f.add_argument("run")
    f.add_argument("--tau", type=float, nargs="+", metavar="SECONDS", help="filter period(s) tau [s]")
    f.add_argument("--output", "-o", required=True)
    f.set_defaults(func=cmd_filter)

    v = sub.add_parser("validate", help="compare a filtered run with Lobovsky et al. (2014)")
    v.add_argument("filtered")
    v.add_argument("--tau", type=float, help="which filter period [s] (default: the first)")
    v.add_argument("--output", "-o", help="table to write (.csv or .nc)")
    v.set_defaults(func=cmd_validate)

    w = sub.add_parser("warmup", help="compile and cache the kernels")
    w.add_argument("--flag", help="file to touch when done")
    w.set_defaults(func=cmd_warmup)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, UserError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
