"""The Snakemake workflow: schema in sync, dry-runs (default, .test, paper, SLURM profile),
parse-time config errors, post-processing on synthetic runs and the tiny end-to-end run.

Every Snakemake call runs in a copy of the workflow under tmp_path, so the repository's
results/, logs/ and .snakemake/ are never touched. The ``workflow``-marked tests execute jobs
(the end-to-end one needs the compiled solver); the others only parse and dry-run.
"""

from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from solver import study as S
from solver.io import write_dataset

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW_FILES = ("Snakefile", "workflow", "config", ".test", "profiles")
SCHEMA_PATH = Path("workflow") / "schemas" / "config.schema.yaml"


def copy_workflow(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    for name in WORKFLOW_FILES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__", "cluster"))
        else:
            shutil.copy2(src, dest / name)
    return dest


def snakemake(workdir: Path, *args: str, timeout: float = 120, env: dict | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, **(env or {})}
    env.pop("SNAKEMAKE_PROFILE", None)
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=workdir,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture
def wf(tmp_path) -> Path:
    return copy_workflow(tmp_path / "wf")


# ---------------------------------------------------------------------------------------------
# schema
# ---------------------------------------------------------------------------------------------
def test_generated_files_in_sync_with_solver_parameters():
    """The schema and the key tables of docs/configuration.md and config/README.md are generated from
    solver.config.PARAMETERS (workflow/scripts/make_schema.py); they must not drift."""
    r = subprocess.run(
        [sys.executable, str(ROOT / "workflow" / "scripts" / "make_schema.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    from solver.config import PARAMETERS

    schema = yaml.safe_load((ROOT / SCHEMA_PATH).read_text())
    assert set(schema["properties"]["case"]["properties"]) == set(PARAMETERS)
    table = (ROOT / "docs" / "configuration.md").read_text()
    assert all(f"| `{name}` |" in table for name in PARAMETERS)


def _leaves(schema, path=()):
    for key, sub in schema.get("properties", {}).items():
        yield path + (key,), sub
        if sub.get("type") == "object":
            yield from _leaves(sub, path + (key,))


def test_schema_documents_every_key():
    schema = S.load_schema(ROOT / SCHEMA_PATH)
    for path, sub in _leaves(schema):
        where = ".".join(path)
        assert sub.get("description"), where
        assert "unit" in sub, where
        if path[0] == "sweep" and len(path) == 2:
            # sweep lists have no schema default: the config file says what is swept (a default
            # for a required list could only drift from config/config.yaml)
            assert "default" not in sub, where
        elif path != ("sweep",):
            assert "default" in sub, where
        types = sub.get("type")
        types = types if isinstance(types, list) else [types]
        if {"number", "integer"} & set(types):
            assert {"minimum", "exclusiveMinimum"} & set(sub), f"{where}: no lower bound"
        if "array" in types:
            assert sub.get("minItems", 0) >= 1, where
            item = sub["items"]
            assert {"minimum", "exclusiveMinimum"} & set(item), f"{where}: items have no lower bound"


def test_default_configs_validate():
    schema = S.load_schema(ROOT / SCHEMA_PATH)
    for name in ("config/config.yaml", "config/paper.yaml", ".test/config.yaml"):
        cfg = S.check_config(yaml.safe_load((ROOT / name).read_text()), schema)
        st = S.Study.from_config(cfg)
        if name == "config/config.yaml":  # issue: >= 5 distances incl. 1.01 m, >= 2 dx, >= 3 tau
            assert len(cfg["sweep"]["wall_distance"]) >= 5 and 1.01 in cfg["sweep"]["wall_distance"]
            assert len(cfg["sweep"]["dx"]) >= 2 and len(cfg["sweep"]["tau"]) >= 3
        if name == "config/paper.yaml":
            assert 0.003 in cfg["sweep"]["dx"] and len(cfg["sweep"]["wall_distance"]) >= 7
        assert st.runs


def _documented_outputs(text: str) -> list[re.Pattern]:
    """The path patterns of config/README.md's "Outputs" block (``<x>``: any part, ``{a, b}``: each)."""
    block = text.split("\n## Outputs\n", 1)[1].split("```\n", 1)[1].split("```", 1)[0]
    out = []
    for line in block.splitlines():
        path = line.split("  #", 1)[0].strip()
        if not path:
            continue
        m = re.match(r"(.*)\{(.*)\}(.*)$", path)
        for variant in [m.group(1) + v.strip() + m.group(3) for v in m.group(2).split(",")] if m else [path]:
            out.append(
                re.compile(
                    "".join(
                        ".+" if part.startswith("<") else re.escape(part) for part in re.split(r"(<[^>]+>)", variant)
                    )
                )
            )
    return out


def test_config_readme_lists_every_output_of_the_default_study(wf):
    """Every file the default target makes (each job's output and benchmark in `snakemake -n
    --forceall`, rule all's inputs) matches a line of config/README.md's Outputs block."""
    r = snakemake(wf, "-n", "--forceall", "--cores", "2")
    assert r.returncode == 0, r.stderr + r.stdout
    files = set()
    for line in r.stdout.splitlines():
        key, _, rest = line.strip().partition(": ")
        if key in ("output", "benchmark"):
            files.update(f.strip() for f in rest.split(","))
    assert {"results/study.nc", "results/answer.nc", "results/answer.md", "results/figures/answer.png"} <= files
    patterns = _documented_outputs((ROOT / "config" / "README.md").read_text())
    undocumented = sorted(f for f in files if not any(p.fullmatch(f) for p in patterns))
    assert not undocumented, undocumented


def test_config_readme_validation_block_is_the_default_config():
    """The `validation:` block that config/README.md shows is the one of config/config.yaml."""
    text = (ROOT / "config" / "README.md").read_text()
    shown = [yaml.safe_load(b) for b in re.findall(r"```yaml\n(.*?)```", text, re.S)]
    shown = [b["validation"] for b in shown if isinstance(b, dict) and "validation" in b]
    assert shown == [yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["validation"]]


def test_workflow_extra_has_what_the_report_needs():
    """`pip install -e '.[workflow]'` (the quick start) gives `snakemake --report` every package it
    asks for ("Python package X must be installed to create reports") that snakemake itself does
    not require."""
    import importlib.metadata as md

    import snakemake

    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11

    asked = set()
    for path in Path(snakemake.__file__).parent.joinpath("report").rglob("*.py"):
        asked |= set(re.findall(r"Python package (\w+) must be installed", path.read_text()))
    assert "pygments" in asked  # the check finds what it looks for

    def names(reqs):
        return {re.split(r"[\s<>=!~;\[]", r, maxsplit=1)[0].lower() for r in reqs}

    deps = names(r for r in md.requires("snakemake") or [] if "extra ==" not in r)
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for extra in ("workflow", "test"):
        missing = {a.lower() for a in asked} - deps - names(extras[extra])
        assert not missing, (extra, missing)


# ---------------------------------------------------------------------------------------------
# dry-runs
# ---------------------------------------------------------------------------------------------
def _job_counts(stdout: str) -> dict[str, int]:
    """The first "job count" table of a dry run (without its total row); {} when none."""
    counts, on = {}, False
    for line in stdout.splitlines():
        parts = line.split()
        if not on:
            on = parts[:2] == ["job", "count"]
            continue
        if parts and parts[0] == "total":
            break
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    return counts


def _resolved(dx: float, L: float, H: float = 0.3, h_factor: float = 1.33) -> bool:
    """The close-wall rule, written out: L = 0 or L >= 3 h, h = h_factor H / round(H / dx)."""
    return L == 0.0 or L >= 3.0 * h_factor * H / round(H / dx) - 1e-9


def test_dry_run_default(wf):
    r = snakemake(wf, "-n", "--cores", "2")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    full = yaml.safe_load((wf / "config/config.yaml").read_text())
    cfg, ens = full["sweep"], full["ensemble"]
    # ensembles at every dx (ensemble.dx null): every dx runs every member, at the distances it resolves
    assert ens["dx"] is None
    pairs = [(d, L) for d in cfg["dx"] for L in cfg["wall_distance"]]
    n_runs = sum(_resolved(d, L) for d, L in pairs) * ens["members"]
    assert [(d, L) for d, L in pairs if not _resolved(d, L)] == [(0.02, 0.075)]
    n_free = len(cfg["dx"]) * ens["members"]  # one free-flow run per (dx, member), shared by every distance
    assert c["simulate"] == n_runs + n_free  # one rule for every kind of run
    assert c["filter"] == c["metrics"] == n_runs  # one of each per run, each writes every tau's file
    assert c["warmup"] == 1 and c["aggregate"] == 1 and c["answer"] == 1 and c["fig_answer"] == 1
    assert c["shallow"] == 1 and c["load_duration"] == 1  # one job each, not one per run or tau
    assert c["fig_pressure_map"] == len(cfg["dx"])
    assert "results/runs/dx~0.014/wall_distance~0.6/member~0/run.nc" in r.stdout
    assert "results/runs/dx~0.014/wall_distance~0.075/member~0/run.nc" in r.stdout
    assert "results/runs/dx~0.02/wall_distance~0.075/" not in r.stdout  # 3 h = 80 mm > 75 mm
    assert "results/filtered/dx~0.01/wall_distance~1.01/member~2/tau~0.002/filtered.nc" in r.stdout
    assert c["inflow"] == n_free and "simulate_free" not in c
    assert "results/free/dx~0.02/member~1/inflow.nc" in r.stdout and "results/free/dx~0.02/member~1/run.nc" in r.stdout
    assert "logs/simulate/free/dx~0.02/member~1.log" in r.stdout
    # the refinement checkpoint (answer.refine): round 1 is in the DAG, its runs come after it
    assert c["refine"] == full["answer"]["refine"]["rounds"] == 1
    assert "results/refine/round~1.yaml" in r.stdout
    # what it may add, said before the run (the plan printed at parse time)
    st = S.Study.from_config(S.check_config(full, S.load_schema(wf / SCHEMA_PATH)))
    ref = S.Refinement.from_study(st)
    most = ref.most_runs
    assert most == 2 * len(cfg["dx"]) * ens["members"]  # 2 distances x every dx x every member
    assert f"refinement (answer.refine) may add up to {most} simulations" in r.stderr
    assert "close walls (close_wall_rule: L >= 3 h_factor dx): not run at dx = 20 mm: L = 0.075 m" in r.stderr
    # the numbers README.md and docs/study.md give for the default study are this dry run's
    total = sum(c.values())
    extra = most * 3  # per added run: its simulation, its filter job and its metrics job
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert (
        f"`snakemake -n` lists {total} jobs, {c['simulate']} of them simulations ({n_runs} wall runs and "
        f"{n_free} free-flow runs;"
    ) in readme
    assert (
        f"the refinement round (answer.refine) then adds at most {most} simulations (2 distances × 3 dx × 3 "
        f"members) and {2 * most} filter/metrics jobs, {total} jobs + up to {extra} from refinement"
    ) in readme
    study = " ".join((ROOT / "docs" / "study.md").read_text().split())
    assert (
        f"The default config is {c['simulate']} simulations" in study and f"and {total} jobs in `snakemake -n`" in study
    )
    assert f"(at most {most} simulations, below)" in study and f"adds at most {most} simulations" in study
    assert f"+ 2 × {c['filter']} filter/metrics jobs" in study and c["filter"] == c["metrics"]
    assert f"is {n_runs} simulations ({len(cfg['wall_distance'])} distances × {len(cfg['dx'])} dx" in study


def test_dry_run_says_what_refinement_may_add_and_skips_it_where_the_answer_cannot_use_it(wf):
    """The small study of one dx x 2 distances x 2 members: no refinement job, and the plan says why;
    the default says before the run how many simulations the refinement may add."""
    (wf / "small.yaml").write_text(
        "sweep:\n  dx: [0.02]\n  wall_distance: [0.3, 0.6]\n  tau: [0.004]\nensemble:\n  members: 2\n"
    )
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "small.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    assert "refine" not in c and c["simulate"] == 2 * 2 + 2
    assert "refinement (answer.refine) is skipped: one swept dx (0.02 m)" in r.stderr
    assert "study: 6 simulations (4 wall runs, 2 free-flow runs)" in r.stderr
    (wf / "two.yaml").write_text(
        "sweep:\n  dx: [0.02, 0.014]\n  wall_distance: [0.3, 0.6]\n  tau: [0.004]\nensemble:\n  members: 2\n"
    )
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "two.yaml")
    assert r.returncode == 0 and "refine" not in _job_counts(r.stdout), r.stderr
    assert "refinement (answer.refine) is skipped: 2 member(s) at the finest dx (0.014 m)" in r.stderr


def test_dry_run_design_config(wf):
    """config/design.yaml: 4 dx x 12 distances x 8 members less the close walls a dx does not resolve,
    the c0 pair at the finest dx at 3 distances, one free-flow run per (dx, member); the counts its
    header and docs/study.md give."""
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "config/design.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    cfg = yaml.safe_load((wf / "config/design.yaml").read_text())
    sw, members = cfg["sweep"], cfg["ensemble"]["members"]
    assert len(sw["dx"]) >= 4 and min(sw["dx"]) <= 0.007 and members >= 8 and 0.0 in sw["wall_distance"]
    assert max(a / b for a, b in zip(sw["dx"], sw["dx"][1:])) < 1.5 and min(sw["wall_distance"][1:]) <= 0.03
    n_base = sum(_resolved(d, L) for d in sw["dx"] for L in sw["wall_distance"]) * members
    sub = cfg["sweep_subsets"]["c0_factor"]
    assert sub["dx"] == "finest" and len(sub["wall_distance"]) >= 3 and 1.01 in sub["wall_distance"]
    n_c0 = len(sub["wall_distance"]) * members
    n_free = len(sw["dx"]) * members
    assert c["simulate"] == n_base + n_c0 + n_free
    assert c["filter"] == c["metrics"] == n_base + n_c0  # one of each per run
    assert "results/runs/dx~0.007/wall_distance~0.03/c0_factor~28.284/member~7/run.nc" in r.stdout
    assert "results/runs/dx~0.007/wall_distance~0.03/member~7/run.nc" in r.stdout  # the base: no c0 part
    assert "results/runs/dx~0.02/wall_distance~0/member~7/run.nc" in r.stdout  # L = 0 at every dx
    assert "dx~0.01/wall_distance~0.03/" not in r.stdout and "dx~0.01/wall_distance~0.3/c0_factor" not in r.stdout
    head = " ".join((wf / "config/design.yaml").read_text().split())
    total = sum(c.values())
    assert f"{c['simulate']} simulations" in head and f"{total} jobs" in head
    study = " ".join((ROOT / "docs" / "study.md").read_text().split())
    assert f"`snakemake -n --configfile config/design.yaml` lists {total} jobs, {c['simulate']} of them" in study


def test_dry_run_refinement_rounds_are_checkpoints_in_the_dag(wf):
    """answer.refine.rounds = 2: both rounds are checkpoint jobs (round 2 waits for round 1); the
    candidate runs are declared (a run id at a candidate distance is a valid target); rounds = 0:
    no checkpoint."""
    (wf / "r2.yaml").write_text("answer:\n  refine:\n    rounds: 2\n")
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "r2.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    assert c["refine"] == 2 and "results/refine/round~2.yaml" in r.stdout
    assert "checkpoint" in r.stdout
    r = snakemake(
        wf, "-n", "--cores", "2", "results/runs/dx~0.01/wall_distance~0.375/member~2/run.nc", "--configfile", "r2.yaml"
    )
    assert r.returncode == 0 and _job_counts(r.stdout)["simulate"] == 1, r.stderr + r.stdout
    (wf / "r0.yaml").write_text("answer:\n  refine:\n    rounds: 0\n")
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "r0.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    assert "refine" not in _job_counts(r.stdout)


def test_a_config_of_ones_own_that_sets_only_the_sweep_runs(wf):
    """Snakemake merges --configfile over config/config.yaml: its ensemble.dx (null: every dx; or
    'finest') follows the user's sweep.dx (a literal list there would survive the merge and name a
    dx the sweep lacks)."""
    (wf / "my.yaml").write_text("sweep:\n  dx: [0.012, 0.008]\n  wall_distance: [0.6, 1.01]\n  tau: [0.004]\n")
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "my.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    members = yaml.safe_load((wf / "config/config.yaml").read_text())["ensemble"]["members"]
    assert _job_counts(r.stdout)["simulate"] == 2 * 2 * members + 2 * members  # and a free-flow run per (dx, member)
    for dx in ("0.008", "0.012"):
        assert f"results/runs/dx~{dx}/wall_distance~1.01/member~{members - 1}/run.nc" in r.stdout
    assert "dx~0.01/" not in r.stdout  # the default sweep's dx did not survive the merge
    # 'finest' follows the user's sweep too: the coarser dx runs member 0 only
    (wf / "mine.yaml").write_text(
        "sweep:\n  dx: [0.012, 0.008]\n  wall_distance: [0.6, 1.01]\n  tau: [0.004]\nensemble:\n  dx: finest\n"
    )
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "mine.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    assert _job_counts(r.stdout)["simulate"] == 2 * (2 + members - 1) + (1 + members)  # free: 1 at 12 mm, 3 at 8
    assert f"results/runs/dx~0.008/wall_distance~1.01/member~{members - 1}/run.nc" in r.stdout
    assert "dx~0.012/wall_distance~1.01/member~1/" not in r.stdout


def test_dry_run_test_config(wf):
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", ".test/config.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    assert c["simulate"] == 6 + 3 and c["filter"] == 6  # 6 wall runs, 3 free-flow runs


def test_dry_run_paper_config(wf):
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "config/paper.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    # 11 distances x 3 dx x 5 members (every dx), and a free-flow run per (dx, member)
    assert _job_counts(r.stdout)["simulate"] == 11 * 3 * 5 + 3 * 5
    assert "wall_distance~2.1/member~4/run.nc" in r.stdout


def test_dry_run_other_swept_key(wf):
    (wf / "sweep_alpha.yaml").write_text(
        "sweep:\n  dx: [0.012]\n  wall_distance: [1.01]\n  alpha: [0.02, 0.05]\nensemble:\n  members: 1\n"
    )
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "sweep_alpha.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    assert "results/runs/dx~0.012/wall_distance~1.01/alpha~0.05/run.nc" in r.stdout
    assert "results/figures/pressure_maps/dx~0.012_alpha~0.05.png" in r.stdout


def test_slurm_profile_parses_and_dry_runs(wf, tmp_path):
    prof = yaml.safe_load((wf / "profiles/slurm/config.yaml").read_text())
    assert prof["executor"] == "slurm"
    assert prof["set-resources"]["simulate"]["cpus_per_task"] == prof["set-threads"]["simulate"]
    # a dry run must not need sbatch: run it with a PATH that has none (only the interpreter's folder
    # and the system's basic tools, every sbatch removed)
    dirs = [str(Path(sys.executable).parent), "/usr/bin", "/bin"]
    tools = tmp_path / "bin"
    tools.mkdir()
    for d in dirs:
        for exe in Path(d).glob("*") if Path(d).is_dir() else []:
            if exe.name != "sbatch" and not (tools / exe.name).exists():
                (tools / exe.name).symlink_to(exe)
    path = str(tools)
    assert shutil.which("sbatch", path=path) is None and shutil.which("python3", path=path) is not None
    r = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--profile", "profiles/slurm"],
        cwd=wf,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PATH": path},
    )
    assert r.returncode == 0, r.stderr + r.stdout
    assert _job_counts(r.stdout)["simulate"] >= 10
    assert "cpus_per_task=4" in r.stdout
    # aggregation and plotting are local rules
    for rule in ("aggregate", "fig_study", "fig_pressure_map"):
        assert rule in (wf / "workflow/rules/common.smk").read_text().split("localrules:")[1]
    # the design study runs unchanged through the profile: its c0 pair's runs (half the time step) ask
    # for more time than the same run at the base c0
    r = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--profile", "profiles/slurm", "--configfile", "config/design.yaml"],
        cwd=wf,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PATH": path},
    )
    assert r.returncode == 0, r.stderr[-3000:] + r.stdout[-3000:]
    runtime = {}
    for block in r.stdout.split("\nrule simulate:")[1:]:
        wild = re.search(r"wildcards: simulation=(\S+)", block)
        res = re.search(r"runtime=(\d+)", block)
        if wild and res:
            runtime[wild.group(1)] = int(res.group(1))
    assert len(runtime) == _job_counts(r.stdout)["simulate"]
    base, c0 = "runs/dx~0.007/wall_distance~1.01/member~0", "runs/dx~0.007/wall_distance~1.01/c0_factor~28.284/member~0"
    assert runtime[c0] > runtime[base] >= 10


# ---------------------------------------------------------------------------------------------
# parse-time config errors (one per case)
# ---------------------------------------------------------------------------------------------
BAD_CONFIGS = {
    "wrong_type": ("case:\n  alpha: big\n", ["case.alpha", "number"]),
    "out_of_range": (
        "sweep:\n  dx: [0.012, -0.01]\n  wall_distance: [1.01]\n  tau: [0.002]\n",
        ["sweep.dx[1]", "out of range"],
    ),
    "unknown_key": ("case:\n  dxx: 0.01\n", ["case.dxx", "did you mean 'dx'"]),
    "empty_list": (
        "sweep:\n  dx: [0.012]\n  wall_distance: []\n  tau: [0.002]\n",
        ["sweep.wall_distance", "non-empty"],
    ),
    "exponent_string": (
        "sweep:\n  dx: [0.012]\n  wall_distance: [1.01]\n  tau: [1e-3]\n",
        ["sweep.tau[0]", "'1e-3' is a string", "1.0e-3"],
    ),
    "too_coarse": ("sweep:\n  dx: [0.05]\n  wall_distance: [1.01]\n  tau: [0.002]\n", ["dx~0.05", "too coarse"]),
    "bad_refine_rounds": ("answer:\n  refine:\n    rounds: -1\n", ["answer.refine.rounds", "out of range"]),
    "bad_refine_metric": (
        "answer:\n  refine:\n    metric: Phi_impact_impulse\n",
        ["answer.refine.metric", "'Phi_max'"],
    ),
}


@pytest.mark.parametrize("case", list(BAD_CONFIGS))
def test_bad_config_fails_at_parse_time(wf, case):
    text, needles = BAD_CONFIGS[case]
    (wf / "bad.yaml").write_text(text)
    r = snakemake(wf, "-n", "--cores", "1", "--configfile", "bad.yaml")
    assert r.returncode != 0
    out = r.stderr + r.stdout
    for needle in needles:
        assert needle in out, out
    assert "Job stats" not in out  # failed before building the DAG


# ---------------------------------------------------------------------------------------------
# execution
# ---------------------------------------------------------------------------------------------
def _check_study(path: Path, n_dx: int, n_L: int, n_tau: int, members: dict | None = None):
    """study.nc of a finished workflow; ``members``: {dx: number of ensemble members run there}."""
    ds = xr.open_dataset(path, engine="netcdf4")
    try:
        assert ds.sizes["dx"] == n_dx and ds.sizes["wall_distance"] == n_L and ds.sizes["tau"] == n_tau
        assert ds.sizes["sensor"] == 4 and ds.sizes["T"] > 10
        for name in (
            "Phi_max",
            "T_Phi_max",
            "Phi_first_peak",
            "T_first_peak",
            "T_impact",
            "P_max",
            "T_P_max",
            "P_corner_max",
            "Y_P_corner_max",
            "Phi",
            "Phi_pair_max",
            "T_runup",
            "T_fallback",
            *(
                f"Phi{f}_{p}_{k}"
                for f in ("", "_pair")
                for p in ("impact", "runup", "fallback")
                for k in ("max", "impulse")
            ),
        ):
            assert name in ds, name
            assert ds[name].attrs.get("units") is not None, name
        if members:
            assert ds.sizes["member"] == max(members.values())
            assert np.issubdtype(ds["member"].dtype, np.integer), ds["member"].dtype  # not float
            assert list(ds["member"].values) == list(range(ds.sizes["member"]))
            for dx, n in members.items():  # the members run, and only those
                run = ds["Phi_max"].sel(dx=dx).isel(member=slice(0, n))
                assert np.isfinite(run.values).all()
                assert np.isnan(ds["Phi_max"].sel(dx=dx).isel(member=slice(n, None)).values).all()
            ds = ds.isel(member=0)
        for name in ("Phi_max", "Phi_first_peak", "T_impact", "P_corner_max", "Phi_impact_max"):
            assert np.isfinite(ds[name].values).all(), name
        assert (ds["Phi_max"] >= ds["Phi_first_peak"]).all()
        assert (ds["T_first_peak"] >= ds["T_impact"]).all()
        assert (ds["T_Phi_max"] >= ds["T_impact"]).all()
        assert np.isfinite(ds["P_max"].sel(sensor="P1").values).all()
        assert ds["Phi"].dims[-1] == "T"
        assert ds.attrs["Conventions"].startswith("CF")
    finally:
        ds.close()


def _synthetic_runs(wf: Path, config: str, load=None):
    """Put synthetic run files (+ benchmark, warmup flag) where the simulate jobs would; ``load(L)``:
    the forces scaled by it, and runs at every refinement candidate too."""
    sys.path.insert(0, str(ROOT / "tests"))
    from synthetic import synthetic_run

    cfg = S.check_config(yaml.safe_load((wf / config).read_text()), S.load_schema(wf / SCHEMA_PATH))
    st = S.Study.from_config(cfg)
    runs = {**st.runs, **(S.Refinement.from_study(st).runs if load is not None else {})}
    for rid, case in runs.items():
        d = wf / "results" / "runs" / rid
        d.mkdir(parents=True)
        ds, _ = synthetic_run(dx=case["dx"], wall_distance=case["wall_distance"], t_end=case["t_end"], dt=2e-3)
        if load is not None:
            for v in ("Phi", "force", "Phi_pair", "force_pair"):
                ds[v] = ds[v] * load(case["wall_distance"])
        write_dataset(ds, d / "run.nc")
        (d / "case.yaml").write_text(yaml.safe_dump(S.nested_case(case)))
        (d / "benchmark.tsv").write_text("s\th:m:s\tmax_rss\n1.0\t0:00:01\t100.0\n")
    for fid, free in S.free_flow_runs(st).items():  # the free-flow runs (no gauges here: NaN inflow)
        d = wf / "results" / "free" / fid
        d.mkdir(parents=True)
        c = free["case"]
        ds, _ = synthetic_run(dx=c["dx"], wall_distance=c["wall_distance"], t_end=c["t_end"], dt=2e-3)
        write_dataset(ds, d / "run.nc")
        (d / "case.yaml").write_text(yaml.safe_dump(S.free_nested_case(S.free_flow_runs(st), fid)))
        (d / "benchmark.tsv").write_text("s\th:m:s\tmax_rss\n1.0\t0:00:01\t100.0\n")
    flag = wf / "results" / ".warmup" / f"solver-{S.job_hash('warmup')}.done"
    flag.parent.mkdir(parents=True)
    flag.write_text("synthetic\n")
    return st


@pytest.mark.workflow
def test_postprocessing_on_synthetic_runs(wf):
    """filter -> metrics -> study.nc -> figures -> report, without running the solver; then the
    rerun rule: editing a plotting script re-runs no simulation (and with the profiles' rerun
    triggers nothing at all)."""
    _synthetic_runs(wf, ".test/config.yaml")
    stale = wf / "results" / "figures" / "pressure_maps" / "dx~0.05.png"  # of a previous sweep
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"old figure")
    r = snakemake(wf, "--cores", "2", "--configfile", ".test/config.yaml", timeout=600)
    assert r.returncode == 0, r.stderr[-5000:]
    assert "rule simulate" not in r.stderr and "rule warmup" not in r.stderr
    assert not stale.exists()
    _check_study(wf / "results" / "study.nc", 2, 2, 2, members={0.03: 1, 0.025: 2})
    figs = sorted(p.name for p in (wf / "results" / "figures").rglob("*.png"))
    assert figs == [
        "answer.png",
        "dx_convergence.png",
        "dx~0.025.png",
        "dx~0.03.png",
        "force_history.png",
        "peaks_vs_distance.png",
        "tau_sensitivity.png",
    ]
    assert (wf / "logs" / "aggregate.log").read_text().startswith("wrote")

    rep = snakemake(wf, "--configfile", ".test/config.yaml", "--report", "results/report.html")
    assert rep.returncode == 0, rep.stderr[-3000:]
    html = (wf / "results" / "report.html").read_text(errors="replace")
    assert "peaks_vs_distance.png" in html and "Largest pair force" in html

    with open(wf / "workflow" / "scripts" / "plot_study.py", "a") as fh:
        fh.write("# edited\n")
    time.sleep(1)
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", ".test/config.yaml")
    assert r.returncode == 0
    jobs = _job_counts(r.stdout)
    assert "simulate" not in jobs and "filter" not in jobs and "metrics" not in jobs
    r = snakemake(wf, "-n", "--profile", "profiles/local", "--configfile", ".test/config.yaml")
    assert r.returncode == 0
    assert "Nothing to be done" in r.stdout + r.stderr


