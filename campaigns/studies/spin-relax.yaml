# Does a target relaxed while spinning change the outcome? (issue 10, item 4; docs/measurements.md 4c)
# The head-on equatorial runs of ballouz2014-headon nearest M_LR/M_tot = 0.5 at P = 3 h (9 and 10.789 m/s) and
# P = 4.5 h (9.211 m/s), each on its 4 own-pile replicas, rigidly spun up (spin_relax_tdyn 0: the same cases as
# ballouz2014-headon, reused from its database) and relaxed while spinning for 2 t_dyn (spin restored every
# t_dyn / 2). Paired by pile and speed.
#   sqlite3 HEADON.sqlite ".backup DB"        # the ballouz2014-headon database, so the rigid runs are reused
#   rubble run campaigns/studies/spin-relax.yaml --db DB --jobs 2
# Budget: 12 new runs, ~100 s each with the relaxation (1237 s wall at --jobs 1, machine loaded).
name: spin-relax
description: Rigid spin-up against relaxation while spinning, head-on equatorial, N_t 1000, fast, 4 own-pile replicas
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
grid:
  - {b: 0, delta_deg: 90, P_spin_h: 3, v_imp_mps: [9, 10.789], spin_relax_tdyn: [0, 2]}
  - {b: 0, delta_deg: 90, P_spin_h: 4.5, v_imp_mps: [9.211], spin_relax_tdyn: [0, 2]}
