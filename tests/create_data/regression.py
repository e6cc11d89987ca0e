"""Write tests/data/regression.npz: the stored regression reference of the solver.

The 12 mm default case (``python -m solver run --set dx=0.012``: the Lobovsky tank, T = 0 -> 8,
about a minute on one thread): the sample times T, the sensor pressures P (sensor, time), the
sensor-array force Phi and the pair force Phi_pair, the number of steps, and every scalar metric
of :func:`solver.post.metrics.run_metrics` at tau = 4 ms. ``tests/test_regression.py`` checks
today's solver against it.

Regenerate it -- one command, only when the numerics change on purpose (and say so in the commit
and CHANGELOG.md) -- with::

    python tests/create_data/regression.py
"""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

#: Numba's code-generation target of the reference and of every test (set before Numba loads;
#: tests/conftest.py imports this module first). The trajectory of this flow depends on the
#: instructions generated, not only on the source: the 12 mm case took 12 658 steps compiled for
#: a Zen 5 host (znver5, AVX-512), 12 674 for znver3 and 12 673 in the reference made on a Zen 3
#: host (2026-12-24), so a reference holds only for the target it was made with. Haswell (AVX2,
#: FMA) runs on every x86-64 CPU this project has met; other architectures keep their host
#: target (and cannot reproduce this reference). A variable already set wins.
NUMBA_TARGET = {"NUMBA_CPU_NAME": "haswell", "NUMBA_CPU_FEATURES": ""}
if platform.machine().lower() in ("x86_64", "amd64"):
    for _name, _value in NUMBA_TARGET.items():
        os.environ.setdefault(_name, _value)

import numpy as np  # noqa: E402

from solver.config import Case  # noqa: E402
from solver.io import git_commit  # noqa: E402
from solver.post.filters import filter_run  # noqa: E402
from solver.post.metrics import run_metrics  # noqa: E402
from solver.sph.simulate import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "tests" / "data" / "regression.npz"
#: the case: the solver defaults at dx = 12 mm
CASE = {"geometry": {"dx": 0.012}}
#: the filter period of the stored metrics [s]
TAU = 0.004
#: the series stored and compared
SERIES = ("P", "Phi", "Phi_pair")
#: metrics that measure the machine, not the numerics
TIMING = ("wall_time_s", "particle_steps_per_s")


def run_case():
    """The reference case's run dataset (simulated now)."""
    return simulate(Case.from_dict(CASE), progress=False)


def scalar_metrics(run) -> dict[str, float]:
    """Every scalar metric of the run at :data:`TAU`, except the timings."""
    m = run_metrics(filter_run(run, [TAU]), tau=TAU, raw=run)
    return {v: float(m[v]) for v in m.data_vars if m[v].ndim == 0 and v not in TIMING}


def reference_arrays(run) -> dict[str, np.ndarray]:
    """What the reference file holds, from a run dataset."""
    metrics = scalar_metrics(run)
    out = {
        "T": run["T"].values,
        "n_steps": np.int64(run.attrs["n_steps"]),
        "metric_names": np.array(list(metrics)),
        "metric_values": np.array(list(metrics.values())),
    }
    out.update({name: run[name].values for name in SERIES})
    return out


def main() -> int:
    arrays = reference_arrays(run_case())
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(REFERENCE, commit=np.array(git_commit(ROOT)), **arrays)
    print(
        f"wrote {REFERENCE} ({REFERENCE.stat().st_size / 1024:.0f} KiB, {int(arrays['n_steps'])} steps, "
        f"{len(arrays['metric_names'])} metrics)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