@pytest.mark.workflow
def test_refinement_checkpoint_on_synthetic_runs(wf):
    """answer.refine end to end on synthetic runs whose load Phi(L) = 1 + 3 (L/a) exp(1 - L/a) peaks
    at a = 0.6 m: round 1 brackets the largest of L = 0.8, 1.01 m by L = 0 and 1.01 and adds the
    midpoints 0.4 and 0.905 m; study.nc and the answer hold them, the answer's bracket is [0.4, 0.905]."""
    cfg = yaml.safe_load((wf / ".test/config.yaml").read_text())
    cfg["answer"] = {"refine": {"rounds": 1, "width": 0.05}}
    cfg["ensemble"] = {"members": 3, "dx": [0.025]}  # the answer's ensemble rule: >= 3 at the finest dx
    cfg["sweep"]["tau"] = [0.004]  # one filter period: half the filtering and metrics work
    (wf / "refine.yaml").write_text(yaml.safe_dump(cfg))
    _synthetic_runs(wf, "refine.yaml", load=lambda L: 1.0 + 3.0 * (L / 0.6) * np.exp(1.0 - L / 0.6))
    # the answer only (the figures are the other synthetic test's)
    r = snakemake(
        wf, "results/answer.nc", "results/answer.md", "--cores", "2", "--configfile", "refine.yaml", timeout=600
    )
    assert r.returncode == 0, r.stderr[-5000:]
    assert "rule simulate:" not in r.stderr and "checkpoint refine" in r.stderr
    rec = yaml.safe_load((wf / "results/refine/round~1.yaml").read_text())
    assert rec["added"] == [0.4, 0.905] and rec["bracket"] == [0.0, 1.01] and rec["state"] == "refining"
    with xr.open_dataset(wf / "results/study.nc", engine="netcdf4") as st:
        assert list(st["wall_distance"].values) == [0.4, 0.8, 0.905, 1.01]
    with xr.open_dataset(wf / "results/answer.nc", engine="netcdf4") as ans:
        assert int(ans["refine_rounds_used"]) == 1 and float(ans["refine_L_extreme"]) == 0.8
        assert (float(ans["refine_bracket_lower"]), float(ans["refine_bracket_upper"])) == (0.4, 0.905)
        assert ans["refine_stop"].attrs["flag_meanings"].split()[int(ans["refine_stop"])] == "rounds_used"
        assert list(ans["refine_round"].values) == [1, 0, 1, 0]
    assert "bracket [0.4 m, 0.905 m" in (wf / "results/answer.md").read_text()


