# docs/measurements.md, "Half the runs": the ladder's N_t = 250 search (same range, replicas and base seed, so
# the same cases: nothing new runs after ladder.yaml) stopped at 12 runs per group, half the fixed grid's 24
# (halfruns-grid.yaml).
name: halfruns-search
description: Adaptive search, head-on, no spin, N_t 250, fast, 4 replicas (pile mode), 12 runs per group
defaults:
  preset: fast
  N_t: 250
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: inf
    search: {target: 0.5, v_imp_mps: [5, 13], rel_tol: 0.03, max_runs: 12}
