# Pile preparation and the spin effect (issue 10, item 4; docs/measurements.md 4d): head-on equatorial runs on
# piles collapsed without friction (packing 0.648-0.651 instead of ~0.59), the study's material in the run
# itself. No spin and P = 3 h at 9 and 11 m/s, 8 own-pile replicas. dense-piles-default.yaml is the same on the
# default piles (its 9 m/s runs on replicas 0-3 are those of ballouz2014-headon).
#   sqlite3 HEADON.sqlite ".backup DB"
#   rubble run campaigns/studies/dense-piles.yaml --db DB --jobs 2
#   rubble run campaigns/studies/dense-piles-default.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign dense-piles --out DIR     (and dense-piles-default)
# Budget: 32 runs at ~20-40 s and 16 pile builds of ~20 s (wall, machine loaded).
name: dense-piles
description: Frictionless pile collapse, head-on equatorial, no spin and P = 3 h, N_t 1000, fast, 8 own-pile replicas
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
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0}
