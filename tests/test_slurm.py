"""The parameter study through a real (local, single-node) SLURM cluster.

    pytest -m slurm tests/test_slurm.py          # root + apt-get (Debian) needed

The session fixture starts the cluster with workflow/cluster/local-slurm.sh
(installing slurmctld/slurmd/slurm-client/munge with apt-get when missing) and
stops it at the end (unless it was already running).  The test runs a tiny
sweep (.test/config.yaml with its coarsest dx: 2 wall distances x 2 tau) once
with ``snakemake --cores 2`` and once with ``snakemake --profile profiles/slurm
--profile profiles/slurm-local --profile <node caps>`` in two copies of one
snapshot of the workflow and solver, checks that every simulation ran as a
SLURM job and that both ``results/study.nc`` agree to round-off.

Skipped (with the reason) where SLURM cannot be brought up: not root, no
apt-get, ...; with CI=true it fails instead of skipping.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.slurm

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "workflow" / "cluster" / "local-slurm.sh"
CLUSTER_PROFILE = REPO / "profiles" / "slurm"
IN_CI = os.environ.get("CI", "").strip().lower() in {"1", "true", "yes"}
#: wall-clock limit of one snakemake run (timeout -k 30 SMK_TIMEOUT): the SLURM
#: executor ignores SIGTERM while it polls, so the hard kill matters
SMK_TIMEOUT = int(os.environ.get("DAMBREAK_SLURM_TEST_TIMEOUT", "900"))

#: workflow files copied into each run folder (as tests/test_workflow.py does)
WORKFLOW_FILES = ("Snakefile", "workflow", "config", ".test", "profiles")
#: resources that must not exceed the node (the cluster profile is sized for a real cluster)
CPU_KEYS = ("cpus_per_task", "threads", "_cores")


def _unavailable(reason: str):
    if IN_CI:
        pytest.fail(f"SLURM test must run in CI (CI=true) but cannot: {reason}")
    pytest.skip(reason)


def _profile_partition() -> str | None:
    """slurm_partition of profiles/slurm (the local cluster gets that name)."""
    cfg = CLUSTER_PROFILE / "config.yaml"
    if not cfg.exists():
        return None
    data = yaml.safe_load(cfg.read_text()) or {}
    res = data.get("default-resources") or {}
    if isinstance(res, list):  # ["slurm_partition=x", ...]
        res = dict(item.split("=", 1) for item in res if "=" in item)
    part = res.get("slurm_partition")
    return str(part).strip("'\"") if part else None


def _script(action: str, env: dict, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", str(SCRIPT), action],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
    )


@pytest.fixture(scope="session")
def slurm_cluster():
    """A running local SLURM cluster; yields {'partition', 'env', 'start_s'}."""
    if os.name != "posix" or not hasattr(os, "geteuid"):
        _unavailable("local SLURM cluster needs Linux")
    if os.geteuid() != 0:
        _unavailable("local SLURM cluster needs root (apt-get install, munged, slurmd)")
    if (
        shutil.which("slurmctld", path="/usr/sbin:/usr/bin:" + os.environ.get("PATH", "")) is None
        and shutil.which("apt-get") is None
    ):
        _unavailable("SLURM is not installed and there is no apt-get to install it")
    partition = _profile_partition() or "debug"
    env = dict(os.environ, LOCAL_SLURM_PARTITION=partition)
    was_running = _script("status", env, 60).returncode == 0
    t0 = time.monotonic()
    try:
        res = _script("start", env, 900)
    except subprocess.TimeoutExpired:
        _script("stop", env, 300)
        pytest.fail("local-slurm.sh start did not finish in 900 s")
    start_s = time.monotonic() - t0
    if res.returncode != 0 and not was_running:
        _script("stop", env, 300)  # whatever half started
    if res.returncode == 3:
        _unavailable((res.stderr.strip().splitlines() or ["local-slurm.sh: unavailable"])[-1])
    if res.returncode != 0:
        pytest.fail(f"local-slurm.sh start failed (rc {res.returncode}):\n{res.stderr[-4000:]}")
    parts = subprocess.run(["sinfo", "-h", "-o", "%R"], capture_output=True, text=True).stdout.split()
    if partition not in parts:
        pytest.fail(
            f"partition {partition!r} (from profiles/slurm) not in the running cluster "
            f"{parts}; run `bash {SCRIPT.relative_to(REPO)} stop` and retry"
        )
    print(f"\n[slurm] local-slurm.sh start: {start_s:.1f} s (partition {partition})")
    try:
        yield {"partition": partition, "env": env, "start_s": start_s}
    finally:
        if not was_running:
            res = _script("stop", env, 300)
            if res.returncode != 0:
                print(f"local-slurm.sh stop failed:\n{res.stderr}", file=sys.stderr)


def _tiny_sweep(src: Path, numba_cache: Path) -> dict:
    """.test/config.yaml with only its coarsest dx: 2 wall distances x 2 tau -> 2 wall runs and the
    free-flow run of that dx (3 simulations)."""
    cfg = yaml.safe_load((src / ".test" / "config.yaml").read_text())
    sweep = cfg["sweep"]
    sweep["dx"] = [max(sweep["dx"])]
    assert len(sweep["wall_distance"]) >= 2 and len(sweep["tau"]) >= 2, sweep
    sweep["wall_distance"] = sweep["wall_distance"][:2]
    sweep["tau"] = sweep["tau"][:2]
    cfg["ensemble"] = {"members": 1}  # .test's ensemble runs at a dx this sweep leaves out
    cfg["numba_cache_dir"] = str(numba_cache)  # one cache for both runs (compiled once)
    return cfg


def _n_simulations(cfg: dict) -> int:
    """The jobs of rule simulate: one per combination of the swept case keys and, without an ensemble,
    one free-flow run per combination of the keys other than the wall distance."""
    n = free = 1
    for key, values in cfg["sweep"].items():
        if key != "tau":
            n *= len(values)
            free *= len(values) if key != "wall_distance" else 1
    return n + free


def _snapshot(dst: Path) -> Path:
    """One copy of the solver and the workflow files for both runs.

    Both runs (and every SLURM job, which re-parses the Snakefile and re-hashes the solver
    sources) then see the same code even while the repository is being edited; the one
    solver location also means one numba cache.
    """
    if not (REPO / "Snakefile").exists():
        pytest.fail("no Snakefile in the repository")
    dst.mkdir(parents=True)
    for name in ("solver", *WORKFLOW_FILES):
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__", "cluster"))
        elif src.exists():
            shutil.copy2(src, dst / name)
    return dst


def _workflow_copy(snapshot: Path, dst: Path, config: dict) -> Path:
    dst.mkdir(parents=True)
    for name in WORKFLOW_FILES:
        src = snapshot / name
        if src.is_dir():
            shutil.copytree(src, dst / name)
        elif src.exists():
            shutil.copy2(src, dst / name)
    cfg = dst / "tiny-sweep.yaml"
    cfg.write_text(yaml.safe_dump(config, sort_keys=False))
    return cfg


def _node() -> tuple[int, int]:
    """(CPUs, memory MB) of the local cluster's node."""
    out = subprocess.run(
        ["sinfo", "-h", "-N", "-o", "%c %m"], capture_output=True, text=True, check=True
    ).stdout.split()
    return int(out[0]), int(out[1])


