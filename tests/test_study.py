"""solver.study: config expansion, t_end rule, metrics on synthetic series, aggregation.

None of these needs the solver's kernels: runs are synthetic datasets that follow
docs/contracts.md ("Run file", "Filtered file").
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from solver import study as S

H = 0.3
G = 9.81
SENSOR_Y = [0.01, 0.05, 0.10, 0.267]


# ---------------------------------------------------------------------------------------------
# synthetic data (contracts.md)
# ---------------------------------------------------------------------------------------------
def synthetic_series(T, T_imp=2.4, first=(0.45, 0.4), maximum=(0.95, 3.6), p_peak=3.8):
    """Phi(T), P(sensor, T), P_wall(y, T) with known impact, first peak, maximum, corner peak.

    Phi: 0 before T_imp, a Gaussian first peak of height first[0] at T_imp + first[1] and the
    (rolling-wave) maximum maximum[0] at T_imp + maximum[1]. P1: NaN before impact, a peak
    p_peak at T_imp + 0.08, then hydrostatic-like 0.5.
    """
    T = np.asarray(T, dtype=float)
    after = T >= T_imp
    phi = np.where(after, first[0] * np.exp(-((T - T_imp - first[1]) / 0.15) ** 2)
                   + maximum[0] * np.exp(-((T - T_imp - maximum[1]) / 0.8) ** 2), 0.0)
    P = np.full((len(SENSOR_Y), T.size), np.nan)
    for k, _ in enumerate(SENSOR_Y):
        amp = p_peak / (1 + 2 * k)
        t0 = T_imp + 0.08 + 0.05 * k
        P[k] = np.where(T >= T_imp + 0.02 * k,
                        amp * np.exp(-((T - t0) / 0.05) ** 2) + 0.5 * (1 - np.exp(-(T - T_imp) / 0.3)), np.nan)
    return phi, P


def synthetic_run(dx=0.03, wall_distance=1.01, t_end=4.0, dt=1e-3, seed=0, noise=0.0):
    """A run file (contracts.md) with the series of :func:`synthetic_series`."""
    rng = np.random.default_rng(seed)
    ts = math.sqrt(H / G)
    time = np.arange(0.0, t_end * ts, dt)
    T = time / ts
    T_imp = 2.4 + (wall_distance - 1.01) / H / 2.0
    phi, P = synthetic_series(T, T_imp=T_imp)
    phi = phi + noise * rng.standard_normal(T.size)
    y_wall = np.arange(dx / 2, 0.8, dx)
    Yw = y_wall / H
    wet = (Yw[:, None] < 0.2 + 0.3 * np.clip(T - T_imp, 0, None)[None, :]) & (T >= T_imp)[None, :]
    Pw = np.where(wet, 3.9 * np.exp(-((T - T_imp - 0.08) / 0.05) ** 2)[None, :] * np.exp(-Yw[:, None] / 0.05)
                  + 0.4 * np.clip(1 - Yw[:, None], 0, None), np.nan)
    rho0 = 997.0
    scale = rho0 * G * H
    coords = {"time": ("time", time, {"units": "s"}), "T": ("time", T, {"units": "1"}),
              "sensor": ("sensor", [f"P{k + 1}" for k in range(len(SENSOR_Y))]),
              "y_sensor": ("sensor", np.array(SENSOR_Y) * H, {"units": "m"}),
              "Y": ("sensor", np.array(SENSOR_Y), {"units": "1"}),
              "y_wall": ("y_wall", y_wall, {"units": "m"}), "Y_wall": ("y_wall", Yw, {"units": "1"})}
    n_sensor = np.where(np.isfinite(P), 20.0, 0.0)
    ds = xr.Dataset(
        {"p_sensor": (("sensor", "time"), P * scale, {"units": "Pa"}),
         "P": (("sensor", "time"), P, {"units": "1"}),
         "n_sensor": (("sensor", "time"), n_sensor, {"units": "1"}),
         "n_max_sensor": ("sensor", np.full(len(SENSOR_Y), 28.0), {"units": "1"}),
         "p_wall": (("y_wall", "time"), Pw * scale, {"units": "Pa"}),
         "n_wall": (("y_wall", "time"), np.where(np.isfinite(Pw), 20.0, 0.0), {"units": "1"}),
         "n_max_wall": ("y_wall", np.full(y_wall.size, 28.0), {"units": "1"}),
         "P_wall": (("y_wall", "time"), Pw, {"units": "1"}),
         "force": ("time", phi * rho0 * G * H ** 2 / 2, {"units": "N m-1"}),
         "Phi": ("time", phi, {"units": "1"}),
         "front_x": ("time", np.minimum(0.6 + 2 * np.sqrt(G * H) * time, 0.6 + wall_distance), {"units": "m"}),
         "column_height_left": ("time", np.full(time.size, H), {"units": "m"})},
        coords=coords,
        attrs={"dx": dx, "dx_units": "m", "wall_distance": wall_distance, "wall_distance_units": "m",
               "column_height": H, "column_height_units": "m", "g": G, "rho0": rho0, "t_end": t_end,
               "h": dx, "c0": 24.3, "x_wall": 0.6 + wall_distance, "wall_time_s": 1.5, "n_fluid": 200,
               "n_steps": int(time.size), "dt_mean": dt, "mach_max": 0.1, "versions": "synthetic"})
    return ds, T_imp


def synthetic_filtered(tau=0.002, **kw):
    """A filtered file (contracts.md): the synthetic run with a tau dim of length 1 (unfiltered
    values, which keeps the known peaks exact)."""
    ds, T_imp = synthetic_run(**kw)
    out = ds.copy()
    for name in ("p_sensor", "P", "p_wall", "P_wall", "force", "Phi"):
        out[name] = ds[name].expand_dims(tau=[tau])
    out = out.assign_coords(tau_T=("tau", [tau * math.sqrt(G / H)]))
    return out, T_imp


# ---------------------------------------------------------------------------------------------
# naming
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("value, text", [(0.006, "0.006"), (0.0060, "0.006"), (6e-3, "0.006"), (1.01, "1.01"),
                                         (1.0, "1"), (1, "1"), (1e-5, "0.00001"), (0.1 + 0.2, "0.30000000000000004"),
                                         (40, "40"), (np.float64(0.0085), "0.0085")])
def test_format_value_is_stable(value, text):
    assert S.format_value(value) == text


def test_run_id():
    assert S.run_id({"dx": 0.006, "wall_distance": 1.01}, ["dx", "wall_distance"]) == "dx~0.006/wall_distance~1.01"


# ---------------------------------------------------------------------------------------------
# t_end rule
# ---------------------------------------------------------------------------------------------
def test_t_end_rule():
    assert S.t_end_for(1.01, 0.3) == 8.0
    far = S.t_end_for(2.0, 0.3)
    assert far == pytest.approx(8 + 0.99 / 0.3 / math.sqrt(2), abs=1e-4)
    assert S.t_end_for(0.8, 0.3) < 8.0
    assert S.t_end_for(0.0, 0.3, t_end_ref=1.0) == 0.5  # floor: half the reference time


def _config(**sweep):
    cfg = {"case": {}, "sweep": {"dx": [0.012, 0.0085], "wall_distance": [0.8, 1.01, 1.6], "tau": [0.001, 0.002]}}
    cfg["sweep"].update(sweep)
    return S.check_config(cfg, S.config_schema())


def test_study_expansion_and_t_end():
    st = S.Study.from_config(_config())
    assert len(st.runs) == 6
    assert st.run_ids[0] == "dx~0.012/wall_distance~0.8"
    assert st.runs["dx~0.012/wall_distance~1.01"]["t_end"] == 8.0
    assert st.runs["dx~0.012/wall_distance~1.6"]["t_end"] > 8.0
    assert st.runs["dx~0.012/wall_distance~1.6"]["dx"] == 0.012
    assert st.tau_ids == ["0.001", "0.002"]
    assert st.figure_tau == 0.001  # median (lower) of two
    assert st.groups == ["dx~0.012", "dx~0.0085"]
    assert st.nested_case("dx~0.012/wall_distance~0.8")["geometry"]["wall_distance"] == 0.8


def test_study_t_end_swept_is_explicit():
    st = S.Study.from_config(_config(t_end=[3.5]))
    assert st.run_dims == ["dx", "wall_distance", "t_end"]
    assert {c["t_end"] for c in st.runs.values()} == {3.5}
    assert "dx~0.012/wall_distance~1.6/t_end~3.5" in st.runs


def test_study_other_swept_key_and_rule_disabled():
    cfg = _config(alpha=[0.02, 0.05])
    cfg["t_end_rule"]["enabled"] = False
    st = S.Study.from_config(cfg)
    assert len(st.runs) == 12
    assert {c["t_end"] for c in st.runs.values()} == {8.0}
    assert st.group_of("dx~0.012/wall_distance~0.8/alpha~0.05") == "dx~0.012/alpha~0.05"
    assert st.group_title("dx~0.012_alpha~0.05") == "dx = 0.012, alpha = 0.05"
    assert st.group_labels("dx~0.012_alpha~0.05") == ["L = 0.8 m", "L = 1.01 m", "L = 1.6 m"]


def test_study_rejects_solver_cross_check():
    with pytest.raises(S.StudyConfigError, match="dx"):
        S.Study.from_config(_config(dx=[0.05]))  # < 10 particles across H


def test_figure_tau_must_be_swept():
    cfg = _config()
    cfg["figures"]["tau"] = 0.003
    with pytest.raises(S.StudyConfigError, match="figures.tau"):
        S.Study.from_config(cfg)


# ---------------------------------------------------------------------------------------------
# config validation (messages name the key)
# ---------------------------------------------------------------------------------------------
BASE = {"sweep": {"dx": [0.012], "wall_distance": [1.01], "tau": [0.002]}}


def _bad(**parts):
    import copy

    cfg = copy.deepcopy(BASE)
    for k, v in parts.items():
        if isinstance(v, dict):
            cfg.setdefault(k, {}).update(v)
        else:
            cfg[k] = v
    with pytest.raises(S.StudyConfigError) as err:
        S.check_config(cfg, S.config_schema())
    return str(err.value)


def test_check_config_fills_defaults():
    cfg = S.check_config(BASE, S.config_schema())
    assert cfg["metrics"]["impact_sensor"] == "P1"
    assert cfg["t_end_rule"]["enabled"] is True
    assert cfg["case"] == {}  # solver defaults are not copied into case
    assert set(cfg["sweep"]) == {"dx", "wall_distance", "tau"}  # optional sweep keys stay absent


def test_bad_type():
    msg = _bad(case={"alpha": "big"})
    assert "case.alpha" in msg and "number" in msg


def test_bad_range():
    msg = _bad(sweep={"dx": [-0.01]})
    assert "sweep.dx[0]" in msg and "out of range" in msg


def test_bad_unknown_key():
    msg = _bad(case={"dxx": 0.01})
    assert "case.dxx" in msg and "did you mean 'dx'" in msg


def test_bad_unknown_top_level_key():
    assert "'sweeps'" in _bad(sweeps={"dx": [0.01]})


def test_bad_empty_list():
    msg = _bad(sweep={"tau": []})
    assert "sweep.tau" in msg and "non-empty" in msg


def test_bad_exponent_string():
    msg = _bad(sweep={"tau": [0.002, "1e-3"]})
    assert "sweep.tau[1]" in msg and "1.0e-3" in msg


def test_sweep_overrides_case():
    cfg = S.check_config({**BASE, "case": {"dx": 0.02, "t_end": 3.0}}, S.config_schema())
    st = S.Study.from_config(cfg)
    assert [c["dx"] for c in st.runs.values()] == [0.012]
    assert [c["t_end"] for c in st.runs.values()] == [3.0]  # reference t_end at L = 1.01 m


def test_numba_cache_dir(monkeypatch):
    cfg = S.check_config(BASE, S.config_schema())
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    assert S.Study.from_config(cfg).numba_cache_dir == ".numba_cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/tmp/shared-cache")
    assert S.Study.from_config(cfg).numba_cache_dir == "/tmp/shared-cache"
    cfg["numba_cache_dir"] = "cache"
    assert S.Study.from_config(cfg).numba_cache_dir == "cache"


def test_bad_missing_sweep_key():
    import copy

    cfg = copy.deepcopy(BASE)
    del cfg["sweep"]["tau"]
    with pytest.raises(S.StudyConfigError, match="tau"):
        S.check_config(cfg, S.config_schema())


def test_list_keys_not_sweepable():
    assert "sensor_Y" in _bad(sweep={"sensor_Y": [[0.1]]})


# ---------------------------------------------------------------------------------------------
# metrics on synthetic series
# ---------------------------------------------------------------------------------------------
def test_impact_index():
    P = np.array([np.nan, np.nan, 0.05, 0.2, 3.0])
    assert S.impact_index(P, 0.1) == 3
    assert S.impact_index(np.full(4, np.nan), 0.1) is None


def test_first_peak_index_simple():
    phi = np.array([0, 0.1, 0.3, 0.45, 0.40, 0.30, 0.5, 0.9, 0.95, 0.6])
    assert S.first_peak_index(phi, 0, drop=0.1) == 3
    # never drops: the first peak is the maximum
    assert S.first_peak_index(np.array([0, 0.2, 0.5, 0.9]), 0) == 3
    # small wiggle below min_fraction * max is ignored
    phi = np.array([0, 0.05, 0.03, 0.2, 0.45, 0.3, 0.95, 0.5])
    assert S.first_peak_index(phi, 0, drop=0.1, min_fraction=0.2) == 4
    assert S.first_peak_index(np.full(3, np.nan), 0) is None


def test_run_metrics_known_peaks():
    ds, T_imp = synthetic_filtered(tau=0.002, t_end=7.0)
    m = S.run_metrics(ds, tau=0.002, coords={"dx": 0.03, "wall_distance": 1.01}, dT=0.01)
    dT_native = 1e-3 / math.sqrt(H / G)
    assert float(m.T_impact) == pytest.approx(T_imp, abs=2 * dT_native)
    assert float(m.Phi_first_peak) == pytest.approx(0.45, abs=2e-3)
    assert float(m.T_first_peak) == pytest.approx(T_imp + 0.4, abs=2 * dT_native)
    assert float(m.Phi_max) == pytest.approx(0.95, abs=2e-3)
    assert float(m.T_Phi_max) == pytest.approx(T_imp + 3.6, abs=2 * dT_native)
    assert float(m.Phi_max) >= float(m.Phi_first_peak)
    assert float(m.P_max.sel(sensor="P1")) == pytest.approx(3.8 + 0.5 * (1 - math.exp(-0.08 / 0.3)), abs=0.02)
    assert float(m.T_P_max.sel(sensor="P1")) == pytest.approx(T_imp + 0.08, abs=0.02)
    Y0 = 0.015 / H  # lowest wall sensor, y = dx/2
    assert float(m.P_corner_max) == pytest.approx(3.9 * math.exp(-Y0 / 0.05) + 0.4 * (1 - Y0), abs=0.01)
    assert float(m.Y_P_corner_max) == pytest.approx(Y0)
    assert float(m.T_P_corner_max) == pytest.approx(T_imp + 0.08, abs=2 * dT_native)
    assert float(m.tau) == 0.002 and float(m.dx) == 0.03
    assert m.Phi.dims == ("T",) and m.P.dims == ("sensor", "T")
    assert float(m.T[1] - m.T[0]) == pytest.approx(0.01)
    assert float(m.wall_time_s) == 1.5
    for name in ("Phi_max", "T_impact", "P_max", "Phi"):
        assert "units" in m[name].attrs and "long_name" in m[name].attrs


def test_run_metrics_impact_from_raw_readings():
    """The filter spreads valid readings back in time; T_impact comes from the raw run file."""
    raw, T_imp = synthetic_run(t_end=7.0)
    filt, _ = synthetic_filtered(t_end=7.0)
    P = filt["P"].values.copy()
    i0 = int(np.flatnonzero(np.isfinite(P[0, 0]))[0])
    P[0, 0, i0 - 5:i0] = 0.5  # smeared: 'valid' and above threshold 5 samples early
    filt["P"] = (filt["P"].dims, P)
    early = S.run_metrics(filt)
    m = S.run_metrics(filt, raw=raw)
    assert float(m.T_impact) == pytest.approx(T_imp, abs=0.01)
    assert float(early.T_impact) < float(m.T_impact)
    assert float(m.T_first_peak) > float(m.T_impact)


def test_run_metrics_with_noise_and_no_impact():
    ds, _ = synthetic_filtered(noise=0.002, t_end=7.0)
    m = S.run_metrics(ds)
    assert float(m.Phi_first_peak) == pytest.approx(0.45, abs=0.02)
    ds, _ = synthetic_filtered(t_end=2.0)  # ends before the impact
    m = S.run_metrics(ds)
    assert np.isnan(float(m.T_impact)) and np.isnan(float(m.Phi_first_peak))
    assert float(m.Phi_max) == 0.0


def test_on_grid_nan_past_end():
    grid = S.common_grid(2.0, 0.5)
    np.testing.assert_allclose(grid, [0, 0.5, 1.0, 1.5, 2.0])
    out = S.on_grid(np.array([0.0, 1.0]), np.array([0.0, 2.0]), grid)
    np.testing.assert_allclose(out[:3], [0, 1, 2])
    assert np.isnan(out[3:]).all()


# ---------------------------------------------------------------------------------------------
# grid convergence
# ---------------------------------------------------------------------------------------------
def test_grid_convergence_recovers_order():
    h = np.array([0.003, 0.0042, 0.006])
    f = 1.0 + 5.0 * h ** 2
    r = S.grid_convergence(h, f)
    assert r["order"] == pytest.approx(2.0, rel=1e-6)
    assert r["extrapolated"] == pytest.approx(1.0, rel=1e-9)
    assert r["gci_fine"] > 0 and r["oscillatory"] == 0
    assert np.isnan(S.grid_convergence(h[:2], f[:2])["order"])


# ---------------------------------------------------------------------------------------------
# aggregation -> study.nc
# ---------------------------------------------------------------------------------------------
def _metrics(dxs=(0.03, 0.025), Ls=(0.8, 1.01), taus=(0.002, 0.004)):
    out = []
    for dx in dxs:
        for L in Ls:
            for tau in taus:
                ds, _ = synthetic_filtered(tau=tau, dx=dx, wall_distance=L, t_end=5.0 + L)
                out.append(S.run_metrics(ds, coords={"dx": dx, "wall_distance": L}, dT=0.01))
    return out


def test_aggregate_study(tmp_path):
    ms = _metrics()
    st = S.aggregate(ms, ["dx", "wall_distance"])
    assert st["Phi_max"].dims == ("dx", "wall_distance", "tau")
    assert st["P_max"].dims == ("sensor", "dx", "wall_distance", "tau")
    assert st["Phi"].dims == ("dx", "wall_distance", "tau", "T")
    assert st["wall_time_s"].dims == ("dx", "wall_distance")
    assert list(st["sensor"].values) == ["P1", "P2", "P3", "P4"]
    # shorter run: NaN past its end on the common grid
    short = st["Phi"].sel(dx=0.03, wall_distance=0.8, tau=0.002)
    assert np.isnan(short.sel(T=6.0, method="nearest"))
    assert np.isfinite(st["Phi"].sel(dx=0.03, wall_distance=1.01, tau=0.002).sel(T=6.0, method="nearest"))
    assert st["tau_T"].dims == ("tau",)
    assert (st["Phi_max"] >= st["Phi_first_peak"]).all()
    assert st.attrs["Conventions"] == "CF-1.8"
    assert "dx" not in st.attrs and st.attrs["column_height"] == H
    path = S.write_dataset(st, tmp_path / "study.nc")
    back = xr.open_dataset(path, engine="netcdf4")
    assert set(back.dims) >= {"dx", "wall_distance", "tau", "sensor", "T"}
    assert back["dx"].attrs["units"] == "m" and back["tau"].attrs["units"] == "s"
    back.close()


def test_aggregate_convergence_variables():
    st = S.aggregate(_metrics(dxs=(0.03, 0.025, 0.02), Ls=(1.01,), taus=(0.002,)), ["dx", "wall_distance"])
    assert st["Phi_max_order"].dims == ("wall_distance", "tau")
    assert "Phi_max_gci" in st and "P_corner_max_extrapolated" in st


def test_aggregate_rejects_duplicates():
    ms = _metrics(dxs=(0.03,), Ls=(1.01,), taus=(0.002,))
    with pytest.raises(ValueError, match="duplicate"):
        S.aggregate(ms + ms, ["dx", "wall_distance"])


# ---------------------------------------------------------------------------------------------
# figures (Agg, from synthetic study data)
# ---------------------------------------------------------------------------------------------
def test_figures(tmp_path):
    from solver import figures

    st = S.aggregate(_metrics(dxs=(0.03, 0.025, 0.02), taus=(0.002, 0.004)), ["dx", "wall_distance"])
    st.attrs["sweep_dims"] = "dx wall_distance tau"
    for name in ("peaks_vs_distance", "force_history", "tau_sensitivity", "dx_convergence"):
        p = getattr(figures, name)(st, tmp_path / f"{name}.png", dpi=50)
        assert p.stat().st_size > 1000
    runs = []
    for k, L in enumerate((0.8, 1.01)):
        ds, _ = synthetic_filtered(wall_distance=L)
        path = tmp_path / f"f{k}.nc"
        S.write_dataset(ds, path)
        runs.append(path)
    p = figures.pressure_maps(runs, tmp_path / "map.png", labels=["L = 0.8 m", "L = 1.01 m"], tau=0.002, dpi=50)
    assert p.stat().st_size > 1000


# ---------------------------------------------------------------------------------------------
# resources and hashes
# ---------------------------------------------------------------------------------------------
def test_resource_estimates_scale():
    coarse = {"dx": 0.012, "wall_distance": 1.01, "t_end": 8.0}
    fine = {"dx": 0.003, "wall_distance": 1.01, "t_end": 8.0}
    assert S.runtime_minutes(fine) > S.runtime_minutes(coarse)
    assert S.runtime_minutes(fine, threads=8) < S.runtime_minutes(fine, threads=1)
    assert S.memory_mb(fine) > S.memory_mb(coarse) >= 1000


def test_source_hash_excludes_postprocessing():
    core = S.source_hash(exclude=S.POSTPROCESSING_MODULES)
    assert core == S.source_hash(exclude=S.POSTPROCESSING_MODULES)
    assert core != S.source_hash()
    assert S.source_hash(["figures.py"]) != S.source_hash(["study.py"])


# ---------------------------------------------------------------------------------------------
# validation against Lobovsky et al. (2014): runs, reuse of study runs, the summary
# ---------------------------------------------------------------------------------------------
def _vconfig(validation=None, case=None, **sweep):
    cfg = {"case": case or {}, "sweep": {"dx": [0.012, 0.0085], "wall_distance": [0.8, 1.01], "tau": [0.002]},
           "validation": validation or {}}
    cfg["sweep"].update(sweep)
    return S.check_config(cfg, S.config_schema())


def test_validation_defaults_and_reuse_of_study_runs():
    cfg = _vconfig()
    assert cfg["validation"]["dx"] == [0.012, 0.006, 0.003] and cfg["validation"]["tau"] == [0.002]
    assert cfg["validation"]["case"] == {}  # never filled with solver defaults
    st = S.Study.from_config(cfg)
    v = S.Validation.from_config(cfg, st)
    assert v.dx_ids == ["0.012", "0.006", "0.003"] and v.figure_tau == 0.002
    # the study's dx~0.012/wall_distance~1.01 run is the Lobovsky case: reused, not simulated again
    assert v.study_runs["0.012"] == "dx~0.012/wall_distance~1.01"
    assert v.run_file("0.012") == "results/runs/dx~0.012/wall_distance~1.01/run.nc"
    assert v.own_ids == ["0.006", "0.003"]
    assert v.run_file("0.003") == "results/validation/runs/dx~0.003/run.nc"
    case = v.cases["0.003"]
    assert (case["column_length"], case["column_height"], case["wall_distance"], case["t_end"]) == (0.6, 0.3, 1.01, 8.0)
    assert v.snapshot_T() == [2.48, 2.8, 4.6, 5.75, 6.5]  # the paper's Figs. 5-9, kept in the run file
    assert v.snapshot_names()[0] == "snapshot_0_T2.48.png" and len(v.snapshot_names()) == 5
    assert v.nested_case("0.003")["geometry"]["dx"] == 0.003


def test_validation_case_layers():
    # the study's base case (numerics) is inherited, the Lobovsky geometry and t_end are forced,
    # validation.case overrides both
    cfg = _vconfig(case={"alpha": 0.05, "t_end": 3.0, "wall_distance": 2.0},
                   validation={"dx": [0.012], "case": {"t_end": 3.5, "snapshot_T": [2.48, 2.8, 4.6]}})
    v = S.Validation.from_config(cfg, S.Study.from_config(cfg))
    case = v.cases["0.012"]
    assert case["alpha"] == 0.05 and case["wall_distance"] == 1.01 and case["t_end"] == 3.5
    assert v.snapshot_T() == [2.48, 2.8]  # T <= t_end only, like the solver
    assert v.own_ids == ["0.012"]  # the study's run has another case (t_end 3, snapshots)


def test_validation_reuse_with_other_swept_key():
    cfg = _vconfig(case={"alpha": 0.05}, alpha=[0.02, 0.05], validation={"dx": [0.0085]})
    v = S.Validation.from_config(cfg, S.Study.from_config(cfg))
    assert v.study_runs["0.0085"] == "dx~0.0085/wall_distance~1.01/alpha~0.05"
    cfg = _vconfig(case={"alpha": 0.03}, alpha=[0.02, 0.05], validation={"dx": [0.0085]})
    assert S.Validation.from_config(cfg, S.Study.from_config(cfg)).own_ids == ["0.0085"]


@pytest.mark.parametrize("validation, needle", [
    ({"tau": [0.002], "figure_tau": 0.004}, "validation.figure_tau"),
    ({"dx": [0.05]}, "validation dx~0.05"),
])
def test_validation_config_errors(validation, needle):
    cfg = _vconfig(validation=validation)
    with pytest.raises(S.StudyConfigError, match=needle.replace(".", r"\.")):
        S.Validation.from_config(cfg, S.Study.from_config(cfg))


def test_validation_schema_errors():
    with pytest.raises(S.StudyConfigError, match=r"validation\.dxx"):
        _vconfig(validation={"dxx": [0.01]})
    with pytest.raises(S.StudyConfigError, match=r"validation\.case\.alpah.*did you mean 'alpha'"):
        _vconfig(validation={"case": {"alpah": 0.1}})
    with pytest.raises(S.StudyConfigError, match=r"validation\.tau\[0\]"):
        _vconfig(validation={"tau": ["1e-3"]})


def _validation_tables():
    from solver import validation

    tables, dxs, attrs = [], [], []
    for dx, amp in ((0.03, 1.0), (0.015, 1.3)):
        for tau in (0.002, 0.004):
            ds, _ = synthetic_filtered(tau=tau, dx=dx, t_end=8.0, dt=2e-3)
            ds["P"] = ds["P"] * amp
            tables.append(validation.validate(ds, tau=tau))
            dxs.append(dx)
            attrs.append({**ds.attrs, "dx_eff": dx})
    return tables, dxs, attrs


def test_validation_summary_and_csv(tmp_path):
    import csv

    tables, dxs, attrs = _validation_tables()
    s = S.validation_summary(tables, dxs, attrs)
    assert list(s["dx"].values) == [0.015, 0.03] and list(s["tau"].values) == [0.002, 0.004]
    assert s["max_P"].dims == ("dx", "tau", "source", "sensor")
    assert s["rms_difference"].dims == ("dx", "tau", "sensor")
    ref = tables[3]  # dx 0.015, tau 0.004
    for name in ("impact_T", "first_peak_P", "max_P", "second_rise_T", "max_P_rel_error", "max_P_in_band"):
        np.testing.assert_array_equal(s[name].sel(dx=0.015, tau=0.004).values, ref[name].values.astype(float))
    np.testing.assert_allclose(s["rms_difference"].sel(dx=0.015, tau=0.004), ref["rms_difference"])
    # the experiment's values repeat; the simulation's scale with the amplitude
    np.testing.assert_array_equal(s["max_P"].sel(source="exp", dx=0.03), s["max_P"].sel(source="exp", dx=0.015))
    np.testing.assert_allclose(s["max_P"].sel(source="sim", dx=0.015), 1.3 * s["max_P"].sel(source="sim", dx=0.03))
    assert float(s["n_fluid"].sel(dx=0.03)) == 200 and s["wall_time_s"].attrs["units"] == "s"
    assert np.isfinite(s["tau_T"].values).all() and s.attrs["Conventions"].startswith("CF")
    for var in s.data_vars.values():
        assert "units" in var.attrs and "long_name" in var.attrs

    path = S.validation_summary_csv(s, tmp_path / "v" / "summary.csv")
    rows = list(csv.DictReader(open(path)))
    assert len(rows) == 2 * 2 * 4  # dx x tau x sensor
    assert rows[0]["dx"] == "0.03" and rows[0]["tau"] == "0.002" and rows[0]["sensor"] == "P1"
    for col in ("impact_T_sim", "impact_T_exp", "first_peak_P_sim", "max_P_sim", "max_P_exp", "second_rise_T_sim",
                "rms_difference", "max_P_rel_error_sim", "max_P_in_band_sim", "max_P_in_band_exp", "table2_median",
                "n_fluid", "wall_time_s"):
        assert col in rows[0], col
    assert {r["max_P_in_band_sim"] for r in rows} <= {"0", "1"}
    row = next(r for r in rows if r["dx"] == "0.015" and r["tau"] == "0.004" and r["sensor"] == "P2")
    assert float(row["max_P_sim"]) == pytest.approx(float(ref["max_P"].sel(source="sim", sensor="P2")), rel=1e-5)
    S.write_dataset(s, tmp_path / "summary.nc")  # netCDF-writable (booleans as 0/1 floats)
    back = xr.open_dataset(tmp_path / "summary.nc", engine="netcdf4")
    assert back["max_P_in_band"].dims == ("dx", "tau", "source", "sensor")
    back.close()


def test_validation_summary_rejects_duplicates_and_mismatch():
    tables, dxs, attrs = _validation_tables()
    with pytest.raises(ValueError, match="two validation tables"):
        S.validation_summary(tables + tables[:1], dxs + dxs[:1])
    with pytest.raises(ValueError, match="same length"):
        S.validation_summary(tables, dxs[:-1])
    with pytest.raises(ValueError, match="no validation tables"):
        S.validation_summary([], [])
