"""solver.study.jobs: resource estimates and the rerun hashes per layer."""

from __future__ import annotations

from pathlib import Path

import pytest

from solver import study as S


# ---------------------------------------------------------------------------------------------
# resources and hashes
# ---------------------------------------------------------------------------------------------
def test_resource_estimates_scale():
    coarse = {"dx": 0.012, "wall_distance": 1.01, "t_end": 8.0}
    fine = {"dx": 0.003, "wall_distance": 1.01, "t_end": 8.0}
    assert S.runtime_minutes(fine) > S.runtime_minutes(coarse)
    assert S.runtime_minutes(fine, threads=8) < S.runtime_minutes(fine, threads=1)
    assert S.memory_mb(fine) > S.memory_mb(coarse) >= 1000


def _copy_package(tmp_path, monkeypatch):
    import shutil

    import solver
    from solver.study import jobs

    root = tmp_path / "solver"
    shutil.copytree(Path(solver.__file__).parent, root, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(jobs, "_package_root", lambda: root)
    return root


def test_layer_hashes_are_stable_and_distinct():
    hashes = {layer: S.source_hash(layer) for layer in S.LAYERS}
    assert hashes == {layer: S.source_hash(layer) for layer in S.LAYERS}
    assert len(set(hashes.values())) == len(hashes)
    assert all(len(h) == 16 for h in hashes.values())


@pytest.mark.parametrize("edited, changed", [
    ("sph/equations.py", {"sph"}),
    ("config.py", {"sph"}),
    ("post/metrics.py", {"post"}),
    ("plots/study.py", {"plots"}),
    ("cli.py", set()),
    ("io.py", set()),
    ("study/jobs.py", set()),
])
def test_editing_a_module_changes_only_its_layer_hash(tmp_path, monkeypatch, edited, changed):
    root = _copy_package(tmp_path, monkeypatch)
    before = {layer: S.source_hash(layer) for layer in S.LAYERS}
    with open(root / edited, "a") as fh:
        fh.write("\n# edited\n")
    after = {layer: S.source_hash(layer) for layer in S.LAYERS}
    assert {layer for layer in S.LAYERS if before[layer] != after[layer]} == changed


def test_a_new_module_joins_its_layer_hash(tmp_path, monkeypatch):
    root = _copy_package(tmp_path, monkeypatch)
    before = S.source_hash("post")
    (root / "post" / "new_metric.py").write_text("X = 1\n")
    assert S.source_hash("post") != before


def test_remove_stale_deletes_only_figures_not_in_the_current_list(tmp_path):
    from solver.study.jobs import remove_stale

    maps = tmp_path / "pressure_maps"
    maps.mkdir()
    for name in ("dx~0.012.png", "dx~0.006.png", "dx~0.5.png", "notes.txt"):
        (maps / name).write_text("x")
    gone = remove_stale(maps, [f"{maps}/dx~0.012.png", maps / "dx~0.006.png"])
    assert [p.name for p in gone] == ["dx~0.5.png"]
    assert sorted(p.name for p in maps.iterdir()) == ["dx~0.006.png", "dx~0.012.png", "notes.txt"]
    assert remove_stale(tmp_path / "missing", []) == []