@pytest.mark.workflow
def test_a_study_whose_answer_cannot_use_a_refinement_skips_it_and_the_answer_says_why(wf):
    """One dx (no grid convergence to judge a refined point) with answer.refine.rounds 1: no round
    runs, and answer.nc (refine_why_off) and answer.md carry the reason."""
    cfg = yaml.safe_load((wf / ".test/config.yaml").read_text())
    cfg["sweep"].update(dx=[0.025], tau=[0.004])
    cfg["answer"] = {"refine": {"rounds": 1}}
    (wf / "one_dx.yaml").write_text(yaml.safe_dump(cfg))
    _synthetic_runs(wf, "one_dx.yaml")
    r = snakemake(
        wf, "results/answer.nc", "results/answer.md", "--cores", "2", "--configfile", "one_dx.yaml", timeout=600
    )
    assert r.returncode == 0, r.stderr[-5000:]
    assert "checkpoint refine" not in r.stderr and not (wf / "results" / "refine").exists()
    why = "one swept dx (0.025 m): grid convergence cannot be judged, so no refined point could be vouched for"
    assert f"refinement (answer.refine) is skipped: {why}" in r.stderr
    with xr.open_dataset(wf / "results/answer.nc", engine="netcdf4") as ans:
        assert ans.attrs["refine_why_off"] == why
    assert why in (wf / "results/answer.md").read_text()


