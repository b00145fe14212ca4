# Issue 24 item 3: is `fast` good enough at the resolution where study campaigns will run? docs/measurements.md
# 4h compared `fast` with `standard` on 16 piles at N_t = 1000; here the same design at N_t = 4000 (head-on
# equatorial, no spin and P = 3 h at 9 and 11 m/s, the study's law, today's presets: fast = 15 steps per
# contact, gravity every 100 steps, early stop; standard = 30 steps per contact, gravity every 50, to 3 t_dyn;
# both retire escaped debris beyond 3 R_t), on 4 own piles (the budget of one session: ~1.5 h on 2 cores).
# The same piles on both sides, so `rubble compare` pairs every case:
#   rubble run campaigns/studies/fast-standard-4000.yaml --db DB --jobs 2
#   rubble compare --db DB --campaign fast-standard-4000 --a preset=standard --b preset=fast --out DIR
name: fast-standard-4000
description: fast against standard at N_t 4000 on the same 4 piles - head-on equatorial, no spin and P = 3 h, 9 and 11 m/s
defaults:
  N_t: 4000
  N_p: 400
  R_t_m: 1000
  density_kgm3: 2000
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
  pile_collapse_mu_s: 0.5
grid:
  - {preset: standard, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11]}
  - {preset: fast, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11]}
