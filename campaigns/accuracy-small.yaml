# What accuracy costs in time (issue 5; docs/accuracy.md), at the size this project's 2-core machines afford.
# The same design as campaigns/accuracy.yaml (the full-size study, N_t = 5000), with the reference at
# N_t = 500: four reference scenes, the reference configuration (`defaults`), one knob varied at a time, the
# seed scatter, and the named presets. `rubble analyze --accuracy` compares every case with the reference
# case of its scene: the case whose keys all equal `defaults` (so keep the reference in `defaults`).
#   rubble run campaigns/accuracy-small.yaml --db accuracy.sqlite --jobs 2 --threads-per-job 1
#   rubble analyze --accuracy --db accuracy.sqlite --campaign accuracy-small --out docs/accuracy
# Cost: ~6.3e10 particle-steps in all (`rubble run ... --dry-run`), about 1.5 h on 2 cores (docs/accuracy.md).
name: accuracy-small
description: Accuracy vs cost at N_t 500 (reference) - one knob at a time, seeds, presets; four scenes
defaults:
  # The reference: the study's numerics (30 steps per contact, x_max 1% of r for v_max 10 m/s) with exact
  # gravity (direct summation) recomputed every 10 steps, run to 3 t_dyn. The stricter variations below
  # (60 steps per contact, x_max 0.5%, gravity every step) check that the reference itself has converged.
  N_t: 500
  preset: standard
  gravity: direct
  x_max_frac: 0.01
  t_end_tdyn: 3
  seed: 1
grid:
  # The reference scenes: head-on 9 m/s without spin and at P = 3 h; b = +0.7 at 20 m/s; pole-on 8 m/s.
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8}
  # Resolution (N_t 2000 only for the first scene: its direct gravity is 16x the reference's).
  - {b: 0, delta_deg: 90, P_spin_h: inf, v_imp_mps: 9, N_t: [250, 1000, 2000]}
  - {b: 0, delta_deg: 90, P_spin_h: 3, v_imp_mps: 9, N_t: [250, 1000]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, N_t: [250, 1000]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, N_t: [250, 1000]}
  # Noise floor: the reference with other pile seeds (target and projectile piles both change).
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, seed: [2, 3, 4]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, seed: [2, 3, 4]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, seed: [2, 3, 4]}
  # Time step: steps per contact duration.
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, steps_per_contact: [10, 20, 60]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, steps_per_contact: [10, 20, 60]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, steps_per_contact: [10, 20, 60]}
  # Spring stiffness: the overlap k_n is designed for (a softer spring is a longer contact, fewer steps).
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, x_max_frac: [0.005, 0.02, 0.04]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, x_max_frac: [0.005, 0.02, 0.04]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, x_max_frac: [0.005, 0.02, 0.04]}
  # Tree gravity at four opening angles (the reference is direct summation, i.e. theta -> 0).
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, gravity: tree, theta: [0.3, 0.5, 0.7, 1.0]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, gravity: tree, theta: [0.3, 0.5, 0.7, 1.0]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, gravity: tree, theta: [0.3, 0.5, 0.7, 1.0]}
  # Gravity update interval (contact steps between gravity evaluations).
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, gravity_every: [1, 5, 20, 100]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, gravity_every: [1, 5, 20, 100]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, gravity_every: [1, 5, 20, 100]}
  # Stop rule: the converged early stop instead of the full 3 t_dyn.
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, early_stop: true}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, early_stop: true}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, early_stop: true}
  # Far-flung debris retired beyond 3 or 5 R_t (docs/solver.md; off in the reference).
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, retire_beyond_Rt: [3, 5]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, retire_beyond_Rt: [3, 5]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, retire_beyond_Rt: [3, 5]}
  # Presets and candidates for `fast`: several knobs at once (the analysis names a case after the preset it
  # matches).
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, preset: fast}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, preset: fast}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, preset: fast}
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, preset: fast, x_max_frac: 0.02}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, preset: fast, x_max_frac: 0.02}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, preset: fast, x_max_frac: 0.02}
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, preset: paper}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, preset: paper}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, preset: paper}
  # Ensembles for the cheap configurations: a single run's error is mostly seed-to-seed scatter (the noise
  # floor), so the presets and the coarsest resolution are also run with seeds 2-4; the analysis pairs each
  # with the reference of the same seed and reports the mean difference (the bias) with its standard error.
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, preset: fast, seed: [2, 3, 4]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, preset: fast, seed: [2, 3, 4]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, preset: fast, seed: [2, 3, 4]}
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, preset: fast, x_max_frac: 0.02, seed: [2, 3, 4]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, preset: fast, x_max_frac: 0.02, seed: [2, 3, 4]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, preset: fast, x_max_frac: 0.02, seed: [2, 3, 4]}
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9, N_t: 250, seed: [2, 3, 4]}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20, N_t: 250, seed: [2, 3, 4]}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8, N_t: 250, seed: [2, 3, 4]}
