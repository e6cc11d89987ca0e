"""Job glue of the workflow: cluster resource estimates, log redirection, rerun hashes.

Depends on :mod:`solver.config` only.

Rerun rule (``workflow/rules/common.smk``): every rule carries the source hash of the layer it
runs as a ``params`` entry, and params are a rerun trigger. So

* a simulation re-runs when ``solver/sph/`` or ``solver/config.py`` changes (:data:`LAYERS` ``sph``),
* a filter, metrics, aggregate or validation-table job when ``solver/post/`` changes (``post``),
* a figure when ``solver/plots/`` changes (``plots``),

and nothing else (the CLI, ``solver/io.py``, ``solver/study/``, the workflow scripts) re-runs
anything: the workflow profile ``profiles/default/`` (read by a plain ``snakemake``) drops
Snakemake's ``code`` trigger. ``solver/io.py`` only encodes and writes what the layers computed.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
from pathlib import Path
from typing import Iterable, Mapping

from ..config import PARAMETERS

#: The package's layers and the sources whose text decides their results (paths relative to the
#: package root ``solver/``; a folder means every ``*.py`` below it).
LAYERS = {
    "sph": ("sph", "config.py"),
    "post": ("post",),
    "plots": ("plots",),
}


#: Measured throughput of the solver, 1 thread (2-core dev machine, dx = 0.012 m: 1.98e6)
#: [particle-steps per second and thread].
PARTICLE_STEPS_PER_S = 2.0e6


def _case_value(case: Mapping, key: str):
    """A flat case value, else the solver's default for that key."""
    return case[key] if key in case else PARAMETERS[key].default


def cost_estimate(case: Mapping) -> dict[str, float]:
    """Rough particle count, step count and sample count of a run (flat case, SI units)."""
    g = float(_case_value(case, "g"))
    H = float(_case_value(case, "column_height"))
    dx = float(_case_value(case, "dx"))
    n_fluid = float(_case_value(case, "column_length")) * H / dx ** 2
    tank = float(_case_value(case, "column_length")) + float(_case_value(case, "wall_distance"))
    n_wall_particles = 3 * (tank + 2 * float(_case_value(case, "tank_height"))) / dx
    c0 = float(_case_value(case, "c0_factor")) * math.sqrt(2 * g * H)
    dt = float(_case_value(case, "cfl")) * float(_case_value(case, "h_factor")) * dx / c0
    t_end = float(_case_value(case, "t_end")) * math.sqrt(H / g)
    n_steps = t_end / dt
    n_samples = n_steps / float(_case_value(case, "sample_every"))
    n_y_wall = float(_case_value(case, "tank_height")) / dx
    return {"particles": n_fluid + n_wall_particles, "steps": n_steps, "samples": n_samples,
            "y_wall": n_y_wall}


def runtime_minutes(case: Mapping, threads: int = 1) -> int:
    """SLURM runtime request [min] of one simulation: 3x the estimate (parallel efficiency 0.7
    per extra thread) + 10 min."""
    c = cost_estimate(case)
    speed = PARTICLE_STEPS_PER_S * (1 + 0.7 * (max(int(threads), 1) - 1))
    return int(math.ceil(3 * c["particles"] * c["steps"] / speed / 60 + 10))


def memory_mb(case: Mapping) -> int:
    """Memory request [MB] of one simulation: wall-array time series (p, n, P and copies) + 1 GB."""
    c = cost_estimate(case)
    return int(math.ceil(1000 + 6 * 8 * c["y_wall"] * c["samples"] / 1e6))


@contextlib.contextmanager
def redirect_output(path):
    """Send this process's stdout and stderr (file descriptors 1 and 2, so also C-level output)
    to ``path`` (a Snakemake job's log) for the duration of the block."""
    import sys

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with open(path, "a") as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            yield
        except BaseException:
            import traceback

            traceback.print_exc()
            raise
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def _package_root() -> Path:
    return Path(__file__).resolve().parents[1]


def _layer_files(parts: Iterable[str], root: Path) -> list[Path]:
    files: list[Path] = []
    for part in parts:
        p = root / part
        if p.is_dir():
            files += [f for f in p.rglob("*.py") if "__pycache__" not in f.parts]
        elif p.exists():
            files.append(p)
    return sorted(set(files))


def source_hash(layer: str | Iterable[str]) -> str:
    """sha256 (16 hex digits) over the sources of one layer of the installed package.

    ``layer`` is a key of :data:`LAYERS` (``"sph"``, ``"post"``, ``"plots"``) or an iterable of
    paths relative to the package root (files or folders). The hash covers each file's path
    relative to the root and its bytes, so adding, removing or editing a module of the layer
    changes it.
    """
    root = _package_root()
    parts = LAYERS[layer] if isinstance(layer, str) else tuple(layer)
    h = hashlib.sha256()
    for p in _layer_files(parts, root):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


def remove_stale(folder, keep: Iterable, pattern: str = "*.png") -> list[Path]:
    """Delete the files in ``folder`` matching ``pattern`` that are not in ``keep`` (paths), e.g.
    the pressure maps of a dx that the current sweep no longer has, so that no figure of a previous
    sweep is left beside the current ones. Safe when jobs run it side by side. Returns the
    deleted paths."""
    folder = Path(folder)
    keep = {Path(p).resolve() for p in keep}
    gone = []
    for p in sorted(folder.glob(pattern)) if folder.is_dir() else []:
        if p.resolve() not in keep:
            p.unlink(missing_ok=True)
            gone.append(p)
    return gone
