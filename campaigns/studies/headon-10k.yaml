# The study's head-on equatorial groups at the study's resolution (issue 24 item 4, docs/measurements.md
# section 9): N_t = 10^4, N_p = 10^3, the four spins x the study's six speeds (METHOD 7), one pile (seed 1),
# the study's contact law, the study's stiffness rule, `fast` numerics. 24 runs; the name starts with
# ballouz2014's grid block, so `rubble analyze` fits K, c* and Q*_RD per spin as for ballouz2014.
#   rubble run campaigns/studies/headon-10k.yaml --db DB --jobs 2 --threads-per-job 1
#   rubble analyze --db DB --campaign headon-10k --out DIR
# Budget (AVX-512, 2 cores): ~4.5 min per run on one thread, two at once: ~1 h.
name: headon-10k
description: head-on equatorial groups of Ballouz et al. 2014 at N_t 10000, fast, one pile, the study's law
defaults:
  N_t: 10000
  N_p: 1000
  R_t_m: 1000
  density_kgm3: 2000
  v_max_mps: auto
  preset: fast
  t_end_tdyn: 3
  seed: 1
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 6, 4.5, 3], v_imp_mps: [6, 7, 8, 9, 10, 11]}