def _copy_package(dest: Path) -> dict[str, str]:
    """A copy of the solver package under ``dest``; the environment that makes Snakemake (and its
    jobs) import the copy, so a test can edit the package's sources."""
    shutil.copytree(
        Path(S.__file__).resolve().parents[1], dest / "solver", ignore=shutil.ignore_patterns("__pycache__")
    )
    return {"PYTHONPATH": str(dest)}


def _dry_run_jobs(wf: Path, env: dict) -> dict[str, int]:
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", ".test/config.yaml", env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    return _job_counts(r.stdout)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The real solver on .test/config.yaml (dx 0.03/0.025 m, 2 distances, 2 tau, T_end ~ 3.5),
    run once with the README's plain command for the tests below (study, rerun rule, report, the
    README's Python snippet); the package is a copy that a test may edit (and restores)."""
    base = tmp_path_factory.mktemp("tiny")
    wf = copy_workflow(base / "wf")
    env = _copy_package(base / "src")
    t0 = time.perf_counter()
    r = snakemake(wf, "--cores", "2", "--configfile", ".test/config.yaml", timeout=900, env=env)
    elapsed = time.perf_counter() - t0
    assert r.returncode == 0, r.stderr[-6000:]
    return {"wf": wf, "env": env, "pkg": base / "src" / "solver", "elapsed": elapsed}


