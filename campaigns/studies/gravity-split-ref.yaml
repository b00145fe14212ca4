# The longer gravity interval on the accuracy study's four reference scenes (issue 24, docs/measurements.md
# section 8): `standard` numerics at N_t = 1000 (30 steps per contact, theta 0.5, the full 3 t_dyn), gravity
# every 10 steps (the preset's interval until 2026-12-23) against every 50, 4 own-pile replicas per scene (16 for the oblique one, whose first 4 pairs differed by 2.6 se),
# escaped debris retired beyond 3 R_t on both sides (its own bias: gravity-split-16).
#   rubble run campaigns/studies/gravity-split-ref.yaml --db DB --jobs 2
#   rubble compare --db DB --campaign gravity-split-ref --a gravity_every=10 --b gravity_every=50 --out DIR
name: gravity-split-ref
description: gravity every 10 vs 50 standard steps - the four reference scenes, N_t 1000, 4 piles each
defaults:
  N_t: 1000
  R_t_m: 1000
  density_kgm3: 2000
  preset: standard
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
  retire_beyond_Rt: 3
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, gravity_every: [10, 50]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, gravity_every: [10, 50], replicas: 16}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, gravity_every: [10, 50]}
