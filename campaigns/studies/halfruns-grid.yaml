# docs/measurements.md, "Half the runs": the fixed design of the README's main job (6 speeds per group, head-on, no
# spin) at N_t = 250 on the same 4 piles as the ladder's N_t = 250 rung (same base seed), for the
# comparison with the adaptive search (halfruns-search.yaml) at half the runs.
name: halfruns-grid
description: Fixed 6-speed grid, head-on, no spin, N_t 250, fast, 4 replicas (pile mode)
defaults:
  preset: fast
  N_t: 250
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: inf
    v_imp_mps: [5, 6, 7, 8, 9, 10]
