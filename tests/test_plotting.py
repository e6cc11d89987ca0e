"""Each figure function (paper Figs. 2-9) writes a non-empty PNG from synthetic data."""

from __future__ import annotations

import importlib.util
import runpy
from pathlib import Path

import numpy as np
import pytest

from solver import plotting, validation
from solver.filters import filter_run

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _make_run(**kwargs):
    # the synthetic run file of tests/test_filters.py (contracts.md layout)
    spec = importlib.util.spec_from_file_location("_synthetic_run", Path(__file__).with_name("test_filters.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.make_run(**kwargs)


@pytest.fixture(scope="module")
def run():
    return _make_run(n_time=600, n_wall=10, n_snap=2, n_part=300)


@pytest.fixture(scope="module")
def filtered(run):
    return filter_run(run, [1e-3, 3e-3])


def assert_png(path: Path):
    data = Path(path).read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 5000


def test_sensor_pressure_figure(filtered, tmp_path):
    path = plotting.sensor_pressure_figure(filtered, tmp_path / "fig2.png", tau=3e-3,
                                           experiment=validation.load_experiment(),
                                           band=validation.load_sensor2_band())
    assert_png(path)
    assert_png(plotting.sensor_pressure_figure(filtered, tmp_path / "fig2_bare.png"))


def test_force_figure(filtered, tmp_path):
    assert_png(plotting.force_figure(filtered, tmp_path / "fig3.png"))


def test_wall_pressure_map_figure(filtered, tmp_path):
    assert_png(plotting.wall_pressure_map_figure(filtered, tmp_path / "sub" / "fig4.png", max_columns=200))


def test_snapshot_figures(run, tmp_path):
    paths = plotting.snapshot_figures(run, [tmp_path / "s0.png", tmp_path / "s1.png"])
    for path in paths:
        assert_png(path)
    with pytest.raises(ValueError, match="index"):
        plotting.snapshot_figure(run, tmp_path / "x.png", 5)
    with pytest.raises(ValueError, match="paths"):
        plotting.snapshot_figures(run, [tmp_path / "only_one.png"])


class _Namedlist(dict):
    """Enough of snakemake.io.Namedlist for the script: attribute access, keys(), get()."""

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None


def test_plot_validation_script(run, filtered, tmp_path):
    from solver.io import write_dataset

    write_dataset(run, tmp_path / "run.nc")
    write_dataset(filtered, tmp_path / "filtered.nc")
    smk = type("Snakemake", (), {})()
    smk.input = _Namedlist(filtered=str(tmp_path / "filtered.nc"), run=str(tmp_path / "run.nc"))
    smk.output = _Namedlist(fig2=str(tmp_path / "fig2.png"), fig3=str(tmp_path / "fig3.png"),
                            fig4=str(tmp_path / "fig4.png"), snapshots=str(tmp_path / "snapshots"),
                            table=str(tmp_path / "validation.csv"))
    smk.params = _Namedlist(tau=3e-3)
    smk.log = [str(tmp_path / "plot.log")]
    script = Path(__file__).resolve().parents[1] / "workflow" / "scripts" / "plot_validation.py"
    runpy.run_path(str(script), init_globals={"snakemake": smk})
    for name in ("fig2", "fig3", "fig4"):
        assert_png(tmp_path / f"{name}.png")
    snaps = sorted((tmp_path / "snapshots").glob("*.png"))
    assert [p.name for p in snaps] == ["snapshot_0_T2.48.png", "snapshot_1_T2.80.png"]
    assert (tmp_path / "validation.csv").read_text().startswith("sensor,")
    assert "wrote" in (tmp_path / "plot.log").read_text()
    np.testing.assert_equal(len((tmp_path / "validation.csv").read_text().splitlines()), 5)
