# The study's resolution under the study's contact law (issue 23 item 4, docs/measurements.md section 7):
# N_t = 10^4, N_p = 10^3, head-on equatorial at 9 m/s (and 13 m/s, where the spin effect fades at N_t = 1000:
# docs/measurements.md 7g), no spin and P = 3 h, fast, one pile (seed 1). The
# Coulomb run at this resolution (no spin, 9 m/s: M_LR/M_tot 0.663, standard numerics) is docs/performance.md's.
#   rubble run campaigns/studies/law-10k.yaml --db DB --jobs 1 --threads-per-job 2
name: law-10k
description: N_t 10000 under the study's contact law - head-on 9 and 13 m/s, no spin and P = 3 h, fast
defaults:
  N_t: 10000
  N_p: 1000
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: [9, 13]}
