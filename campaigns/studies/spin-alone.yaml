# docs/measurements.md, "Spin set-up": does the rigidly spun-up target keep its shape and mass on its own?
# The projectile starts 100 target radii away, so it arrives after t_end (3 t_dyn = 2.3 h): the run is the
# target alone, spinning (P = 3 h, (omega/omega_crit)^2 = 0.6) or not. M_LR/M_tot = M_t/M_tot = 0.909 when the
# target keeps all its mass; the LR axis ratios show its deformation.
name: spin-alone
description: The target alone over 3 t_dyn, spinning at P = 3 h or not, N_t 300, fast, 2 replicas
defaults:
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 2
  start_distance_Rt: 100
  expect_contact: false  # no collision: the target alone
  v_imp_mps: 9
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    N_t: 300