@pytest.mark.workflow
def test_end_to_end_tiny_and_rerun_rule_per_layer(tiny):
    """The tiny run's outputs; then what `snakemake -n` lists after an edit of each layer of the
    package (the rerun rule, profiles/default + the layer hashes of common.smk)."""
    wf, env, elapsed = tiny["wf"], tiny["env"], tiny["elapsed"]
    _check_study(wf / "results" / "study.nc", 2, 2, 2, members={0.03: 1, 0.025: 2})
    ans = xr.open_dataset(wf / "results" / "answer.nc", engine="netcdf4")
    try:
        assert ans.sizes["wall_distance"] == 2 and "dominant_phase" in ans
        assert "Phi_pair_fallback_max" in ans and "Phi_fallback_max" in ans  # the pair force, the array beside it
        # the free flow's incoming flux at both distances, and C beside the loads
        assert (ans["Phi_in_max"] > 0).all() and "Phi_pair_fallback_max_C" in ans
        assert ans["Phi_pair_max_L_extreme"].dims == ("tau",) and "local_slope" in ans
        # the shallow-water reference at both distances, and each phase's ratio to it
        assert ((ans["Phi_sw_max"] > 0.5) & (ans["Phi_sw_max"] < 1.0)).all() and "Phi_pair_impact_max_sw" in ans
        # the load-duration curve from 1 ms past the acoustic period
        ld = ans["load_duration"]
        assert ld.dims == ("tau_duration", "wall_distance") and float(ans["tau_duration"].max()) > float(
            ans["acoustic_period"]
        )
        # 2 dx: every grid part is not assessed (NaN), never 0; U is a lower bound
        assert np.isnan(ans["Phi_pair_max_U_grid"]).all() and np.isnan(ans["Phi_pair_max_U_c0"]).all()
        assert len(ans.data_vars) < 320, len(ans.data_vars)  # 578 before: what no reader used is dropped
    finally:
        ans.close()
    text = (wf / "results" / "answer.md").read_text()
    assert text.startswith("# Wall loads")
    screen = text.split("\n## ")[0].splitlines()
    assert len(screen) <= 15 and "N per m of wall" in screen[2] and "pair force" in screen[2]
    assert "grid not assessed (2 dx; >= 4 needed)" in screen[3] and "does not converge" not in text
    assert (wf / "results" / "figures" / "answer.png").stat().st_size > 10000
    ds = xr.open_dataset(wf / "results" / "study.nc", engine="netcdf4")
    try:
        ran = ds["T_impact"].where(np.isfinite(ds["Phi_max"]))  # members not run are NaN
        assert (ran.count() == 6 * 2) and (ran > 1.0).sum() == ran.count() and (ran < 3.5).sum() == ran.count()
    finally:
        ds.close()
    for rid in ("dx~0.03/wall_distance~0.8/member~0", "dx~0.025/wall_distance~1.01/member~1"):
        assert (wf / "results" / "runs" / rid / "benchmark.tsv").exists()
        assert (wf / "logs" / "simulate" / "runs" / f"{rid}.log").exists()
    assert list((wf / "results" / ".warmup").glob("solver-*.done"))  # kernels compiled once, first
    print(f"tiny end-to-end run: {elapsed:.1f} s")

    assert _dry_run_jobs(wf, env) == {}
    pkg = tiny["pkg"]
    everything = {"warmup", "simulate", "filter", "metrics", "inflow", "aggregate", "answer", "load_duration"}
    everything |= {"fig_study", "fig_pressure_map", "fig_answer", "answer_page"}
    seen = {}
    for edited, expected in (  # the jobs whose code imports the module, and those downstream of them
        ("cli.py", set()),
        ("study/jobs.py", set()),
        ("plots/study.py", {"fig_study", "fig_pressure_map"}),
        ("plots/answer.py", {"fig_answer", "answer_page"}),
        ("answer/markdown.py", {"answer", "fig_answer", "answer_page"}),
        ("post/metrics.py", {"metrics", "aggregate", "answer", "fig_study", "fig_answer", "answer_page"}),
        ("sph/kernel.py", everything),  # the shallow-water reference imports no sph
        ("config.py", everything | {"shallow"}),
        ("shallow/scheme.py", {"shallow", "answer", "fig_answer", "answer_page"}),
    ):
        path = pkg / edited
        original = path.read_text()
        path.write_text(original + "\n# edited by the test\n")
        try:
            jobs = _dry_run_jobs(wf, env)
        finally:
            path.write_text(original)
        seen[edited] = jobs
        assert set(jobs) - {"all"} == expected, (edited, jobs)
    assert seen["sph/kernel.py"]["simulate"] == 6 + 3 and seen["post/metrics.py"]["metrics"] == 6
    assert _dry_run_jobs(wf, env) == {}  # sources restored: nothing to do again
    # editing a workflow script re-runs nothing either (no "code" trigger in profiles/default)
    with open(wf / "workflow" / "scripts" / "plot_study.py", "a") as fh:
        fh.write("# edited\n")
    assert _dry_run_jobs(wf, env) == {}


