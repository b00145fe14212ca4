# docs/measurements.md, "Two adaptive searches": the head-on no-spin threshold searched at N_t = 400 with
# 4 replicas (own pile each, randomly turned) from base seed 1. Run once per seed; the two Q*_RD intervals must
# overlap and be <= 5% half-width.
name: search-headon-seed1
description: Adaptive Q* search, head-on no spin, N_t 400, fast, 4 replicas, base seed 1
defaults:
  preset: fast
  N_t: 400
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: inf
    search: {target: 0.5, v_imp_mps: [4, 14], rel_tol: 0.03, max_runs: 32}
