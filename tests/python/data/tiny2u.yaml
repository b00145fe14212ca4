# The two cases of tiny2 that share one physics setting (same case ids: nothing is solved twice), for the
# tests that fit: `rubble analyze` refuses to pool tiny2's two eps_n values (docs/analysis.md).
name: tiny2u
description: tests/python fixture, one physics setting
defaults:
  N_t: 50
  N_p: 5
  t_end_tdyn: 0.3
  snapshot_frames: 0
grid:
  - {b: 0, delta_deg: 90, P_spin_h: inf, v_imp_mps: [8, 9]}
