# The README's main job: enough head-on collisions at two spins to fit Q*_RD and the spin
# coefficient K (METHOD 8), small enough to finish in a few minutes on 2 cores.
# Resolution is low (300 target particles): the fit is a demonstration, not the study's numbers.
name: quick
description: Head-on, equatorial; no spin and P = 3 h; 4 speeds each; N_t 300
defaults:
  N_t: 300
  t_end_tdyn: 3
grid:
  - b: 0
    delta_deg: 90
    P_spin_h: [inf, 3]
    v_imp_mps: [6, 8, 10, 12]
