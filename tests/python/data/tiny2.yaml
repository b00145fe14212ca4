# Three tiny cases for the Python tests: two speeds, and eps_n varied in one (a scene key that varies).
name: tiny2
description: tests/python fixture
defaults:
  N_t: 50
  N_p: 5
  t_end_tdyn: 0.3
  snapshot_frames: 0   # `rubble show` of these takes the pile path
grid:
  - {b: 0, delta_deg: 90, P_spin_h: inf, v_imp_mps: [8, 9]}
  - {b: 0, delta_deg: 90, P_spin_h: inf, v_imp_mps: 9, eps_n: 0.5}
