# dense-piles-default-16.yaml (16 default piles, head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, N_t 1000, fast)
# with tangential damping: eps_t = 0.5 instead of the study's 1.0 (METHOD 2; 1.0 means no tangential dashpot). A
# sensitivity test of K to the contact law's tangential part, not a change of material. Not run yet (written in session 10;
# the next candidate of docs/measurements.md section 4, "What is left").
# The same piles, so each run pairs with its eps_t = 1 twin:
#   rubble run campaigns/studies/eps-t-16.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign eps-t-16 --out DIR
name: eps-t-16
description: Sensitivity of K to tangential damping - dense-piles-default-16 with eps_t 0.5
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
  eps_t: 0.5
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
