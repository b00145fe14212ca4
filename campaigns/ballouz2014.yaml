# The study's grid (METHOD 7): 120 collisions of a 10,000-particle rubble-pile target with a
# 1,000-particle projectile (equal particles, M_p = 0.1 M_t), the study's material (METHOD 2).
# Schema: docs/sweep.md. Each grid block expands to the Cartesian product of its lists.
name: ballouz2014
description: Ballouz et al. 2014 grid - 120 runs, N_t 10000, N_p 1000
defaults:
  N_t: 10000
  N_p: 1000
  R_t_m: 1000
  density_kgm3: 2000
  # The study's stiffness rule (docs/method.md section 2): k_n for 10 m/s up to 10 m/s, for v_imp above.
  v_max_mps: auto
grid:
  # Head-on, equatorial: four spins
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 6, 4.5, 3], v_imp_mps: [6, 7, 8, 9, 10, 11]}
  # Head-on, spin axis at 45 deg and along the line of approach
  - {b: 0, delta_deg: 45, P_spin_h: [inf, 6, 3], v_imp_mps: [5, 6, 7, 8, 9, 10]}
  - {b: 0, delta_deg: 0, P_spin_h: [inf, 6, 3], v_imp_mps: [5, 6, 7, 8, 9, 10]}
  # Oblique, equatorial: prograde (b > 0) and retrograde (b < 0)
  - {b: [0.5, -0.5], delta_deg: 90, P_spin_h: [inf, 6, 3], v_imp_mps: [5, 10, 15, 20]}
  - {b: [0.7, -0.7], delta_deg: 90, P_spin_h: [inf, 6, 3], v_imp_mps: [5, 10, 15, 20, 25, 30]}
