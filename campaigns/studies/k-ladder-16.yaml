# The spin effect against resolution with enough piles (issue 10 item 4, docs/measurements.md 4d): the design
# of dense-piles-default-16.yaml (head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, 16 own-pile
# replicas, default piles) at N_t = 500, 1000, 2000 and 4000 (the 1000 rung is that campaign's runs: run into a copy of
# its database). N_p = N_t / 10 as everywhere.
#   sqlite3 /work/dense16/db.sqlite ".backup DB"; rubble run campaigns/studies/k-ladder-16.yaml --db DB --jobs 2
#   (the 2000 rung: 64 runs, 4306 s of case wall time summed from the runner log; docs/measurements.md 4d)
#   (the 4000 rung, session 9: started into a copy of the 2000 rung's database, /work/kladder4000/db.sqlite)
#   (the 8000 rung, session 10: no spin only, 8 piles - whether Q*_RD's rise has stopped; 8 of its 16 runs done,
#   the 9 m/s ones; docs/measurements.md 3c)
#   rubble analyze --db DB --campaign k-ladder-16 --out DIR
name: k-ladder-16
description: K against N_t with 16 own-pile replicas, head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, fast
defaults:
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 16
  replica_mode: pile
grid:
  - {N_t: 500, N_p: 50, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
  - {N_t: 1000, N_p: 100, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
  - {N_t: 2000, N_p: 200, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
  - {N_t: 4000, N_p: 400, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
  - {N_t: 8000, N_p: 800, b: 0, delta_deg: 90, P_spin_h: [inf], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5, replicas: 8}
