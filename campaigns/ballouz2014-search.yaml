# The study's design (METHOD 7) with this project's measurement tools (docs/measurements.md section 5):
# N_t 1000 / N_p 100 like ballouz2014-lowres, but the `fast` preset (5.7x cheaper, docs/scene.md), 4 replicas
# each its own pile (the unit of the analysis's intervals), and the head-on groups searched adaptively for
# M_LR/M_tot = 0.5 instead of 6 fixed speeds; the oblique groups keep the study's speeds (their Q* is not the
# point: (alpha, A) needs the spread of outcomes). `rubble analyze --campaign ballouz2014-search` sets K, c*,
# (alpha, A) and Q*_RD per group beside the study's published values (the name starts with ballouz2014:
# docs/analysis.md, "The published study beside a reproduction").
# Budget (measured, docs/measurements.md section 5): <= 480 runs (10 searched groups x max_runs 24 + 240 oblique
# runs), ~30 CPU-s per run at N_t 1000 with `fast` -> <= ~4 CPU-hours, ~2 h wall on 2 idle cores (--jobs 2).
name: ballouz2014-search
description: Ballouz et al. 2014 design at N_t 1000, fast, 4 replicas (own piles), head-on groups searched
defaults:
  N_t: 1000
  N_p: 100
  R_t_m: 1000
  density_kgm3: 2000
  # The study's stiffness rule (docs/method.md section 2): k_n for 10 m/s up to 10 m/s, for v_imp above.
  v_max_mps: auto
  preset: fast
  t_end_tdyn: 3
  seed: 1
  replicas: 4
  replica_mode: pile
grid:
  # Head-on, equatorial: four spins (K and c* come from these)
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 6, 4.5, 3],
     search: {target: 0.5, v_imp_mps: [5, 13], rel_tol: 0.05, max_runs: 24}}
  # Head-on, spin axis at 45 deg and along the line of approach
  - {b: 0, delta_deg: [45, 0], P_spin_h: [inf, 6, 3],
     search: {target: 0.5, v_imp_mps: [4, 12], rel_tol: 0.05, max_runs: 24}}
  # Oblique, equatorial: prograde (b > 0) and retrograde (b < 0), the study's speeds
  - {b: [0.5, -0.5], delta_deg: 90, P_spin_h: [inf, 6, 3], v_imp_mps: [5, 10, 15, 20]}
  - {b: [0.7, -0.7], delta_deg: 90, P_spin_h: [inf, 6, 3], v_imp_mps: [5, 10, 15, 20, 25, 30]}
