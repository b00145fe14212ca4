# The study's head-on equatorial groups (METHOD 7: no spin, P = 6, 4.5 and 3 h), from which K and c* come, at
# this project's affordable design: N_t 1000 / N_p 100 like ballouz2014-lowres, the `fast` preset, 4 replicas
# each its own pile, each group searched for M_LR/M_tot = 0.5 (5 speeds x 4 piles). The name starts with
# ballouz2014, so `rubble analyze --campaign ballouz2014-headon` puts K, c* and Q*_RD per group beside the
# study's published values (docs/analysis.md). docs/measurements.md section 5 has the result.
#   rubble run campaigns/studies/ballouz2014-headon.yaml --db DB --jobs 2
#   rubble analyze --db DB --campaign ballouz2014-headon --out DIR
# Budget: 80 runs at ~30 CPU-s (fast, N_t 1000) + 4 pile builds: ~45 CPU-minutes, ~25 min on 2 idle cores.
name: ballouz2014-headon
description: Ballouz et al. 2014 head-on equatorial groups, N_t 1000, fast, 4 own-pile replicas, searched
defaults:
  N_t: 1000
  N_p: 100
  R_t_m: 1000
  density_kgm3: 2000
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 6, 4.5, 3],
     search: {target: 0.5, v_imp_mps: [5, 13], rel_tol: 0.05, max_runs: 20}}
