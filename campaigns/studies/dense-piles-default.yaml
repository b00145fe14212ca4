# The reference for dense-piles.yaml: the same runs on the default piles (collapse friction 0.5).
#   rubble run campaigns/studies/dense-piles-default.yaml --db DB --jobs 2
name: dense-piles-default
description: Default pile collapse (friction 0.5), head-on equatorial, no spin and P = 3 h, N_t 1000, fast, 8 own-pile replicas
defaults:
  N_t: 1000
  N_p: 100
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 8
  replica_mode: pile
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
