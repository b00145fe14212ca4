# K against N_t under the study's contact law (issue 23, docs/measurements.md section 5): k-ladder-16's design
# (head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, 16 own-pile replicas, fast) at N_t = 1000 and 4000
# with the law's defaults. The 1000 rung is law-parts-16's first block (the same cases: run both into one
# database and it runs once). The Coulomb rungs are k-ladder-16's (physics version 2, the same ids).
#   rubble run campaigns/studies/law-ladder-16.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign law-ladder-16 --out DIR
name: law-ladder-16
description: K against N_t under the study's contact law - N_t 1000 and 4000, 16 piles, fast
defaults:
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 16
  replica_mode: pile
  pile_collapse_mu_s: 0.5
grid:
  - {N_t: 1000, N_p: 100, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11]}
  - {N_t: 4000, N_p: 400, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11]}
