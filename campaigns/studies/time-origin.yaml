# docs/measurements.md, "Time origin": does counting t_end from t = 0 (as the solver does) rather than from first
# contact change the outcome? The fast preset's knobs with the early stop off, head-on at 9 m/s (near Q* at
# N_t = 250), no spin and P = 3 h, 4 pile replicas (the ladder's piles: no new collapse), t_end = 3 t_dyn from
# t = 0 and 3 t_dyn + t_contact (t_contact = 282 s = 0.103 t_dyn at 9 m/s from 4 R_t, result.json t_contact_s).
name: time-origin
description: t_end from t = 0 vs from first contact, head-on 9 m/s, N_t 250, fast without early stop, 4 replicas
defaults:
  preset: fast
  early_stop: false
  N_t: 250
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    v_imp_mps: 9
    t_end_tdyn: [3, 3.103]
