# The stiffness for fast impacts (issue 23 item 4, docs/measurements.md section 7): the study chose k_n to keep
# the largest overlap near 1% ("v_max is the maximum expected speed"); v_max_mps: auto takes max(v_imp, 10 m/s).
# The study's oblique groups at their faster speeds, no spin, N_t = 1000, fast, 4 own-pile replicas, under the
# study's law, with the fixed v_max = 10 m/s and with auto.
#   rubble run campaigns/studies/vmax-oblique.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign vmax-oblique --out DIR
name: vmax-oblique
description: Oblique impacts at 15-30 m/s with k_n for 10 m/s and for the impact's own speed - N_t 1000, 4 piles, fast
defaults:
  N_t: 1000
  N_p: 100
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
  pile_collapse_mu_s: 0.5
grid:
  - {b: [0.5, -0.5], delta_deg: 90, P_spin_h: inf, v_imp_mps: [15, 20], v_max_mps: [10, auto]}
  - {b: [0.7, -0.7], delta_deg: 90, P_spin_h: inf, v_imp_mps: [20, 30], v_max_mps: [10, auto]}
