# Which of fast's knobs moves the outcome at N_t = 4000 (docs/measurements.md section 10): fast-standard-4000
# found fast's remnants 0.014-0.038 lighter than standard's on the same piles, where at N_t = 1000 (4h) they
# agreed. Two of fast's knobs on top of standard, at the two points that moved most (P = 3 h at 9 m/s, no spin
# at 11 m/s), the same 4 piles: the early stop, and the tree's opening angle 0.7 (at N_t = 1000 gravity is
# direct on AVX-512, so theta was never tested there). Run into fast-standard-4000's database and pair:
#   rubble run campaigns/studies/fast-knobs-4000.yaml --db DB --jobs 2
#   rubble compare --db DB --campaign fast-standard-4000 --a preset=standard --campaign fast-knobs-4000 --b early_stop=true --out DIR
name: fast-knobs-4000
description: fast's early stop and theta 0.7 alone on standard at N_t 4000, 4 piles, two points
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
  preset: standard
grid:
  - {early_stop: true, b: 0, delta_deg: 90, P_spin_h: 3, v_imp_mps: 9}
  - {early_stop: true, b: 0, delta_deg: 90, P_spin_h: inf, v_imp_mps: 11}
  - {theta: 0.7, b: 0, delta_deg: 90, P_spin_h: 3, v_imp_mps: 9}
  - {theta: 0.7, b: 0, delta_deg: 90, P_spin_h: inf, v_imp_mps: 11}
