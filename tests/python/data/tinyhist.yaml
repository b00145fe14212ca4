# Eight tiny cases with an outcome history (2 speeds x 2 spins x 2 replicas) for scripts/outcome_history.py:
# its K at the last record must equal `rubble analyze`'s K (line) on the same runs.
name: tinyhist
description: tests/python fixture, outcome history
defaults:
  N_t: 50
  N_p: 5
  t_end_tdyn: 0.3
  outcome_every_tdyn: 0.1
  snapshot_frames: 0
  replicas: 2
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [5, 20]}
