# docs/measurements.md section 6: campaigns/studies/oblique-intervals.yaml plus the same three groups at
# P = 3 h ((omega/omega_crit)^2 ~ 0.6). Its 90 no-spin cases are the same cases (same case ids): run in the
# same database they count as done, so this adds 90 runs. Head-on and b = +-0.5 (equatorial), N_t 300, fast
# preset, 6 replicas each its own pile (the same 6 targets in every group and spin, so the head-on references
# and the oblique points are resampled together); head-on 5-13 m/s, oblique 6-16 m/s. With two spins recipe 1
# (2 parameters per |b| for all spins) and recipe 2 (one Q* per group) can be told apart.
name: oblique-intervals-spin
description: Oblique (alpha, A) with intervals - b 0, +-0.5, no spin and P 3 h, N_t 300, fast, 6 replicas (own piles)
defaults:
  preset: fast
  N_t: 300
  t_end_tdyn: 3
  seed: 1
  replicas: 6
  replica_mode: pile
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [5, 7, 9, 11, 13]}
  - {b: [0.5, -0.5], delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [6, 8.5, 11, 13.5, 16]}
