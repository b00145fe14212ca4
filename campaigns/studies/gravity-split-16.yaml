# The two gravity levers of issue 24 on 16 own-pile replicas (docs/measurements.md section 8): the law-ladder-16
# design at N_t = 1000 (head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, the study's law, fast) with
#   - the gravity interval of fast (gravity_every 20 = 40 standard steps) and 5x longer (100),
#   - then escaped debris retired beyond 3 R_t on top of the longer interval (the candidate default),
# from the same piles, so `rubble compare` pairs every case.
#   rubble run campaigns/studies/gravity-split-16.yaml --db DB --jobs 2
#   rubble compare --db DB --campaign gravity-split-16 --key gravity_every --out DIR   (and --key retire_beyond_Rt)
name: gravity-split-16
description: gravity interval 20 -> 100, then debris retired beyond 3 R_t - N_t 1000, 16 piles, fast, the study's law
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
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], gravity_every: 20, retire_beyond_Rt: 0}
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], gravity_every: 100, retire_beyond_Rt: 0}
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], gravity_every: 100, retire_beyond_Rt: 3}
