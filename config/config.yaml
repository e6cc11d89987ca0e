# dambreak-sph parameter study: the default (coarse) study, `snakemake --cores 2`.
# Every key is described (type, range, unit, default) in workflow/schemas/config.schema.yaml;
# see config/README.md. Floats in exponent form need a decimal point: 1.0e-3, not 1e-3.

# Base case: any solver case key by its leaf name (`python -m solver config` lists them).
# Keys not given take the solver defaults (Lobovsky et al. 2014 tank, H = 0.3 m).
case:
  perturbation: 0.05     # 1, initial positions jittered by +-5 % of dx: each run is one draw

# Cartesian product: one simulation per (dx, wall_distance[, other case keys]),
# one filtering per (simulation, tau); a close wall runs only at the dx that resolve it (below).
sweep:
  dx: [0.02, 0.014, 0.01]                    # m   three spacings (ratio ~1.4): grid convergence (GCI)
  wall_distance: [0.075, 0.15, 0.3, 0.6, 1.01, 2.1]  # m   L/H = 0.25 ... 7, dense at the close walls
  tau: [0.002, 0.004, 0.008]                 # s   filter period of eq. (8) (coarse dx needs the longer ones)

# An ensemble per case: members 0 ... N-1 differ only in their initial jitter (seed k). At every dx:
# convergence is judged on ensemble medians (>= 3 members at each of the three dx).
ensemble:
  members: 3
  dx: null               # null: every dx of sweep.dx (follows a sweep of your own); 'finest'; or a list [m]

# results/answer.{nc,md} and figures/answer.png
answer:
  tau: null              # s, null: figures.tau
  refine:                # adaptive second stage (docs/study.md): brackets the distance of the largest load
    rounds: 1            # 0: off; each round adds <= 2 distances, each at every dx (that resolves it) and
                         # member: here <= 18 simulations + 36 filter/metrics jobs after its checkpoint
                         # (187 jobs in the dry run + up to 54; the plan printed at parse time says so)
    width: 0.05          # m, stop once the bracket [L_(k-1), L_(k+1)] is no wider than this
    metric: Phi_pair_max # the force peak whose extreme is refined (the pair force: the headline)
    min_distance: null   # m, no refined distance below; null: kernel support 3 h of the finest dx (40 mm)

# A wall at L > 0 runs at a dx only when L >= support h (h = h_factor dx): here L = 0.075 m does not
# run at dx = 20 mm (3 h = 80 mm); L = 0 (the column at rest against the wall) runs at every dx.
close_wall_rule:
  enabled: true
  support: 3.0               # 1, in units of h (the kernel's support 3 h)

# t_end(L) = case.t_end + (L - reference_distance)/H / front_speed   (non-dimensional T)
t_end_rule:
  enabled: true
  reference_distance: 1.01   # m
  front_speed: 1.4142        # 1, u/sqrt(gH)

metrics:
  impact_sensor: P1
  impact_threshold: 0.1          # 1, P = p/(rho0 g H)
  first_peak_drop: 0.1           # 1
  first_peak_min_fraction: 0.2   # 1
  dT: 0.005                      # 1, common T grid of Phi(T), P(T) in study.nc

figures:
  tau: null                # s, null: median of sweep.tau
  dpi: 120
  pressure_map_vmax: null  # 1, null: largest value shown

# Validation against Lobovsky et al. (2014): `snakemake --cores 2 validation` (not part of the
# default target; dx = 3 mm to T = 8 is its longest run, docs/speed.md). The Lobovsky case (column
# 0.6 x 0.3 m, wall at 1.01 m, t_end 8, snapshots at T = 2.48 ... 6.5) per dx; a study run with the
# same case (here dx~0.01/wall_distance~1.01/member~0) is reused.
validation:
  dx: [0.01, 0.006, 0.003]    # m, 0.003: the paper's resolution
  tau: [0.002]                # s, every run filtered at each (one file)
  figure_tau: null            # s, tau of Figs. 2 and 4; null: the first of tau
  case: {}                    # case keys overriding `case` and the Lobovsky case

numba_cache_dir: null   # null: $NUMBA_CACHE_DIR if set, else .numba_cache
