# docs/measurements.md, "Resolution ladder", rerun at physics version 2 (the largest-remnant seed of
# docs/outcome.md): the two small rungs of ladder.yaml (N_t 125 and 250), same search, same base seed, so the
# same 4 piles per rung; only the outcome rule differs from the version-1 runs.
name: ladder-small
description: Resolution ladder, rungs N_t 125 and 250, head-on, P inf and 3 h, fast, search, 4 replicas (pile mode)
defaults:
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    N_t: [125, 250]
    search: {target: 0.5, v_imp_mps: [5, 13], rel_tol: 0.03, max_runs: 20}
