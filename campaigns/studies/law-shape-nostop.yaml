# Does the early stop cut the re-accumulation short at 13 m/s? (issue 23 item 5, docs/measurements.md 7g):
# law-shape-16's 13 m/s points run the whole t_end = 3 t_dyn (early_stop off) on the same 16 piles, both laws.
#   rubble run campaigns/studies/law-shape-nostop.yaml --db DB --jobs 2
#   /usr/bin/python3 scripts/escape_origin.py --db DB --campaign law-shape-nostop --where "..." --after 0.1 1
name: law-shape-nostop
description: The spin effect at 13 m/s without the early stop (3 t_dyn) under both laws - N_t 1000, 16 piles
defaults:
  N_t: 1000
  N_p: 100
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  early_stop: false
  t_end_tdyn: 3
  seed: 1
  replicas: 16
  replica_mode: pile
  pile_collapse_mu_s: 0.5
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 13, slip_reset_b: 0, normal_clamp: false, spring_rotation: true}
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 13, slip_reset_b: 1, normal_clamp: true, spring_rotation: false}
