"""The simulation layer: everything a run's result depends on (its source hash, with
``solver/config.py``, re-runs the study's simulations).

One module per concern, jitted kernels fill preallocated arrays (``_numba`` holds the one option
set): ``kernel`` (eq. 1), ``eos`` (eq. 4), ``neighbours`` (cell lists, Verlet lists),
``equations`` (eqs. 2, 3, 5), ``boundary`` (dummy wall particles), ``integrator`` (Verlet, eq. 6),
``sensors`` (eqs. 7, 9), ``gauges`` (water level, momentum flux), ``geometry`` (initial
particles), ``simulate`` (the time loop) and ``runfile`` (the run file's variables). No matplotlib,
no jsonschema, no file I/O.
"""
