# docs/measurements.md, "Two adaptive searches": the head-on no-spin threshold searched at N_t = 400 with
# 24 replicas (own pile each, randomly turned) from base seed 1. Run once per seed; the two Q*_RD intervals must
# overlap and be <= 5% half-width: met with 24 piles (docs/measurements.md section 2). One pile moves Q* by
# ~10%, times t(23) / sqrt(24) = 0.42 gives ~4.2%. Opening 6, 9, 12 m/s (72 runs), then one speed (24 runs) per
# refinement until the search's half-width is <= 5% (rel_tol) or 8 speeds.
name: search-headon-seed1-24
description: Adaptive Q* search, head-on no spin, N_t 400, fast, 24 replicas, base seed 1
defaults:
  preset: fast
  N_t: 400
  t_end_tdyn: 3
  seed: 1
  replicas: 24
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: inf
    search: {target: 0.5, v_imp_mps: [6, 12], rel_tol: 0.05, max_runs: 192}
