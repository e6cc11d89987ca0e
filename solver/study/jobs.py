"""Job glue of the workflow: cluster resource estimates, log redirection, the rerun hash of each job.

Depends on :mod:`solver.config` only.

**Rerun rule** (``workflow/rules/common.smk``): every rule carries, as a ``params`` entry (a rerun
trigger), the hash of the code its job runs (:func:`job_hash`): the modules of :data:`JOBS` that
compute its output, the writer ``solver/io.py`` (:data:`WRITER`), and every module of ``solver/``
that they import, transitively (read from their import statements, at module level or inside a
function: :func:`imported_modules`), each file's path and bytes. So an edit re-runs exactly the jobs
whose code imports the edited module (and the jobs downstream of them, whose inputs change):
``solver/sph/`` or ``solver/config.py`` the simulations and everything after them,
``solver/post/metrics.py`` the metrics and what reads them, ``solver/answer/markdown.py`` the
answer, ``solver/plots/study.py`` the study figures. The glue re-runs nothing: the CLI
(``solver/cli.py``, which the simulate and filter jobs call but whose verbs only read, call one
function and write), ``solver/study/`` and the workflow scripts (the workflow profile
``profiles/default/``, read by a plain ``snakemake``, drops Snakemake's ``code`` trigger).
``config/README.md`` lists, generated from :data:`JOBS`, which jobs each module re-runs."""

from __future__ import annotations

import ast
import contextlib
import hashlib
import math
import os
from functools import lru_cache
from pathlib import Path
from typing import Iterable, Mapping

from ..config import PARAMETERS

#: Each kind of job (a rule of the workflow) and the modules that compute its output, dotted below
#: ``solver`` (the warmup compiles what the simulations run). :func:`job_hash` follows their imports.
JOBS = {
    "warmup": ("sph.simulate",),
    "simulate": ("sph.simulate",),
    "filter": ("post.filters",),
    "metrics": ("post.metrics",),
    "inflow": ("post.inflow",),
    "refine": ("answer.refine",),
    "aggregate": ("answer.aggregate",),
    "shallow": ("shallow.dambreak",),
    "load_duration": ("answer.duration",),
    "answer": (
        "answer.build",
        "answer.inflow",
        "answer.duration",
        "answer.refine",
        "answer.markdown",
        "post.validation_bias",
    ),
    "fig_study": ("plots.study",),
    "fig_pressure_map": ("plots.study",),
    "fig_answer": ("plots.answer",),
    "validation_filter": ("post.filters",),
    "validation_figures": ("plots.paper", "post.lobovsky"),
    "validation_table": ("post.validation",),
    "validation_summary": ("post.summary", "post.validation"),
    "validation_summary_figure": ("plots.validation",),
    "validation_levels": ("post.level_validation",),
    "validation_levels_figure": ("plots.levels", "post.lobovsky"),
    "ensemble_compare": ("post.ensemble",),
}
#: The module every job writes its outputs with (part of every job's hash).
WRITER = "io"


