"""The post-processing layer (numpy/xarray only, no matplotlib): from run files to answers.

``filters`` (eq. 8), ``signals`` (the one definition of each event and helper), ``metrics``
(per-run metrics), ``convergence`` (GCI), ``aggregate`` (``results/study.nc``), ``lobovsky`` (the
experiment's data), ``validation`` (simulation vs experiment), ``summary`` (validation over dx),
``gauges`` (per-gauge metrics), ``ritter`` (Ritter's dam break), ``level_validation`` (water levels
vs experiment).
Its source hash re-runs the study's filter, metrics and aggregate jobs.
"""
