# docs/measurements.md section 6: the oblique (alpha, A) rescaling with intervals on real runs. Head-on and
# b = +-0.5 (equatorial), no spin, N_t 300, fast preset, 6 replicas each its own pile (the same 6 targets in
# every group, so the head-on reference and the oblique points are resampled together). 5 speeds per group:
# the head-on ones around its Q*_RD at this N (~3 J/kg, v* ~ 8-9 m/s); the oblique ones where a probe at
# b = 0.5 gave M_LR/M_tot 0.78 at 6 m/s and 0.01 at 22 m/s (head-on 13 m/s: 0.12), i.e. 6-16 m/s keeps the
# outcomes in the law's range (0.1-0.8) instead of the study's 5-20 m/s.
name: oblique-intervals
description: Oblique (alpha, A) with intervals - b 0, +-0.5, no spin, N_t 300, fast, 6 replicas (own piles)
defaults:
  preset: fast
  N_t: 300
  t_end_tdyn: 3
  seed: 1
  replicas: 6
  replica_mode: pile
grid:
  - {b: 0, delta_deg: 90, P_spin_h: inf, v_imp_mps: [5, 7, 9, 11, 13]}
  - {b: [0.5, -0.5], delta_deg: 90, P_spin_h: inf, v_imp_mps: [6, 8.5, 11, 13.5, 16]}