# ---- cost model, fitted to the benchmark rows of docs/speed.md (the fit: docs/cluster.md) ----------
#: Fluid particle-steps per second on one thread over a whole run: the paper case (dx = 3 mm,
#: T = 0 -> 8: 20 000 fluid particles x 50 095 steps in 350.7 s of loop; the float32 pair loop,
#: docs/speed.md's row "3 mm, T_end 8, 1 thread" of 2026-12-18, load 2.3-3.2). The wall particles
#: get no weight: a least-squares fit of the time per step = a n_fluid + b n_wall over the
#: sustained rows at 6, 3, 2, 1.5 mm of 2026-12-15 gives b < 0 (the fluid pair loops dominate a
#: step), and per fluid particle-step one thread is linear within 8 % over 6, 3, 2 mm (2026-12-18).
FLUID_STEPS_PER_S = 2.86e6
#: Speed-up of each thread beyond the first: the paper case's 1 -> 2 thread speed-up (1.76x) with
#: the float64 pair loop of 2026-12-15, not measured for the float32 loop (no 2-thread row of
#: 2026-12-18 got two free cores); more threads are an extrapolation.
THREAD_EFFICIENCY = 0.76
#: Steps per estimated step: dt is set by the largest local sound speed c0 (rho_max/rho0)^3 > c0
#: (and the force limit): 50 093 measured / 48 120 from c0 in the paper case (12 mm: 12 666 / 12 033).
STEP_FACTOR = 1.04
#: Peak memory [MB] of a run: the process (interpreter, numpy, Numba, xarray: ~200 MiB at 8 000
#: particles from rest), per particle (206 -> 287 MiB from 8 104 to 92 324 particles) and per
#: wall-array reading kept until the end (p and n per sensor and sample, and the run file's copies:
#: 432 - 223 MiB for 500 sensors x 10 019 samples at 3 mm to T = 8).
MEMORY_BASE_MB = 210.0
MEMORY_PER_PARTICLE_MB = 1.0e-3
MEMORY_PER_READING_MB = 44e-6
#: CPU seconds of a simulate job beyond its time loop (the interpreter, the imports, the Numba cache
#: load, the run file): the default study's 78 simulations took 3.8 s each beyond their loops, 1.4 s
#: of it a needless compiling child process, since removed (benchmark.tsv against the logged loop
#: time, 2026-12-18, this project's 2-core VM).
SIMULATION_JOB_S = 2.4
#: CPU seconds of a metrics or inflow job, and of a filter job beyond its filtering: the
#: interpreter, the imports, the script's Snakemake preamble (0.13 s) and Snakemake's bookkeeping
#: (2026-12-18, this project's 2-core VM: a filter job of the design study took 1.37 s + the term
#: of :data:`FILTER_S_PER_WORK`; metrics jobs 1.6 s at 3 tau in the quiet default study).
POSTPROCESS_JOB_S = 1.5
#: CPU seconds per tau of a metrics job beyond :data:`POSTPROCESS_JOB_S` (the design study's
#: metrics jobs took 2.3-3.5 s at 5 tau beside its other jobs).
METRICS_S_PER_TAU = 0.3
#: CPU seconds of the filter eq. (8) per unit of its work, wall-array rows x samples x samples in a
#: window of 6 tau, summed over tau (solver.post.filters: O(rows N K)): the least-squares fit of
#: 184 filter jobs of the design study (dx 20-7 mm, tau 2-50 ms, 2.4-21 s each; median residual
#: 30 %; 2026-12-18, beside its simulations).
FILTER_S_PER_WORK = 1.05e-8
#: Kernel support radius in units of h (SUPPORT of solver.sph.kernel; the study layer does not import
#: sph): the wall has ceil(3 h/dx) layers, and a refined wall stands no closer than 3 h (solver.study.refine).
KERNEL_SUPPORT = 3.0


def _case_value(case: Mapping, key: str):
    """A flat case value, else the solver's default for that key."""
    return case[key] if key in case else PARAMETERS[key].default


def cost_estimate(case: Mapping) -> dict[str, float]:
    """Particle counts, steps and samples of a run (flat case, SI units), as the solver builds it:
    dx fitted to the column height, ceil(3 h/dx) wall layers under the bed and beside the walls,
    dt from the sound speed c0 and the CFL number (times :data:`STEP_FACTOR`)."""
    g = float(_case_value(case, "g"))
    H = float(_case_value(case, "column_height"))
    dx = H / max(round(H / float(_case_value(case, "dx"))), 1)
    n_cols = max(round(float(_case_value(case, "column_length")) / dx), 1)
    n_fluid = n_cols * round(H / dx)
    n_bed = max(round((n_cols * dx + float(_case_value(case, "wall_distance"))) / dx), n_cols)
    n_side = max(round(float(_case_value(case, "tank_height")) / dx), 1)
    layers = math.ceil(KERNEL_SUPPORT * float(_case_value(case, "h_factor")) - 1e-9)
    n_wall = layers * (n_bed + 2 * n_side + 2 * layers)
    c0 = float(_case_value(case, "c0_factor")) * math.sqrt(2 * g * H)
    dt = float(_case_value(case, "cfl")) * float(_case_value(case, "h_factor")) * dx / c0
    t_end = float(_case_value(case, "t_end")) * math.sqrt(H / g)
    n_steps = STEP_FACTOR * t_end / dt
    n_samples = n_steps / float(_case_value(case, "sample_every"))
    return {
        "fluid": float(n_fluid),
        "wall": float(n_wall),
        "layers": float(layers),
        "particles": float(n_fluid + n_wall),
        "steps": n_steps,
        "samples": n_samples,
        "y_wall": float(n_side),
    }


