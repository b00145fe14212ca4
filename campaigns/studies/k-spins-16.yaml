# The spin curve at N_t = 1000 with 16 piles (issue 10 item 4, docs/measurements.md 4f): the design of
# dense-piles-default-16.yaml (head-on equatorial, 9 and 11 m/s, 16 own-pile replicas, default piles, fast) at
# every head-on spin of the study's grid (METHOD 7: inf, 6, 4.5, 3 h), so that K is fitted through all of
# them as the study did, not from P = 3 h alone. The no-spin and 3 h groups are dense-piles-default-16's runs:
# run into a copy of its database.
#   rubble run campaigns/studies/k-spins-16.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign k-spins-16 --out DIR
name: k-spins-16
description: K through the study's four head-on spins, N_t 1000, 16 own-pile replicas at 9 and 11 m/s, fast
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
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 6, 4.5, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