#: one embedded file of a Snakemake report: "data_uri": "data:<mime>;charset=utf8;filename=<name>;base64,<data>"
_REPORT_FILE = re.compile(r'"data_uri":\s*"data:([^;",]+)((?:;[a-z]+=[^;",]*)*);base64,([A-Za-z0-9+/=]+)"')


def _report_files(html: str) -> dict[str, list[bytes]]:
    """file name -> the decoded contents of every file embedded in a Snakemake report."""
    out: dict[str, list[bytes]] = {}
    for _, params, data in _REPORT_FILE.findall(html):
        name = dict(p.split("=", 1) for p in params.strip(";").split(";") if "=" in p).get("filename")
        out.setdefault(name, []).append(base64.b64decode(data))
    return out


@pytest.mark.workflow
def test_report_of_the_tiny_run_holds_every_figure_and_the_answer(tiny):
    """`snakemake --report` after the tiny run (the README's command): the HTML embeds every
    figure of rule all and the answer page (results/answer.html, tests/test_report.py) byte for byte."""
    wf = tiny["wf"]
    rep = snakemake(wf, "--configfile", ".test/config.yaml", "--report", "results/report.html", env=tiny["env"])
    assert rep.returncode == 0, rep.stderr[-3000:]
    html = (wf / "results" / "report.html").read_text(errors="replace")
    embedded = _report_files(html)
    figures = sorted((wf / "results" / "figures").rglob("*.png"))
    assert sorted(p.name for p in figures) == [
        "answer.png",
        "dx_convergence.png",
        "dx~0.025.png",
        "dx~0.03.png",
        "force_history.png",
        "peaks_vs_distance.png",
        "tau_sensitivity.png",
    ]
    for path in [*figures, wf / "results" / "answer.html"]:
        assert path.read_bytes() in embedded.get(path.name, []), f"{path.name} is not in the report"
    assert (wf / "results" / "answer.md").read_text().startswith("# Wall loads")


