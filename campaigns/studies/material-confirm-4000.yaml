# The material map's main trend at N_t = 4000 (issue 28, docs/materials.md): Q*_RD falls when mu_s falls from the
# study's 0.5 to 0.2 (at N_t = 1000: 3.85 -> 3.11 J/kg, no spin) and K does not move. The map's design (head-on,
# equatorial, 8/10/12 m/s, `fast`), no spin and P = 3 h, 4 own piles (the N_t = 4000 rung of k-ladder-16 gave
# K to +-0.024 with 16). Both materials collide the same piles (pile_collapse_mu_s 0.5), so runs pair by replica.
#   rubble run campaigns/studies/material-confirm-4000.yaml --db DB --jobs 2
#   rubble compare --db DB --campaign material-confirm-4000 --a mu_s=0.5 --b mu_s=0.2 --out DIR
name: material-confirm-4000
description: Q*_RD and K for mu_s 0.5 against 0.2 at N_t 4000, 4 piles, fast
defaults:
  N_t: 4000
  N_p: 400
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
  pile_collapse_mu_s: 0.5
  b: 0
  delta_deg: 90
grid:
  - {P_spin_h: [inf, 3], v_imp_mps: [8, 10, 12], mu_s: [0.5, 0.2]}
