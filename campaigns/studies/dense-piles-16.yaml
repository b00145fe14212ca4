# dense-piles.yaml with 16 own-pile replicas instead of 8 (docs/measurements.md 4d): replicas 0-7 are its runs, 8-15
# new; run into a copy of its database so that the first 8 are reused:
#   sqlite3 DB ".backup DB16"; rubble run campaigns/studies/dense-piles-16.yaml --db DB16 --jobs 2
#   rubble analyze --db DB16 --campaign dense-piles-16 --out DIR
name: dense-piles-16
description: Frictionless pile collapse, head-on equatorial, no spin and P = 3 h, N_t 1000, fast, 16 own-pile replicas
defaults:
  N_t: 1000
  N_p: 100
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 16
  replica_mode: pile
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0}
