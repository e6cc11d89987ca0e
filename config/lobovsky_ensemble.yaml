# An ensemble of the Lobovsky et al. (2014) case against the experiment's run-to-run scatter:
#   snakemake --cores 2 ensemble_validation --configfile config/lobovsky_ensemble.yaml
# 10 members (initial positions jittered by +-5 % of dx, seed = member) at dx = 6 mm, wall at
# 1.01 m, T_end = 8; results/validation/ensemble_dx~0.006.{nc,md}.
case:
  perturbation: 0.05

sweep:
  dx: [0.006]
  wall_distance: [1.01]
  tau: [0.002, 0.004]

ensemble:
  members: 10
  dx: null               # every dx of the sweep

figures:
  tau: 0.002