def _python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, re.S)


def _run_snippet(code: str, cwd: Path):
    """Run a Python snippet in ``cwd`` (matplotlib without a display); its namespace."""
    import matplotlib

    matplotlib.use("Agg")
    here = os.getcwd()
    ns: dict = {}
    try:
        os.chdir(cwd)
        exec(compile(code, "snippet", "exec"), ns)
    finally:
        os.chdir(here)
    return ns


@pytest.mark.workflow
def test_readme_snippet_runs_and_its_figure_has_its_title_and_labels_inside(tiny, capsys):
    """The README's Python snippet runs on the tiny run's files; the title, axis labels and tick labels
    lie inside the saved figure and the y label is one line (xarray's automatic labels ran to four
    lines and cut the title off)."""
    import matplotlib.pyplot as plt

    code = _python_blocks((ROOT / "README.md").read_text())[0]
    assert "results/answer.nc" in code
    ns = _run_snippet(code, tiny["wf"])
    fig, ax = ns["fig"], ns["ax"]
    assert (tiny["wf"] / "results" / "Phi_pair_max.png").stat().st_size > 10000  # under results/
    assert not list(tiny["wf"].glob("*.png"))  # nothing in the repository's root
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    assert ax.get_title() and ax.get_xlabel() and ax.get_ylabel()
    # the title, the labels and every drawn tick label (the axes' tight box holds them all)
    boxes = {
        "title": ax.title.get_window_extent(renderer),
        "x label": ax.xaxis.label.get_window_extent(renderer),
        "y label": ax.yaxis.label.get_window_extent(renderer),
        "axes": ax.get_tightbbox(renderer),
    }
    for name, e in boxes.items():
        assert e.x0 >= box.x0 - 1 and e.x1 <= box.x1 + 1 and e.y0 >= box.y0 - 1 and e.y1 <= box.y1 + 1, name
    assert "\n" not in ax.get_ylabel() and "\n" not in ax.get_title() and not ax.get_title().endswith("...")
    plt.close("all")
    assert "wall_distance" in capsys.readouterr().out