def runtime_seconds(case: Mapping, threads: int = 1) -> float:
    """Estimated wall time [s] of the time loop of one simulation on ``threads`` threads."""
    c = cost_estimate(case)
    speed = FLUID_STEPS_PER_S * (1 + THREAD_EFFICIENCY * (max(int(threads), 1) - 1))
    return c["fluid"] * c["steps"] / speed


def runtime_minutes(case: Mapping, threads: int = 1) -> int:
    """SLURM runtime request [min] of one simulation: 3x :func:`runtime_seconds` (another node,
    a busy node) + 10 min."""
    return int(math.ceil(3 * runtime_seconds(case, threads) / 60 + 10))


def filter_seconds(case: Mapping, taus: Iterable[float]) -> float:
    """Estimated CPU seconds of the filter job of one run at ``taus`` [s]: the job's start and the
    filter's work, wall-array rows x samples x samples within 6 tau (:data:`FILTER_S_PER_WORK`)."""
    c = cost_estimate(case)
    t_end = float(_case_value(case, "t_end")) * math.sqrt(
        float(_case_value(case, "column_height")) / float(_case_value(case, "g"))
    )
    per_s = c["samples"] / t_end  # samples per second of record
    work = c["y_wall"] * c["samples"] * sum(6.0 * float(t) * per_s for t in taus)
    return POSTPROCESS_JOB_S + FILTER_S_PER_WORK * work


def study_cost(cases: Iterable[Mapping], taus: Iterable[float], free_cases: Iterable[Mapping] = ()) -> dict[str, float]:
    """CPU seconds of a study on one thread per job: ``simulation`` (the time loops of the wall runs
    ``cases`` and the free-flow runs ``free_cases``, :func:`runtime_seconds`), ``jobs`` (the rest:
    :data:`SIMULATION_JOB_S` per simulation, each wall run's filter job (:func:`filter_seconds`) and
    metrics job (:data:`POSTPROCESS_JOB_S` + :data:`METRICS_S_PER_TAU` per tau), one inflow job per
    free-flow run) and their ``total``; the ideal wall time on N cores is total / N."""
    cases, free_cases, taus = list(cases), list(free_cases), [float(t) for t in taus]
    sim = sum(runtime_seconds(c) for c in [*cases, *free_cases])
    jobs = SIMULATION_JOB_S * (len(cases) + len(free_cases)) + POSTPROCESS_JOB_S * len(free_cases)
    jobs += sum(filter_seconds(c, taus) + POSTPROCESS_JOB_S + METRICS_S_PER_TAU * len(taus) for c in cases)
    return {"simulation": sim, "jobs": jobs, "total": sim + jobs}


def memory_mb(case: Mapping) -> int:
    """SLURM memory request [MB] of one simulation: 1000 MB for the process and twice the
    size-dependent part of the fitted peak (particles, wall-array readings)."""
    c = cost_estimate(case)
    grows = MEMORY_PER_PARTICLE_MB * c["particles"] + MEMORY_PER_READING_MB * c["y_wall"] * c["samples"]
    return int(math.ceil(1000 + 2 * grows))


#: Exit status of a job interrupted by SIGINT (Ctrl-C): 128 + the signal's number, as a shell reports it.
INTERRUPTED = 130


@contextlib.contextmanager
def redirect_output(path):
    """Send this process's stdout and stderr (file descriptors 1 and 2, so also C-level output)
    to ``path`` (a Snakemake job's log) for the duration of the block.

    Every workflow script runs its work inside this block, which is also the workflow's one way of
    ending on Ctrl-C: a KeyboardInterrupt (SIGINT) inside it writes one line to the log and to the
    terminal, no traceback, and exits with status :data:`INTERRUPTED`; any other exception's
    traceback goes to the log and the exception propagates."""
    import sys

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    line = None
    with open(path, "a") as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            yield
        except KeyboardInterrupt:
            line = f"interrupted (SIGINT, Ctrl-C): the job's outputs are incomplete; log {path}"
            print(line, file=sys.stderr)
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
    if line is not None:
        print(line, file=sys.stderr, flush=True)
        raise SystemExit(INTERRUPTED)


def _package_root() -> Path:
    return Path(__file__).resolve().parents[1]


