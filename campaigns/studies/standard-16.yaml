# dense-piles-default-16.yaml (16 default piles, head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, N_t 1000) with
# the `standard` preset instead of `fast`: 30 steps per contact instead of 15, gravity every 10 steps instead of 20, no
# early stop (run to 3 t_dyn). The same piles (seed 1, replicas 0-15), so each run pairs with its fast twin
# (docs/measurements.md 4h). Run into a database that holds dense-piles-default-16 to analyse both side by side:
#   rubble run campaigns/studies/standard-16.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign standard-16 --out DIR
name: standard-16
description: The fast knobs with 16 piles - dense-piles-default-16 at preset standard (30 steps per contact, gravity every 10, no early stop)
defaults:
  N_t: 1000
  N_p: 100
  R_t_m: 1000
  density_kgm3: 2000
  preset: standard
  t_end_tdyn: 3
  seed: 1
  replicas: 16
  replica_mode: pile
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
