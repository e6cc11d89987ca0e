"""Validation of the wall-pressure sensors against Lobovský et al. (2014), paper §3.2.

The experimental reference (H = 300 mm, sensors P1-P4 at Y = 0.01, 0.05, 0.10, 0.267 on
the downstream wall) ships in ``resources/lobovsky2014`` (see its README for provenance
and caveats). Everything here is non-dimensional, paper eqs. (10)-(12):
T = t sqrt(g/H), Y = y/H, P = p/(rho0 g H).

* loaders: :func:`load_single_run`, :func:`load_experiment`, :func:`load_sensor2_band`,
  :func:`load_peak_table`;
* signal metrics on one series P(T) (NaN = invalid reading, skipped):
  :func:`impact_time`, :func:`first_impact_peak`, :func:`global_max`,
  :func:`plateau_level`, :func:`second_rise_time`, :func:`second_max`,
  :func:`rms_difference`;
* :func:`validate` (simulation vs experiment table as an xarray Dataset),
  :func:`format_table`, :func:`to_csv`, :func:`write_table`.
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np
import xarray as xr

#: Environment variable that overrides the location of the Lobovský data folder.
DATA_ENV = "DAMBREAK_LOBOVSKY_DIR"
SENSORS = ("P1", "P2", "P3", "P4")
#: Sensor heights above the bed [mm] in the experiment (H = 300 mm).
SENSOR_Z_MM = {"P1": 3.0, "P2": 15.0, "P3": 30.0, "P4": 80.0}
EXPERIMENT_H = 0.3  # m
_SINGLE_RUN_FILES = {
    "P1": "H300_single_run_sensor1_z3mm.dat",
    "P2": "H300_single_run_sensor2_z15mm.dat",
    "P3": "H300_single_run_sensor3_z30mm.dat",
    "P4": "H300_single_run_sensor4_z80mm.dat",
}
_BAND_FILE = "H300_sensor2_z15mm_median_p2.5_p97.5.csv"
_PEAK_FILE = "H300_peak_pressure_percentiles.csv"
_REFERENCE = ("L. Lobovsky, E. Botia-Vera, F. Castellana, J. Mas-Soler, A. Souto-Iglesias, Experimental "
              "investigation of dynamic pressure loads during dam break, J. Fluids Struct. 48 (2014) "
              "407-434, doi:10.1016/j.jfluidstructs.2014.03.009")

#: Default metric parameters (non-dimensional T), see the metric docstrings.
IMPACT_THRESHOLD = 0.05
FIRST_PEAK_WINDOW = 1.0
PLATEAU = (4.5, 5.4)
RISE_REL_MARGIN = 0.10
RISE_MIN_MARGIN = 0.02
RMS_WINDOW = (2.0, 7.0)

# Lobovský geometry [m] (README of the data): checked by validate() when the attrs exist.
_GEOMETRY = {"column_length": 0.6, "column_height": 0.3, "wall_distance": 1.01}


# --------------------------------------------------------------------------------------
# data files


def data_dir() -> Path:
    """Folder of the Lobovský data: ``$DAMBREAK_LOBOVSKY_DIR`` or ``<project>/resources/lobovsky2014``.

    Raises FileNotFoundError (naming both) when the folder or its files are missing.
    """
    env = os.environ.get(DATA_ENV)
    path = Path(env) if env else Path(__file__).resolve().parents[1] / "resources" / "lobovsky2014"
    needed = list(_SINGLE_RUN_FILES.values()) + [_BAND_FILE, _PEAK_FILE]
    missing = [name for name in needed if not (path / name).is_file()]
    if missing:
        where = f"${DATA_ENV}={env}" if env else "the project's resources/lobovsky2014"
        raise FileNotFoundError(f"Lobovsky 2014 data not found in {path} ({where}); missing {missing}. "
                                f"Set {DATA_ENV} to the folder holding the files.")
    return path


def _sensor_name(sensor) -> str:
    text = str(sensor).strip().upper()
    name = text if text.startswith("P") else f"P{text}"
    if name not in SENSORS:
        raise ValueError(f"sensor must be one of {SENSORS} (or 1-4), got {sensor!r}")
    return name


def _read_dat(path: Path) -> tuple[np.ndarray, np.ndarray]:
    data = np.loadtxt(path, comments="#", dtype=float)
    if data.ndim != 2 or data.shape[1] != 2:
        raise ValueError(f"{path}: expected two columns T, P")
    return data[:, 0], data[:, 1]


def _t_coord(T: np.ndarray) -> xr.Variable:
    return xr.Variable("T", T, {"units": "1", "long_name": "non-dimensional time T = t sqrt(g/H) (eq. 10), "
                                "origin at the first gate motion"})


def load_single_run(sensor) -> xr.Dataset:
    """One measured run ("peak event 5", 20 kHz) of one sensor: ``P(T)`` [1] (eq. 12).

    ``sensor`` is ``"P1"`` ... ``"P4"`` or 1 ... 4.
    """
    name = _sensor_name(sensor)
    T, P = _read_dat(data_dir() / _SINGLE_RUN_FILES[name])
    ds = xr.Dataset(
        {"P": xr.Variable("T", P, {"units": "1", "long_name": f"measured non-dimensional pressure p/(rho g H) "
                                   f"at {name}, single run (eq. 12)"})},
        coords={"T": _t_coord(T)},
        attrs={"sensor": name, "z_mm": SENSOR_Z_MM[name], "Y": SENSOR_Z_MM[name] / 1000.0 / EXPERIMENT_H,
               "source": _REFERENCE, "file": _SINGLE_RUN_FILES[name]})
    return ds


def load_experiment() -> xr.Dataset:
    """The single measured run for all sensors: ``P(sensor, T)`` [1], coords ``Y``, ``z_mm``.

    The four files share one time base (T = 0 ... 7.148, 25001 samples).
    """
    runs = [load_single_run(s) for s in SENSORS]
    T = runs[0]["T"].values
    for s, r in zip(SENSORS, runs):
        if r.sizes["T"] != T.size or not np.allclose(r["T"].values, T, rtol=0, atol=1e-9):
            raise ValueError(f"the single-run file of {s} has a different time base")
    P = np.stack([r["P"].values for r in runs])
    z = np.array([SENSOR_Z_MM[s] for s in SENSORS])
    return xr.Dataset(
        {"P": xr.Variable(("sensor", "T"), P, {"units": "1", "long_name": "measured non-dimensional pressure "
                                               "p/(rho g H), single run 'peak event 5' (eq. 12)"})},
        coords={"sensor": ("sensor", list(SENSORS), {"long_name": "pressure sensor"}),
                "T": _t_coord(T),
                "Y": ("sensor", z / 1000.0 / EXPERIMENT_H, {"units": "1", "long_name": "sensor height Y = y/H"}),
                "z_mm": ("sensor", z, {"units": "mm", "long_name": "sensor height above the bed"})},
        attrs={"source": _REFERENCE, "description": "Lobovsky et al. (2014) H = 300 mm, one run, raw 20 kHz"})


def load_sensor2_band() -> xr.Dataset:
    """Pointwise-in-time 2.5 %, median and 97.5 % of the 100 runs at sensor P2.

    Variables ``p2_5``, ``median``, ``p97_5`` over ``T`` [1].
    """
    path = data_dir() / _BAND_FILE
    data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=float)
    if data.ndim != 2 or data.shape[1] != 4:
        raise ValueError(f"{path}: expected four columns T, p2.5, median, p97.5")
    desc = "of the measured non-dimensional pressure at P2 over 100 runs (pointwise in time)"
    return xr.Dataset(
        {"p2_5": xr.Variable("T", data[:, 1], {"units": "1", "long_name": f"2.5 % percentile {desc}"}),
         "median": xr.Variable("T", data[:, 2], {"units": "1", "long_name": f"median {desc}"}),
         "p97_5": xr.Variable("T", data[:, 3], {"units": "1", "long_name": f"97.5 % percentile {desc}"})},
        coords={"T": _t_coord(data[:, 0])},
        attrs={"sensor": "P2", "z_mm": 15.0, "Y": 0.05, "source": _REFERENCE, "file": _BAND_FILE})


def load_peak_table() -> xr.Dataset:
    """Table 2 of Lobovský et al.: statistics of the per-run PEAK pressure over 100 runs.

    Variables over ``sensor``: ``median``, ``p2_5``, ``p97_5`` as P [1] (rho g H = 29.34 mbar)
    and the same in mbar (``*_mbar``); coords ``Y``, ``z_mm``.
    """
    path = data_dir() / _PEAK_FILE
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    by_sensor = {_sensor_name(r["sensor"]): r for r in rows}
    if set(by_sensor) != set(SENSORS):
        raise ValueError(f"{path}: expected rows for sensors 1-4, got {sorted(by_sensor)}")

    def col(key):
        return np.array([float(by_sensor[s][key]) for s in SENSORS])

    vars_ = {}
    for stat, label in (("median", "median"), ("p2.5", "2.5 % percentile"), ("p97.5", "97.5 % percentile")):
        name = stat.replace(".", "_")
        vars_[name] = xr.Variable("sensor", col(f"{stat}_pstar"),
                                  {"units": "1", "long_name": f"{label} of the per-run peak P (Table 2)"})
        vars_[f"{name}_mbar"] = xr.Variable("sensor", col(f"{stat}_mbar"),
                                            {"units": "mbar", "long_name": f"{label} of the per-run peak pressure"})
    return xr.Dataset(
        vars_,
        coords={"sensor": ("sensor", list(SENSORS), {"long_name": "pressure sensor"}),
                "Y": ("sensor", col("z_over_H"), {"units": "1", "long_name": "sensor height Y = y/H"}),
                "z_mm": ("sensor", col("z_mm"), {"units": "mm", "long_name": "sensor height above the bed"})},
        attrs={"source": _REFERENCE, "file": _PEAK_FILE,
               "note": "Table 2 as quoted second-hand (wi-re/warpSPH); not checked against the paper"})


# --------------------------------------------------------------------------------------
# metrics on one series P(T)


def _series(T, P, names=("T", "P")) -> tuple[np.ndarray, np.ndarray]:
    T = np.asarray(T, dtype=float)
    P = np.asarray(P, dtype=float)
    if T.ndim != 1:
        raise ValueError(f"{names[0]} must be one-dimensional, got shape {T.shape}")
    if P.shape != T.shape:
        raise ValueError(f"{names[1]} must have the shape of {names[0]} {T.shape}, got {P.shape}")
    if not np.all(np.isfinite(T)):
        raise ValueError(f"{names[0]} must be finite")
    if T.size > 1 and np.any(np.diff(T) < 0):
        raise ValueError(f"{names[0]} must be non-decreasing")
    return T, P


def _window(window, name="window") -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in window)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (T_start, T_end), got {window!r}") from None
    if not lo < hi:
        raise ValueError(f"{name} must satisfy T_start < T_end, got {window!r}")
    return lo, hi


def _argmax_in(T, P, mask) -> tuple[float, float]:
    mask = mask & np.isfinite(P)
    if not mask.any():
        return math.nan, math.nan
    i = int(np.argmax(np.where(mask, P, -np.inf)))
    return float(P[i]), float(T[i])


def impact_time(T, P, threshold: float = IMPACT_THRESHOLD) -> float:
    """T of the first valid sample with P > ``threshold`` [1] (NaN if there is none).

    The sample time itself, not an interpolated crossing (the README's convention).
    """
    T, P = _series(T, P)
    above = np.isfinite(P) & (P > float(threshold))
    return float(T[np.argmax(above)]) if above.any() else math.nan


def first_impact_peak(T, P, threshold: float = IMPACT_THRESHOLD,
                      window: float = FIRST_PEAK_WINDOW) -> tuple[float, float]:
    """(P_peak, T_peak) of the first impact: max of P on [T_impact, T_impact + window].

    T_impact is :func:`impact_time`. The window ΔT = 1.0 covers the first-impact event
    of every sensor: P1-P3 peak within 0.2 of the impact, but the upper sensor P4 rises
    gradually and peaks ~1 after it (single run: T = 3.68), well before the rolling-wave
    rise (T > 5.4); ΔT = 0.5 would cut P4's rise short (0.53 at 3.13 instead of 0.60).
    NaN when there is no impact.
    """
    T, P = _series(T, P)
    window = float(window)
    if not window > 0:
        raise ValueError(f"window must be > 0 (non-dimensional time), got {window}")
    t0 = impact_time(T, P, threshold)
    if math.isnan(t0):
        return math.nan, math.nan
    return _argmax_in(T, P, (T >= t0) & (T <= t0 + window))


def global_max(T, P, window=None) -> tuple[float, float]:
    """(P_max, T_max): the largest valid P, over all samples or T in ``window`` (inclusive)."""
    T, P = _series(T, P)
    mask = np.ones(T.shape, bool)
    if window is not None:
        lo, hi = _window(window)
        mask = (T >= lo) & (T <= hi)
    return _argmax_in(T, P, mask)


def plateau_level(T, P, plateau=PLATEAU) -> float:
    """Median of the valid P on the quasi-steady plateau before the rolling wave, T in ``plateau``."""
    T, P = _series(T, P)
    lo, hi = _window(plateau, "plateau")
    sel = P[(T >= lo) & (T <= hi) & np.isfinite(P)]
    return float(np.median(sel)) if sel.size else math.nan


def second_rise_time(T, P, plateau=PLATEAU, rel_margin: float = RISE_REL_MARGIN,
                     min_margin: float = RISE_MIN_MARGIN, hold: float = 0.0) -> float:
    """Start of the second (rolling-wave) rise: first T after the plateau where P leaves it.

    With P_pl = :func:`plateau_level` (median over T in ``plateau`` = [4.5, 5.4], after
    the first-impact event has decayed and before the rolling wave), the rise starts at
    the first valid sample with T > plateau[1] and
    P > P_pl + max(rel_margin |P_pl|, min_margin)
    that stays above this threshold for ``hold`` (every valid sample in [T, T + hold];
    default 0: the sample alone). The median makes the level robust to noise spikes;
    the relative 10 % margin (0.05-0.07 on the measured P1-P4) lies above the noise on
    the plateau (std 0.01-0.03) and reproduces the README's 5.68/5.67/5.67/5.84 within
    0.005; ``min_margin`` keeps a dry or nearly unloaded sensor from triggering on noise.

    Caveat: the measured rise is gradual (slope ~0.5 per unit T) with wiggles of ~0.02,
    so any threshold crossing is uncertain by about ±0.07 in T (keeping every 3rd sample
    of the raw P2 record moves it from 5.674 to 5.731), comparable with the run-to-run
    scatter ΔT ~ 0.07 of the experiment. NaN if there is no rise or no plateau.
    """
    T, P = _series(T, P)
    level = plateau_level(T, P, plateau)
    if math.isnan(level):
        return math.nan
    hold = float(hold)
    if not hold >= 0:
        raise ValueError(f"hold must be >= 0 (non-dimensional time), got {hold}")
    threshold = level + max(float(rel_margin) * abs(level), float(min_margin))
    after = T > _window(plateau, "plateau")[1]
    above = after & np.isfinite(P) & (P > threshold)
    if hold > 0:
        below = np.concatenate([[0], np.cumsum(after & np.isfinite(P) & ~above)])
        end = np.searchsorted(T, T + hold, side="right")
        above &= (below[end] - below[np.arange(T.size)]) == 0
    return float(T[np.argmax(above)]) if above.any() else math.nan


def second_max(T, P, plateau=PLATEAU, t_end=None) -> tuple[float, float]:
    """(P, T) of the rolling-wave maximum: the largest valid P for T > plateau[1] (up to ``t_end``)."""
    T, P = _series(T, P)
    lo = _window(plateau, "plateau")[1]
    mask = T > lo
    if t_end is not None:
        mask &= T <= float(t_end)
    return _argmax_in(T, P, mask)


def _interp_valid(x: np.ndarray, T: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Linear interpolation of P(T) at x; NaN outside T or where a bracketing sample is NaN."""
    out = np.full(x.shape, np.nan)
    if T.size == 0:
        return out
    if T.size == 1:
        out[x == T[0]] = P[0]
        return out
    j = np.clip(np.searchsorted(T, x, side="right") - 1, 0, T.size - 2)
    inside = (x >= T[0]) & (x <= T[-1])
    ok = inside & np.isfinite(P[j]) & np.isfinite(P[j + 1])
    dT = T[j + 1] - T[j]
    frac = np.divide(x - T[j], dT, out=np.zeros_like(x), where=dT > 0)
    val = P[j] + frac * (P[j + 1] - P[j])
    out[ok] = val[ok]
    return out


def rms_difference(T_sim, P_sim, T_exp, P_exp, window=RMS_WINDOW, dT=None) -> float:
    """Root-mean-square of P_sim - P_exp over T in ``window`` (default [2, 7]).

    Both series are linearly interpolated onto a common uniform grid of spacing ``dT``
    (default: the finer of the two median sample spacings) spanning the window; grid
    points outside either record or next to an invalid (NaN) sample are skipped.
    NaN when no grid point is valid in both.
    """
    T_sim, P_sim = _series(T_sim, P_sim, ("T_sim", "P_sim"))
    T_exp, P_exp = _series(T_exp, P_exp, ("T_exp", "P_exp"))
    lo, hi = _window(window)
    if dT is None:
        spacings = [np.median(np.diff(T)) for T in (T_sim, T_exp) if T.size > 1]
        spacings = [s for s in spacings if s > 0]
        if not spacings:
            return math.nan
        dT = min(spacings)
    dT = float(dT)
    if not dT > 0:
        raise ValueError(f"dT must be > 0, got {dT}")
    n = int(math.floor((hi - lo) / dT + 1e-9)) + 1
    grid = lo + dT * np.arange(n)
    diff = _interp_valid(grid, T_sim, P_sim) - _interp_valid(grid, T_exp, P_exp)
    diff = diff[np.isfinite(diff)]
    return float(np.sqrt(np.mean(diff ** 2))) if diff.size else math.nan


# --------------------------------------------------------------------------------------
# simulation vs experiment


def _select_tau(ds: xr.Dataset, tau) -> tuple[xr.Dataset, float]:
    if "tau" not in ds.dims:
        if tau is not None:
            raise ValueError("tau was given but the dataset has no 'tau' dimension (not a filtered file)")
        return ds, math.nan
    taus = np.asarray(ds["tau"].values, dtype=float)
    if tau is None:
        i = 0
    else:
        try:
            tau = float(tau)
        except (TypeError, ValueError):
            raise ValueError(f"tau must be a number of seconds, got {tau!r}") from None
        hits = np.flatnonzero(np.isclose(taus, tau, rtol=1e-6, atol=0.0))
        if hits.size == 0:
            raise ValueError(f"tau = {tau:g} s is not in the filtered file; available: "
                             + ", ".join(f"{v:g}" for v in taus))
        i = int(hits[0])
    return ds.isel(tau=i), float(taus[i])


def _sim_T(ds: xr.Dataset) -> np.ndarray:
    if "T" in ds.coords or "T" in ds.variables:
        return np.asarray(ds["T"].values, dtype=float)
    try:
        scale = math.sqrt(float(ds.attrs["g"]) / float(ds.attrs["column_height"]))
    except KeyError as err:
        raise ValueError(f"filtered_ds has no 'T' coordinate and no attr {err.args[0]!r}") from None
    return np.asarray(ds["time"].values, dtype=float) * scale


def _tau_T(ds: xr.Dataset, tau: float) -> float:
    """tau_T = tau sqrt(g/H) [1] (eq. 10): the file's coordinate, else from the attrs; NaN if unknown."""
    if math.isnan(tau):
        return math.nan
    if "tau_T" in ds.variables and ds["tau_T"].size == 1:
        return float(ds["tau_T"].values)
    try:
        return tau * math.sqrt(float(ds.attrs["g"]) / float(ds.attrs["column_height"]))
    except (KeyError, TypeError, ValueError):
        return math.nan


def _metrics(T, P, *, threshold, first_window, plateau, t_end) -> dict[str, float]:
    keep = T <= t_end
    T, P = T[keep], P[keep]
    fp, ft = first_impact_peak(T, P, threshold, first_window)
    mp, mt = global_max(T, P)
    sp, st = second_max(T, P, plateau)
    return {"impact_T": impact_time(T, P, threshold), "first_peak_P": fp, "first_peak_T": ft,
            "max_P": mp, "max_T": mt, "plateau_P": plateau_level(T, P, plateau),
            "second_rise_T": second_rise_time(T, P, plateau), "second_max_P": sp, "second_max_T": st}


_METRIC_ATTRS = {
    "impact_T": ("1", "first T with P > threshold (impact time)"),
    "first_peak_P": ("1", "first-impact peak P: max on [impact_T, impact_T + first_peak_window]"),
    "first_peak_T": ("1", "T of the first-impact peak"),
    "max_P": ("1", "largest P on the common record (the per-run peak of Table 2)"),
    "max_T": ("1", "T of the largest P"),
    "plateau_P": ("1", "median P on the plateau before the rolling wave"),
    "second_rise_T": ("1", "start of the rolling-wave rise (P leaves the plateau by the margin)"),
    "second_max_P": ("1", "largest P after the plateau (rolling wave)"),
    "second_max_T": ("1", "T of the rolling-wave maximum"),
}


def validate(filtered_ds: xr.Dataset, tau=None, *, experiment: xr.Dataset | None = None,
             peak_table: xr.Dataset | None = None, threshold: float = IMPACT_THRESHOLD,
             first_window: float = FIRST_PEAK_WINDOW, plateau=PLATEAU,
             rms_window=RMS_WINDOW) -> xr.Dataset:
    """Compare the filtered sensor pressure P1-P4 with Lobovský et al. (2014) (paper §3.2, Fig. 2).

    Parameters
    ----------
    filtered_ds : xarray.Dataset
        A filtered file (contracts.md) with ``P(tau, sensor, time)`` and coordinate ``T``;
        a run file (no ``tau``) is accepted too and compared unfiltered.
    tau : float, optional
        Filter period tau [s] to use (must be one of ``filtered_ds.tau``, relative
        tolerance 1e-6); default the first.
    experiment, peak_table : xarray.Dataset, optional
        Override :func:`load_experiment` / :func:`load_peak_table` (tests).
    threshold, first_window, plateau, rms_window
        Metric parameters, see :func:`impact_time`, :func:`first_impact_peak`,
        :func:`second_rise_time`, :func:`rms_difference` (non-dimensional T and P).

    Returns
    -------
    xarray.Dataset
        Over ``source`` = (sim, exp) and ``sensor`` = P1..P4: ``impact_T``,
        ``first_peak_P``/``_T``, ``max_P``/``_T``, ``plateau_P``, ``second_rise_T``,
        ``second_max_P``/``_T``, ``max_P_rel_error`` (max_P / Table-2 median - 1) and
        ``max_P_in_band`` (Table-2 2.5 %-97.5 % band); over ``sensor``: ``rms_difference``
        (T in ``rms_window``), ``impact_T_difference`` (sim - exp), ``first_peak_rel_error``
        (sim / exp - 1), ``table2_median``/``_p2_5``/``_p97_5``. Attrs: ``tau``, ``tau_T``,
        the metric parameters and ``warnings`` ('; '-joined, '' if none).

    Notes
    -----
    Both series are cut to the common record T <= min(T_sim_end, T_exp_end) (the
    experiment ends at T = 7.148, the simulation usually at 8) before any metric, so
    peaks are taken over the same interval. The experiment is the raw single run
    ('peak event 5') and is not filtered.
    """
    if not isinstance(filtered_ds, xr.Dataset):
        raise ValueError(f"filtered_ds must be an xarray.Dataset, got {type(filtered_ds).__name__}")
    if "P" not in filtered_ds.data_vars or "sensor" not in filtered_ds.coords:
        raise ValueError("filtered_ds needs a variable 'P' and a coordinate 'sensor' (contracts.md)")
    ds, tau_used = _select_tau(filtered_ds, tau)
    sim_sensors = [str(s) for s in ds["sensor"].values]
    missing = [s for s in SENSORS if s not in sim_sensors]
    if missing:
        raise ValueError(f"filtered_ds lacks the sensor(s) {missing}; has {sim_sensors}")
    exp = load_experiment() if experiment is None else experiment
    table = load_peak_table() if peak_table is None else peak_table
    plateau = _window(plateau, "plateau")
    rms_window = _window(rms_window, "rms_window")

    T_sim = _sim_T(ds)
    T_exp = np.asarray(exp["T"].values, dtype=float)
    t_end = min(float(T_sim.max()), float(T_exp.max()))
    warnings = []
    if "Y" in ds.coords:
        for s in SENSORS:
            y_sim = float(ds["Y"].sel(sensor=s))
            y_exp = float(exp["Y"].sel(sensor=s)) if "Y" in exp.coords else SENSOR_Z_MM[s] / 300.0
            if abs(y_sim - y_exp) > 0.005:
                warnings.append(f"{s} is at Y = {y_sim:.4g} in the simulation but {y_exp:.4g} in the experiment")
    for key, ref in _GEOMETRY.items():
        if key in ds.attrs and abs(float(ds.attrs[key]) - ref) > 0.01 * ref:
            warnings.append(f"{key} = {float(ds.attrs[key]):g} m differs from the experiment's {ref:g} m")
    if t_end < plateau[1]:
        warnings.append(f"the common record ends at T = {t_end:.3g}, before the rolling wave")

    params = dict(threshold=threshold, first_window=first_window, plateau=plateau, t_end=t_end)
    names = list(_METRIC_ATTRS)
    values = {n: np.full((2, len(SENSORS)), np.nan) for n in names}
    rms = np.full(len(SENSORS), np.nan)
    for j, s in enumerate(SENSORS):
        P_sim = np.asarray(ds["P"].sel(sensor=s).transpose(..., "time").values, dtype=float)
        P_exp = np.asarray(exp["P"].sel(sensor=s).values, dtype=float)
        for i, (T, P) in enumerate(((T_sim, P_sim), (T_exp, P_exp))):
            for n, v in _metrics(T, P, **params).items():
                values[n][i, j] = v
        rms[j] = rms_difference(T_sim, P_sim, T_exp, P_exp, rms_window)

    med = np.array([float(table["median"].sel(sensor=s)) for s in SENSORS])
    lo = np.array([float(table["p2_5"].sel(sensor=s)) for s in SENSORS])
    hi = np.array([float(table["p97_5"].sel(sensor=s)) for s in SENSORS])
    max_p = values["max_P"]
    src = ("source", "sensor")
    out = xr.Dataset(
        {n: xr.Variable(src, values[n], {"units": u, "long_name": ln}) for n, (u, ln) in _METRIC_ATTRS.items()},
        coords={"source": ("source", ["sim", "exp"], {"long_name": "simulation (filtered) or experiment "
                                                      "(Lobovsky et al. 2014 single run)"}),
                "sensor": ("sensor", list(SENSORS), {"long_name": "pressure sensor"})})
    if "Y" in ds.coords:
        out.coords["Y"] = ("sensor", [float(ds["Y"].sel(sensor=s)) for s in SENSORS],
                           {"units": "1", "long_name": "sensor height Y = y/H in the simulation"})
    out["rms_difference"] = xr.Variable("sensor", rms, {
        "units": "1", "long_name": f"RMS of P_sim - P_exp over T in [{rms_window[0]:g}, {rms_window[1]:g}]"})
    out["impact_T_difference"] = xr.Variable("sensor", values["impact_T"][0] - values["impact_T"][1], {
        "units": "1", "long_name": "impact time difference sim - exp"})
    out["first_peak_rel_error"] = xr.Variable("sensor", values["first_peak_P"][0] / values["first_peak_P"][1] - 1, {
        "units": "1", "long_name": "relative first-impact peak error sim/exp - 1 (against the single run)"})
    out["table2_median"] = xr.Variable("sensor", med, {"units": "1", "long_name": "median per-run peak P (Table 2)"})
    out["table2_p2_5"] = xr.Variable("sensor", lo, {"units": "1", "long_name": "2.5 % per-run peak P (Table 2)"})
    out["table2_p97_5"] = xr.Variable("sensor", hi, {"units": "1", "long_name": "97.5 % per-run peak P (Table 2)"})
    out["max_P_rel_error"] = xr.Variable(src, max_p / med - 1.0, {
        "units": "1", "long_name": "relative peak error max_P / Table-2 median - 1"})
    out["max_P_in_band"] = xr.Variable(src, (max_p >= lo) & (max_p <= hi), {
        "units": "1", "long_name": "max_P within the Table-2 2.5 %-97.5 % band of per-run peaks"})
    out.attrs.update({
        "title": "dam-break wall-pressure validation against Lobovsky et al. (2014)",
        "experiment": _REFERENCE,
        "tau": tau_used, "tau_T": _tau_T(ds, tau_used),
        "impact_threshold": float(threshold), "first_peak_window": float(first_window),
        "plateau": np.array(plateau), "rise_rel_margin": RISE_REL_MARGIN, "rise_min_margin": RISE_MIN_MARGIN,
        "rms_window": np.array(rms_window), "T_end_common": t_end,
        "warnings": "; ".join(warnings),
    })
    return out


def _fmt(v, spec=".3f") -> str:
    return "nan" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def format_table(ds: xr.Dataset) -> str:
    """Readable text table of a :func:`validate` result: one column per sensor, sim/exp rows."""
    if not isinstance(ds, xr.Dataset) or "max_P" not in ds or "source" not in ds.dims:
        raise ValueError("ds must be the Dataset returned by validate()")
    sensors = [str(s) for s in ds["sensor"].values]
    tau, tau_t = float(ds.attrs.get("tau", math.nan)), float(ds.attrs.get("tau_T", math.nan))
    lines = [f"Validation against Lobovsky et al. (2014), single run 'peak event 5' "
             f"(Table 2: 100 runs); tau = {_fmt(tau, '.4g')} s, tau_T = {_fmt(tau_t, '.4g')}; "
             f"common record T <= {_fmt(float(ds.attrs.get('T_end_common', math.nan)))}"]
    width = 15
    header = f"{'quantity':<30}" + "".join(f"{s:>{width}}" for s in sensors)
    lines += [header, "-" * len(header)]

    def row(label, cells):
        lines.append(f"{label:<30}" + "".join(f"{c:>{width}}" for c in cells))

    def get(name, src, s):
        return float(ds[name].sel(source=src, sensor=s)) if src else float(ds[name].sel(sensor=s))

    def value(name, spec=".3f"):
        for src in ("sim", "exp"):
            row(f"{name} ({src})", [_fmt(get(name, src, s), spec) for s in sensors])

    def peak(pname, tname):
        for src in ("sim", "exp"):
            row(f"{pname} @ T ({src})",
                [f"{_fmt(get(pname, src, s), '.2f')} @ {_fmt(get(tname, src, s), '.3f')}" for s in sensors])

    value("impact_T")
    peak("first_peak_P", "first_peak_T")
    peak("max_P", "max_T")
    value("plateau_P")
    value("second_rise_T")
    peak("second_max_P", "second_max_T")
    row("rms_difference", [_fmt(get("rms_difference", None, s)) for s in sensors])
    row("impact_T_difference", [_fmt(get("impact_T_difference", None, s), "+.3f") for s in sensors])
    row("first_peak_rel_error", [f"{_fmt(100 * get('first_peak_rel_error', None, s), '+.1f')} %" for s in sensors])
    row("Table 2 peak median", [_fmt(get("table2_median", None, s), ".2f") for s in sensors])
    row("Table 2 peak 2.5-97.5 %", [f"{_fmt(get('table2_p2_5', None, s), '.2f')}-"
                                   f"{_fmt(get('table2_p97_5', None, s), '.2f')}" for s in sensors])
    for src in ("sim", "exp"):
        row(f"max_P vs Table 2 median ({src})",
            [f"{_fmt(100 * get('max_P_rel_error', src, s), '+.1f')} %" for s in sensors])
    for src in ("sim", "exp"):
        row(f"max_P in Table 2 band ({src})",
            ["yes" if bool(ds["max_P_in_band"].sel(source=src, sensor=s)) else "no" for s in sensors])
    warnings = str(ds.attrs.get("warnings", ""))
    if warnings:
        lines += ["", "warnings:"] + [f"  - {w}" for w in warnings.split("; ")]
    return "\n".join(lines)


def to_csv(ds: xr.Dataset, path) -> Path:
    """Write a :func:`validate` result as CSV: one row per sensor.

    Columns: ``sensor``, ``Y`` (if present), each (source, sensor) variable as
    ``<name>_sim`` and ``<name>_exp``, then each per-sensor variable; floats with 6
    significant digits, booleans as 0/1. Returns the path.
    """
    if not isinstance(ds, xr.Dataset) or "sensor" not in ds.dims:
        raise ValueError("ds must be the Dataset returned by validate()")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    columns: list[tuple[str, np.ndarray]] = []
    if "Y" in ds.coords:
        columns.append(("Y", ds["Y"].values))
    for name, var in ds.data_vars.items():
        if var.dims == ("source", "sensor"):
            for src in ds["source"].values:
                columns.append((f"{name}_{src}", var.sel(source=src).values))
        elif var.dims == ("sensor",):
            columns.append((name, var.values))

    def cell(v):
        if isinstance(v, (bool, np.bool_)):
            return str(int(v))
        v = float(v)
        return "nan" if math.isnan(v) else f"{v:.6g}"

    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["sensor"] + [c for c, _ in columns])
        for j, s in enumerate(ds["sensor"].values):
            writer.writerow([str(s)] + [cell(vals[j]) for _, vals in columns])
    return path


def write_table(ds: xr.Dataset, path) -> Path:
    """Write a :func:`validate` result by suffix: ``.csv`` (:func:`to_csv`) or ``.nc``
    (netCDF4 via :func:`solver.io.write_dataset`, atomic). Other suffixes raise ValueError."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return to_csv(ds, path)
    if suffix == ".nc":
        from .io import write_dataset
        return write_dataset(ds, path)
    raise ValueError(f"path must end in .csv or .nc, got {str(path)!r}")
