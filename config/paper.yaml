# The paper's resolution (dx = 3 mm, 20 000 fluid particles) over 9 wall distances, with two
# coarser resolutions for the grid-convergence figure (observed order, GCI).
# A cluster-size study: `snakemake --profile profiles/slurm --configfile config/paper.yaml`
# (or --cores N on a workstation; see config/README.md for timings).
case:
  perturbation: 0.05                                              # 1, +-5 % of dx initial jitter

sweep:
  dx: [0.006, 0.0042, 0.003]                                      # m
  wall_distance: [0.075, 0.15, 0.225, 0.3, 0.45, 0.6, 0.8, 1.01, 1.3, 1.6, 2.1] # m, L/H = 0.25 ... 7
  tau: [0.001, 0.002, 0.004]                                      # s

ensemble:
  members: 5
  dx: null                                                        # every dx: convergence on medians

t_end_rule:
  enabled: true
  reference_distance: 1.01
  front_speed: 1.4142

figures:
  tau: 0.002

# `snakemake --cores N validation --configfile config/paper.yaml`: the study's runs at 1.01 m
# have the Lobovsky case, so the validation reuses them (no extra simulation).
validation:
  dx: [0.006, 0.0042, 0.003]   # m
  tau: [0.002]                 # s
