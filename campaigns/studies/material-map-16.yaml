# The material map (issue 28, docs/materials.md): the spin effect K, c* and Q*_RD per spin against the
# material, at N_t = 1000 (where K converged) with 16 own-pile replicas, the study's head-on equatorial design
# (no spin, 6 h and 3 h; 8, 10 and 12 m/s, which bracket Q*_RD for every material here), `fast` (held against
# `standard` at this resolution, docs/measurements.md 4h). One block per material; the first is the study's
# (equal spheres, mu_s 0.5, no rolling friction, the study's contact law). The equal-sphere blocks collide the
# same 16 piles (built with pile_collapse_mu_s 0.5), so each run pairs with its twin of the study's material
# on the same pile; the size distributions build their own piles.
#   rubble run campaigns/studies/material-map-16.yaml --db DB --jobs 2
#   rubble compare --db DB --campaign material-map-16 --a mu_s=0.5 --b mu_s=0.2 --out DIR   # one setting
#   /usr/bin/python3 analysis/material_map.py --db DB --out DIR                               # the map
name: material-map-16
description: K, c* and Q*_RD against the material - mu_s, size distribution, rolling friction, contact law; N_t 1000, 16 piles, fast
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
  b: 0
  delta_deg: 90
grid:
  # the study's material
  - {P_spin_h: [inf, 6, 3], v_imp_mps: [8, 10, 12]}
  # static friction
  - {P_spin_h: [inf, 6, 3], v_imp_mps: [8, 10, 12], mu_s: [0.2, 0.8]}
  # rolling friction (beta 0.5, METHOD section 2)
  - {P_spin_h: [inf, 6, 3], v_imp_mps: [8, 10, 12], mu_r: 0.1}
  # the Coulomb contact law (sliding friction at the limit, normal force never attractive; the spring turns
  # with the pair, spring_rotation true, as in every block here). Its piles are built under that law.
  - {P_spin_h: [inf, 6, 3], v_imp_mps: [8, 10, 12], slip_reset_b: 1, normal_clamp: true}
  # ... and on the study's piles (built under the study's law): the law's effect in the collision alone
  - {P_spin_h: [inf, 6, 3], v_imp_mps: [8, 10, 12], slip_reset_b: 1, normal_clamp: true, pile_collapse_law: study}
  # size distributions (their own piles; the step falls with the lightest pair: ~4x and ~8x the steps of
  # equal spheres, so each run costs 2.5-4x an equal-sphere run)
  - {P_spin_h: [inf, 6, 3], v_imp_mps: [8, 10, 12], size_dist: {kind: uniform, r_max_over_r_min: 2}}
  - {P_spin_h: [inf, 6, 3], v_imp_mps: [8, 10, 12], size_dist: {kind: powerlaw, r_max_over_r_min: 3, slope: -3}}
  # the Coulomb law for the size distributions, on the first 8 of their study-law piles (paired on the same
  # piles)
  - {P_spin_h: [inf, 3], v_imp_mps: [8, 10, 12], replicas: 8, slip_reset_b: 1, normal_clamp: true, pile_collapse_law: study, size_dist: {kind: uniform, r_max_over_r_min: 2}}
  - {P_spin_h: [inf, 3], v_imp_mps: [8, 10, 12], replicas: 8, slip_reset_b: 1, normal_clamp: true, pile_collapse_law: study, size_dist: {kind: powerlaw, r_max_over_r_min: 3, slope: -3}}
