# The design study: the runs the answer's rules need before it can vouch for a number
# (docs/study.md, "The design study"):
#   snakemake --cores 2 --configfile config/design.yaml                       # this 2-core VM
#   snakemake --profile profiles/slurm --configfile config/design.yaml         # a SLURM cluster, unchanged
#
# * 4 dx in a geometric sequence (ratio ~1.42) down to 7 mm: a least-squares fit of the medians over dx;
# * 8 members at every dx: the median's interval [x(2), x(7)] has about 93 % coverage;
# * close walls down to L/H = 0.1 (L = 0.03 m), each at the dx that resolve the gap (close_wall_rule:
#   L >= 3 h_factor dx, so 0.03 m runs at 7 mm only, 0.045 m at 7 and 10 mm, 0.06 and 0.075 m without
#   20 mm); the L = 0 limit (the column at rest against the wall, Phi = 1) as a run at every dx;
# * the c0 pair: c0_factor 14.142 and 28.284 (c0 = 20 and 40 sqrt(gH); c0_factor is in units of
#   sqrt(2 g H)), the second at the finest dx only, at the closest wall, the default study's extreme
#   (0.075 m) and the Lobovsky tank's 1.01 m, every member;
# * tau from 2 to 50 ms: past the column's acoustic period 4H/c0 = 35 ms at c0 = 20 sqrt(gH)
#   (17.5 ms at 40 sqrt(gH)).
#
# `snakemake -n --configfile config/design.yaml`: 1138 jobs, 384 simulations (328 wall runs, 24 at
# c0 = 40 sqrt(gH), 32 free-flow runs) and 704 filter/metrics jobs (one of each per wall run, every
# tau in it); the refinement round may add up to 64 simulations and 128 filter/metrics jobs after
# its checkpoint. Do not read this header for the counts of an edited copy: the plan Snakemake
# prints at parse time gives them.
# Cost (the cost model of solver/study/jobs.py, one thread per job, at its rate of the float32 pair
# loop, docs/speed.md): 1.3 core-hours of time loops (7 mm 0.91, the c0 pair 0.30 of it) + 1.5
# core-hours of job overhead (the filter eq. 8 at 5 tau up to 50 ms: 0.95) = 2.8 core-hours, an
# ideal 84 min on 2 cores; the measured wall time is in docs/study.md ("The design study").
case:
  perturbation: 0.05     # 1, initial positions jittered by +-5 % of dx: each run is one draw

sweep:
  dx: [0.02, 0.014, 0.01, 0.007]                          # m, ratio ~1.42, down to 7 mm
  wall_distance: [0.0, 0.03, 0.045, 0.06, 0.075, 0.1125, 0.15, 0.225, 0.3, 0.6, 1.01, 2.1]  # m, L/H = 0 ... 7
  tau: [0.002, 0.004, 0.008, 0.02, 0.05]                 # s, 20 ms: between the two c0's acoustic periods
  c0_factor: [14.142, 28.284]                             # 1, c0 = 20 and 40 sqrt(gH); the first is the base

# the second c0 only here: the finest dx, at the closest wall, the default study's extreme and 1.01 m
sweep_subsets:
  c0_factor:
    values: [28.284]
    dx: finest
    wall_distance: [0.03, 0.075, 1.01]

ensemble:
  members: 8
  dx: null               # every dx: the medians' sampling error at each dx weights the grid fit

answer:
  tau: 0.004
  refine:
    rounds: 1            # may add <= 2 distances, each at every dx that resolves it and every member

figures:
  tau: 0.004

validation:
  dx: [0.01, 0.007]      # m, the validation at the two finest dx of the study
  tau: [0.002, 0.004]    # s
