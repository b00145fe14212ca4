# The README's main job: enough head-on collisions at two spins to fit Q*_RD and the spin
# coefficient K (METHOD 8), small enough to finish in a few minutes on 2 cores.
# Resolution is low (300 target particles, the "fast" preset: 15 steps per contact, gravity every 20
# steps, early stop once M_LR/M_tot has converged): not the study's numbers. What makes the interval on K
# mean something: every grid point runs on 8 replicas, each its own pile (its own collapse, seed derived from
# `seed`) in a uniformly random orientation (docs/sweep.md), so `rubble analyze` resamples replicas for its
# 95% intervals (docs/analysis.md). One pile per campaign, the old design, hides the pile-to-pile scatter
# (~0.03-0.1 in M_LR/M_tot per run at this N) inside a bias: K came out 0.07 on one machine, 0.25 on another.
name: quick
description: Head-on, equatorial; no spin and P = 3 h; 6 speeds x 8 replicas (own piles) each; N_t 300, fast preset
defaults:
  preset: fast
  N_t: 300
  t_end_tdyn: 3
  seed: 1
  replicas: 8
  replica_mode: pile
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    v_imp_mps: [5, 6, 7, 8, 9, 10]