def _as_dict(entry) -> dict:
    """profile entries may be mappings or lists of 'key=value' strings"""
    if isinstance(entry, dict):
        return dict(entry)
    out = {}
    for item in entry or []:
        key, _, value = str(item).partition("=")
        out[key.strip()] = value.strip()
    return out


def _node_profile(base_profile: Path, dst: Path, cpus: int, mem_mb: int) -> Path:
    """A third profile that fits profiles/slurm's requests onto the single local node.

    sbatch rejects (EnforcePartLimits=ALL) a job asking for more CPUs or memory than the
    node has: set-threads / set-resources of the cluster profile are capped at the node, and
    the global `cores` / `resources: mem_mb` limits make Snakemake size the postprocess group
    jobs (whose CPUs and memory are the sums over the jobs run in parallel inside) to fit too.
    No global `cpus_per_task` limit: Snakemake counts it over all submitted jobs, so it would
    let only one node's worth of jobs be queued, and the node would idle between a job's end
    and the next status poll (up to 180 s); without it SLURM queues them (design study, 2026-12-24).
    Later --profile entries replace whole top-level keys, hence full (capped) copies.
    """
    base = yaml.safe_load((base_profile / "config.yaml").read_text()) or {}
    prof: dict = {"cores": cpus, "resources": {"mem_mb": mem_mb}}
    if "set-threads" in base:
        prof["set-threads"] = {r: min(int(n), cpus) for r, n in _as_dict(base["set-threads"]).items()}
    if "set-resources" in base:
        assert isinstance(base["set-resources"], dict), "profiles/slurm set-resources: use a mapping"
        capped = {}
        for rule, res in base["set-resources"].items():
            res = _as_dict(res)
            for key in CPU_KEYS:
                if key in res:
                    res[key] = min(int(res[key]), cpus)
            if "mem_mb" in res:
                res["mem_mb"] = min(int(res["mem_mb"]), mem_mb)
            capped[rule] = res
        prof["set-resources"] = capped
    dst.mkdir(parents=True, exist_ok=True)
    (dst / "config.yaml").write_text(
        "# generated by tests/test_slurm.py: profiles/slurm capped at the local node\n"
        + yaml.safe_dump(prof, sort_keys=False)
    )
    return dst


