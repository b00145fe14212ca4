# Does the spin effect keep growing after 3 t_dyn? (issue 10 item 4, docs/measurements.md 4e.) METHOD 4 notes
# that the study's text gives t_dyn ~ 2 h, which its own formula puts at 0.76 h: if the study ran 3 x 2 h,
# its runs lasted ~8 t_dyn, not 3. The design of k-ladder-16's N_t = 1000 rung (head-on equatorial, no spin
# and P = 3 h at 9 and 11 m/s, own-pile replicas 0-7: the same piles) with the early stop off, run to
# 8 t_dyn, the outcome recorded every 0.25 t_dyn from first contact (outcome.history in result_json).
#   rubble run campaigns/studies/long-runs.yaml --db DB --jobs 2
#   rubble query --db DB "SELECT ... json_extract(result_json, '$.outcome.history') ..."  (docs/measurements.md 4e)
name: long-runs
description: M_LR/M_tot against time to 8 t_dyn, head-on equatorial, no spin and P = 3 h at 9 and 11 m/s, 8 piles, fast knobs without the early stop
defaults:
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  early_stop: false
  t_end_tdyn: 8
  outcome_every_tdyn: 0.25
  seed: 1
  replicas: 8
  replica_mode: pile
grid:
  - {N_t: 1000, N_p: 100, b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 11], pile_collapse_mu_s: 0.5}