def _module_file(root: Path, parts: tuple[str, ...]) -> Path | None:
    """The file of module ``solver.<parts>`` below the package root ``root`` (a package: its
    ``__init__.py``), else None."""
    base = root.joinpath(*parts)
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return base.with_suffix(".py") if parts and base.with_suffix(".py").is_file() else None


def _with_packages(root: Path, parts: tuple[str, ...]) -> set[Path]:
    """The module ``solver.<parts>`` and the ``__init__.py`` of every package its import runs."""
    out = {root.joinpath(*parts[:k], "__init__.py") for k in range(len(parts) + 1)}
    out = {p for p in out if p.is_file()}
    f = _module_file(root, parts)
    return out | ({f} if f is not None else set())


def imported_modules(path: Path, root: Path) -> frozenset[Path]:
    """The files of the ``solver`` modules that the module at ``path`` imports -- absolute or
    relative, at module level or inside a function -- with the package ``__init__.py`` files that
    those imports run (``root``: the package folder ``solver/``)."""
    rel = path.relative_to(root).with_suffix("").parts
    out = set()
    for target, names in _imports(path.read_bytes(), rel[:-1]):
        out |= _with_packages(root, target)
        for name in names:  # from package import module
            if _module_file(root, (*target, name)) is not None:
                out |= _with_packages(root, (*target, name))
    out.discard(path)
    return frozenset(out)


@lru_cache(maxsize=None)
def _imports(source: bytes, package: tuple[str, ...]) -> tuple[tuple[tuple[str, ...], tuple[str, ...]], ...]:
    """(module below ``solver`` as parts, names imported from it) of every import of ``source``, a
    module of ``package`` (cached by the source text, so an edited file is read again)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                name = alias.name.split(".")
                if name[0] == "solver":
                    out.append((tuple(name[1:]), ()))
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                name = (node.module or "").split(".")
                if name[0] != "solver":
                    continue
                target = tuple(name[1:])
            else:
                up = package[: len(package) - (node.level - 1)] if node.level > 1 else package
                target = tuple(up) + (tuple(node.module.split(".")) if node.module else ())
            out.append((target, tuple(a.name for a in node.names)))
    return tuple(out)


def module_closure(modules: Iterable[str], root: Path | None = None) -> list[Path]:
    """The files of ``modules`` (dotted below ``solver``, e.g. ``"post.metrics"``) and of every
    ``solver`` module they import, transitively (:func:`imported_modules`), sorted."""
    root = Path(root) if root is not None else _package_root()
    todo: list[Path] = []
    for name in modules:
        parts = tuple(name.split("."))
        if _module_file(root, parts) is None:
            raise KeyError(f"no module solver.{name} under {root}")
        todo += sorted(_with_packages(root, parts))
    seen: set[Path] = set()
    while todo:
        f = todo.pop()
        if f not in seen:
            seen.add(f)
            todo += sorted(imported_modules(f, root) - seen)
    return sorted(seen)


def code_hash(modules: Iterable[str], root: Path | None = None) -> str:
    """sha256 (16 hex digits) over :func:`module_closure` of ``modules``: each file's path relative
    to the package root and its bytes, so adding, removing or editing any of them changes it."""
    root = Path(root) if root is not None else _package_root()
    h = hashlib.sha256()
    for p in module_closure(modules, root):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


def job_modules(job: str) -> tuple[str, ...]:
    """The modules whose code decides the outputs of a kind of job: its entry in :data:`JOBS` and
    :data:`WRITER` (every job writes its files through it, also where the CLI calls it)."""
    return (*JOBS[job], WRITER)


def job_hash(job: str, root: Path | None = None) -> str:
    """The rerun hash of a kind of job (a key of :data:`JOBS`): :func:`code_hash` of its modules
    (:func:`job_modules`)."""
    return code_hash(job_modules(job), root)


def rerun_table(jobs: Mapping[str, Iterable[str]] | None = None, root: Path | None = None) -> dict[str, list[str]]:
    """Every module of the package (path relative to ``solver/``) -> the kinds of job whose hash
    covers it (:data:`JOBS`), the rerun rule module by module (glue modules: none)."""
    root = Path(root) if root is not None else _package_root()
    jobs = JOBS if jobs is None else jobs
    cover = {job: set(module_closure((*mods, WRITER), root)) for job, mods in jobs.items()}
    files = sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)
    return {p.relative_to(root).as_posix(): [job for job, c in cover.items() if p in c] for p in files}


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
