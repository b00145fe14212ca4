# docs/measurements.md, "Two adaptive searches": the head-on no-spin threshold searched at N_t = 400 with
# 16 replicas (own pile each, randomly turned) from base seed 2. Run once per seed; the two Q*_RD intervals must
# overlap and be <= 5% half-width. 16 piles: one pile moves Q* by ~10% (measured, docs/measurements.md
# section 2), times t(15) / sqrt(16) = 0.53 gives ~5.3%, at the goal; 4 piles gave 7-18%. Opening 6, 9, 12 m/s (48 runs),
# then one speed (16 runs) per refinement until the search's half-width is <= 5% (rel_tol) or 8 speeds.
name: search-headon-seed2
description: Adaptive Q* search, head-on no spin, N_t 400, fast, 16 replicas, base seed 2
defaults:
  preset: fast
  N_t: 400
  t_end_tdyn: 3
  seed: 2
  replicas: 16
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: inf
    search: {target: 0.5, v_imp_mps: [6, 12], rel_tol: 0.05, max_runs: 128}