def _env(src: Path) -> dict:
    env = dict(os.environ)
    env.pop("SNAKEMAKE_PROFILE", None)
    env.pop("SLURM_CONF", None)  # the cluster reads /etc/slurm/slurm.conf
    # jobs inherit this environment (sbatch --export=ALL): the venv's python and the
    # snapshot of the solver package (ahead of the editable install) inside the jobs too
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), "/usr/sbin", "/usr/bin", env.get("PATH", "")])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(src), env.get("PYTHONPATH")]))
    return env


def _cancel_run(log: Path) -> None:
    """scancel what a killed/failed snakemake left queued (its jobs are named by the run id)."""
    text = log.read_text() if log.exists() else ""
    for run_id in set(re.findall(r"SLURM run ID: (\S+)", text)):
        subprocess.run(["scancel", "--name", run_id], capture_output=True)


def _snakemake(workdir: Path, args: list[str], log: Path, env: dict) -> float:
    cmd = ["timeout", "-k", "30", str(SMK_TIMEOUT), sys.executable, "-m", "snakemake", *args]
    t0 = time.monotonic()
    with open(log, "w") as fh:
        rc = subprocess.run(
            cmd, cwd=workdir, env=env, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL
        ).returncode
    wall = time.monotonic() - t0
    if rc != 0:
        _cancel_run(log)
        tail = log.read_text()[-6000:]
        what = f"timed out (killed after {SMK_TIMEOUT} s)" if rc in (124, 137) else f"failed (rc {rc})"
        pytest.fail(
            f"snakemake {what} after {wall:.0f} s in {workdir}:\n{' '.join(cmd)}\n--- log tail ({log}) ---\n{tail}"
        )
    return wall


#: study.nc variables that are timings or bookkeeping, different in any two runs
VOLATILE = re.compile(r"^(benchmark_.*|.*wall_time.*|git_.*)$")


def _comparable(path: Path):
    import xarray as xr

    ds = xr.load_dataset(path)
    return ds.drop_vars([v for v in ds.variables if VOLATILE.match(str(v))])


def test_sweep_on_slurm_matches_local(slurm_cluster, tmp_path):
    import xarray as xr

    partition = slurm_cluster["partition"]
    src = _snapshot(tmp_path / "src")
    env = _env(src)
    config = _tiny_sweep(src, tmp_path / "numba-cache")
    n_sim = _n_simulations(config)

    # 1) local reference run (its warmup also fills the shared numba cache)
    local_dir = tmp_path / "local"
    cfg = _workflow_copy(src, local_dir, config)
    t_local = _snakemake(local_dir, ["--cores", "2", "--configfile", str(cfg)], tmp_path / "local.log", env)

    # 2) the same sweep through SLURM: cluster profile + local overrides + node caps
    slurm_dir = tmp_path / "slurm"
    cfg = _workflow_copy(src, slurm_dir, config)
    cpus, mem = _node()
    node_profile = _node_profile(slurm_dir / "profiles" / "slurm", tmp_path / "profile-node", cpus, mem)
    profiles = ["--profile", "profiles/slurm", "--profile", "profiles/slurm-local", "--profile", str(node_profile)]
    slurm_log = tmp_path / "slurm.log"
    t_slurm = _snakemake(slurm_dir, [*profiles, "--configfile", str(cfg)], slurm_log, env)
    print(
        f"\n[slurm] tiny sweep ({n_sim} simulations): local --cores 2 {t_local:.1f} s, "
        f"SLURM {t_slurm:.1f} s; cluster start {slurm_cluster['start_s']:.1f} s"
    )

    # 3) the simulations ran as SLURM jobs
    text = slurm_log.read_text()
    submitted = re.findall(r"Job \S+ has been submitted with SLURM jobid (\d+) \(log: (\S+?)\)\.", text)
    assert submitted, f"no SLURM submissions in the snakemake log:\n{text[-4000:]}"
    sim_jobs = {sid: Path(p) for sid, p in submitted if "/rule_simulate/" in p}
    assert len(sim_jobs) == n_sim, f"expected {n_sim} simulate jobs on SLURM, got {submitted}"
    for sid, p in sim_jobs.items():  # kept by slurm-keep-successful-logs (profiles/slurm-local)
        assert p.exists(), f"missing SLURM log {p} of job {sid}"
        assert "rule simulate" in p.read_text(), p
    # slurmctld still knows them (MinJobAge): ran in the partition and completed
    sq = subprocess.run(
        ["squeue", "--states=all", "-h", "-o", "%i|%P|%T"], capture_output=True, text=True, env=env
    ).stdout
    states = dict((i, (part, st)) for i, part, st in (line.split("|") for line in sq.split()))
    for sid, _ in submitted:
        assert states.get(sid) == (partition, "COMPLETED"), (sid, states.get(sid), sq)

    # 4) same study, to round-off
    local_nc = local_dir / "results" / "study.nc"
    slurm_nc = slurm_dir / "results" / "study.nc"
    assert local_nc.exists() and slurm_nc.exists()
    xr.testing.assert_allclose(_comparable(local_nc), _comparable(slurm_nc), rtol=1e-12, atol=0)
