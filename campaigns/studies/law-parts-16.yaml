# The contact law, part by part (issue 23, docs/measurements.md section 5): the k-ladder-16 design at N_t = 1000
# (head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, 16 own-pile replicas, fast) under
#   - the study's law (the defaults: slip reset b = 0, published normal force, spring turned with the pair),
#   - the Coulomb law (b = 1, clamped normal force, no spring turn: physics version 2; these cases keep their
#     version-2 ids, so they are dense-piles-default-16's runs),
#   - each part of the study's law alone on top of the Coulomb law.
# The piles are collapsed under each block's law (the pile builder follows the scene), from the same seeds.
#   rubble run campaigns/studies/law-parts-16.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign law-parts-16 --out DIR     (one analysis per law: DIR/ladder/<setting>/)
name: law-parts-16
description: K under the study's contact law, the Coulomb law and each part alone - N_t 1000, 16 piles, fast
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
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], slip_reset_b: 0, normal_clamp: false, spring_rotation: true}
  # the Coulomb law
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], slip_reset_b: 1, normal_clamp: true, spring_rotation: false}
  # the slip reset alone
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], slip_reset_b: 0, normal_clamp: true, spring_rotation: false}
  # the published normal force alone
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], slip_reset_b: 1, normal_clamp: false, spring_rotation: false}
  # the spring's turn alone
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], slip_reset_b: 1, normal_clamp: true, spring_rotation: true}
