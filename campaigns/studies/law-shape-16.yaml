# The spin effect's shape against impact speed under both contact laws (issue 23 item 5, docs/measurements.md
# section 7): M_LR(no spin) - M_LR(P = 3 h) at 6, 7 and 13 m/s, head-on equatorial, N_t = 1000, fast, 16 own-pile
# replicas (law-parts-16's piles; law-parts-16 gives 9 and 11 m/s on the same piles).
#   rubble run campaigns/studies/law-shape-16.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign law-shape-16 --out DIR
name: law-shape-16
description: The spin effect against impact speed (6, 7 and 13 m/s) under the study's and the Coulomb law - N_t 1000, 16 piles, fast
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
  pile_collapse_mu_s: 0.5
grid:
  # the study's law
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [6, 7, 13], slip_reset_b: 0, normal_clamp: false, spring_rotation: true}
  # the Coulomb law
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [6, 7, 13], slip_reset_b: 1, normal_clamp: true, spring_rotation: false}
