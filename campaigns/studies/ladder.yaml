# docs/measurements.md, "Resolution ladder": head-on equatorial Q*_RD without spin and at P = 3 h, searched
# adaptively at each N_t, 4 replicas (each its own pile, randomly turned). One campaign: `rubble analyze`
# analyses each N_t on its own and reports Q*_RD(N), K(N) and their extrapolation in N^(-1/3) (ladder.png).
# Sized for a shared 2-core machine (one job, niced): the search's first three speeds, then two refinements
# (20 runs per group); 40 min wall at a load of 10. Measured cost per run (fast preset, 1 thread, pile build
# included): ~1, 3, 10 and 30 CPU-s at N_t 125, 250, 500, 1000.
name: ladder
description: Resolution ladder over N_t, head-on, P inf and 3 h, fast, search, 4 replicas (pile mode)
defaults:
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    N_t: [125, 250, 500]
    search: {target: 0.5, v_imp_mps: [5, 13], rel_tol: 0.03, max_runs: 20}
  # A fourth rung, no spin only (the budget): the opening design, 12 runs (~250 CPU-s with 3 new piles).
  - b: 0
    delta_deg: 90
    P_spin_h: inf
    N_t: 1000
    search: {target: 0.5, v_imp_mps: [5, 13], rel_tol: 0.03, max_runs: 12}
