# The README's main job: enough head-on collisions at two spins to fit Q*_RD and the spin
# coefficient K (METHOD 8), small enough to finish in a few minutes on 2 cores.
# Resolution is low (300 target particles, the "fast" preset: 15 steps per contact, gravity every 20
# steps, early stop once M_LR/M_tot has converged): the fit is a demonstration, not the study's numbers.
# Measured (scripts/run.sh, 2026-12-16, after the contact-step speed-up): 1.5-4.5 s per case on one core, the
# 12 cases in 26 s with --jobs 2. v 10 was added so the no-spin group crosses M_LR/M_tot = 0.5.
name: quick
description: Head-on, equatorial; no spin and P = 3 h; 6 speeds each; N_t 300, fast preset
defaults:
  preset: fast
  N_t: 300
  t_end_tdyn: 3
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    v_imp_mps: [5, 6, 7, 8, 9, 10]
