# docs/measurements.md, "Resolution ladder": head-on equatorial Q*_RD without spin and at P = 3 h, searched
# adaptively at N_t = 250 with 2 replicas (own pile each). One campaign per rung so each is analysed alone;
# plot the rungs with analysis/plots/plot_ladder.py.
name: ladder-N250
description: Resolution ladder rung N_t 250, head-on, P inf and 3 h, fast, search, 2 replicas (pile mode)
defaults:
  preset: fast
  N_t: 250
  t_end_tdyn: 3
  seed: 1
  replicas: 2
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    search: {target: 0.5, v_imp_mps: [5, 13], rel_tol: 0.04, max_runs: 16}