@pytest.mark.workflow
def test_plain_command_resumes_after_ctrl_c(wf, tmp_path):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) while simulations run;
    then the README's plain command, unchanged, finishes the study (profiles/default:
    rerun-incomplete), and the interrupted jobs logged the solver's one-line message."""
    import signal

    env = {**os.environ, **_copy_package(tmp_path / "src")}
    env.pop("SNAKEMAKE_PROFILE", None)
    cmd = [sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", ".test/config.yaml"]
    proc = subprocess.Popen(
        cmd,
        cwd=wf,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group, like a terminal job
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 300
        logs = wf / "logs" / "simulate"
        while time.monotonic() < deadline and proc.poll() is None:
            if logs.is_dir() and any(p.stat().st_size > 0 for p in logs.rglob("*.log")):
                break  # a simulation job has started
            time.sleep(0.2)
        assert proc.poll() is None, "the workflow ended before it could be interrupted"
        time.sleep(1.5)
        os.killpg(proc.pid, signal.SIGINT)
        rc = proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert rc != 0  # it was interrupted, not finished
    assert not (wf / "results" / "study.nc").exists()
    r = snakemake(wf, "--cores", "2", "--configfile", ".test/config.yaml", timeout=900, env=env)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-6000:]
    assert "IncompleteFilesException" not in out
    _check_study(wf / "results" / "study.nc", 2, 2, 2, members={0.03: 1, 0.025: 2})
    assert _dry_run_jobs(wf, env) == {}


def _outputs_of(stdout: str, rule: str) -> list[str]:
    """The output files of a rule's jobs in a dry run's listing."""
    out, on = [], False
    for line in stdout.splitlines():
        if re.match(r"^(local)?(rule|checkpoint) \w+:", line.strip()):
            on = line.strip().split()[-1] == f"{rule}:"
        elif on and line.strip().startswith("output:"):
            out += [f.strip() for f in line.split(":", 1)[1].split(",")]
    return out


@pytest.mark.workflow
def test_adding_a_distance_to_a_finished_study_costs_its_wall_runs_only(tiny):
    """The free-flow runs gauge on a fixed grid along the tank, so a distance within the sweep is read
    from their stored records: `snakemake -n` schedules its wall runs (and the jobs after them), the
    inflow jobs that read it, and no free-flow run."""
    wf, env = tiny["wf"], tiny["env"]
    cfg = yaml.safe_load((wf / ".test/config.yaml").read_text())
    cfg["sweep"]["wall_distance"] = [0.8, 0.9, 1.01]
    (wf / "more.yaml").write_text(yaml.safe_dump(cfg))
    r = snakemake(wf, "-n", "--cores", "2", "--configfile", "more.yaml", env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    c = _job_counts(r.stdout)
    sims = _outputs_of(r.stdout, "simulate")
    assert sorted(f for f in sims if f.endswith("run.nc")) == [
        "results/runs/dx~0.025/wall_distance~0.9/member~0/run.nc",
        "results/runs/dx~0.025/wall_distance~0.9/member~1/run.nc",
        "results/runs/dx~0.03/wall_distance~0.9/member~0/run.nc",
    ]
    assert c["simulate"] == 3 and c["filter"] == c["metrics"] == 3 and c["inflow"] == 3
    assert not any("results/free/" in f for f in sims) and "warmup" not in c


@pytest.mark.workflow
def test_ctrl_c_in_a_figure_job_prints_one_line_not_a_traceback(tiny, tmp_path):
    """SIGINT to the whole process group (a terminal's Ctrl-C; the signal reset, since a background job
    ignores it) while a figure job draws: the job says so in one line, in the terminal and its log."""
    import signal

    wf = tmp_path / "wf"
    shutil.copytree(tiny["wf"], wf, symlinks=True)
    log = wf / "logs" / "figures" / "answer.log"
    log.unlink()
    env = {**os.environ, **tiny["env"]}
    env.pop("SNAKEMAKE_PROFILE", None)
    cmd = [sys.executable, "-m", "snakemake", "--cores", "1", "--configfile", ".test/config.yaml"]
    proc = subprocess.Popen(
        [*cmd, "--forcerun", "fig_answer", "results/figures/answer.png"],
        cwd=wf,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, like a terminal job
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 300
        while not log.exists() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)  # the job's log appears when its script enters its work
        assert proc.poll() is None, "the figure job ended before it could be interrupted"
        time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode != 0
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-4000:]
    line = "interrupted (SIGINT, Ctrl-C): the job's outputs are incomplete; log logs/figures/answer.log"
    assert line in err and log.read_text().strip() == line


# ---------------------------------------------------------------------------------------------
# validation against Lobovsky et al. (2014): target `validation`, not part of rule all
# ---------------------------------------------------------------------------------------------
def test_dry_run_validation_default(wf):
    r = snakemake(wf, "-n", "--cores", "2", "validation")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    # the validation has the gate, the default study not: no study run is the same case (a study
    # with case.gate_law = speed would lend its runs at 1.01 m: tests/test_study_sweep.py)
    assert c["simulate"] == 3 and "results/runs/" not in r.stdout
    assert (
        "results/validation/runs/dx~0.01/run.nc" in r.stdout
        and "logs/simulate/validation/runs/dx~0.003.log" in r.stdout
    )
    assert c["validation_filter"] == c["validation_figures"] == c["validation_table"] == 3
    assert c["validation_summary"] == c["validation_summary_figure"] == c["validation"] == 1
    assert "filter" not in c and "metrics" not in c and "aggregate" not in c
    assert "results/validation/runs/dx~0.01/run.nc" in r.stdout
    assert "results/validation/runs/dx~0.003/run.nc" in r.stdout
    for name in (
        "fig2_sensor_pressure.png",
        "fig3_force.png",
        "fig4_wall_pressure.png",
        "validation.csv",
        "snapshot_0_T2.48.png",
        "snapshot_4_T6.5.png",
    ):
        assert f"results/validation/dx~0.003/{name}" in r.stdout, name
    assert "results/validation/summary.csv" in r.stdout and "results/validation/resolution_sensitivity.png" in r.stdout
    # the default target does not include the validation
    r = snakemake(wf, "-n", "--cores", "2")
    assert r.returncode == 0
    assert not any(k.startswith("validation") for k in _job_counts(r.stdout))


def test_dry_run_validation_test_and_paper_config(wf):
    r = snakemake(wf, "-n", "--cores", "2", "validation", "--configfile", ".test/config.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    assert c["simulate"] == 2 and c["validation_figures"] == 2  # both its own runs (their snapshot_T differ)
    assert "results/runs/" not in r.stdout
    assert "results/validation/dx~0.025/snapshot_1_T2.8.png" in r.stdout
    r = snakemake(wf, "-n", "--cores", "2", "validation", "--configfile", "config/paper.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    # the paper study has no gate: the validation simulates its own runs
    assert c["simulate"] == 3 and "results/runs/" not in r.stdout
    assert "results/validation/runs/dx~0.003/run.nc" in r.stdout


@pytest.mark.parametrize(
    "text, needles",
    [
        ("validation:\n  tau: [0.002]\n  figure_tau: 0.004\n", ["validation.figure_tau", "must be one of"]),
        ("validation:\n  dx: [0.05]\n", ["validation dx~0.05", "too coarse"]),
        ("validation:\n  case:\n    dxx: 0.01\n", ["validation.case.dxx", "did you mean 'dx'"]),
    ],
)
def test_bad_validation_config_fails_at_parse_time(wf, text, needles):
    (wf / "bad.yaml").write_text(text)
    r = snakemake(wf, "-n", "--cores", "1", "validation", "--configfile", "bad.yaml")
    assert r.returncode != 0
    out = r.stderr + r.stdout
    for needle in needles:
        assert needle in out, out
    assert "Job stats" not in out


@pytest.mark.workflow
def test_validation_end_to_end_tiny(wf):
    """`snakemake validation` with the real solver on .test/config.yaml (dx 0.03/0.025 m to T = 4,
    ~15 s), then the report."""
    t0 = time.perf_counter()
    r = snakemake(wf, "--cores", "2", "validation", "--configfile", ".test/config.yaml", timeout=600)
    elapsed = time.perf_counter() - t0
    assert r.returncode == 0, r.stderr[-6000:]
    out = wf / "results" / "validation"
    for dx in ("0.03", "0.025"):
        for name in (
            "fig2_sensor_pressure.png",
            "fig3_force.png",
            "fig4_wall_pressure.png",
            "snapshot_0_T2.48.png",
            "snapshot_1_T2.8.png",
        ):
            assert (out / f"dx~{dx}" / name).stat().st_size > 1000, name
        assert (out / "runs" / f"dx~{dx}" / "benchmark.tsv").exists()
        assert (wf / "logs" / "simulate" / "validation" / "runs" / f"dx~{dx}.log").exists()
        run = xr.open_dataset(out / "runs" / f"dx~{dx}" / "run.nc", engine="netcdf4")
        try:
            np.testing.assert_allclose(run["T_snapshot"].values, [2.48, 2.8])
            assert run.attrs["wall_distance"] == 1.01 and run.attrs["column_length"] == 0.6
        finally:
            run.close()
    summary = xr.open_dataset(out / "summary.nc", engine="netcdf4")
    try:
        assert summary.sizes["dx"] == 2 and summary.sizes["tau"] == 1 and summary.sizes["sensor"] == 4
        imp = summary["impact_T"].sel(source="sim").values
        assert np.isfinite(imp).all() and (imp > 2.0).all() and (imp < 4.0).all()  # within the record
        assert np.isfinite(summary["first_peak_P"].sel(source="sim").values).all()
        assert np.isfinite(summary["rms_difference"].values).all()
    finally:
        summary.close()
    lines = (out / "summary.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 4 and lines[0].startswith("dx,tau,tau_T,sensor,Y")
    assert (out / "resolution_sensitivity.png").stat().st_size > 1000
    assert "first_peak_P" in (out / "dx~0.03" / "validation.csv").read_text()

    rep = snakemake(wf, "validation", "--configfile", ".test/config.yaml", "--report", "results/report.html")
    assert rep.returncode == 0, rep.stderr[-3000:]
    html = (wf / "results" / "report.html").read_text(errors="replace")
    assert "resolution_sensitivity.png" in html and "Fig. 2 for dx = 0.03 m" in html
    print(f"tiny validation run: {elapsed:.1f} s")


def test_dry_run_ensemble_validation(wf):
    r = snakemake(wf, "-n", "--cores", "2", "ensemble_validation", "--configfile", "config/lobovsky_ensemble.yaml")
    assert r.returncode == 0, r.stderr + r.stdout
    c = _job_counts(r.stdout)
    assert c["simulate"] == 10 and c["filter"] == 10 and c["ensemble_compare"] == 1
    assert "results/validation/ensemble_dx~0.006.md" in r.stdout
    assert "results/runs/dx~0.006/wall_distance~1.01/member~9/run.nc" in r.stdout
