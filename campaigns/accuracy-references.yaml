# The four reference scenes of campaigns/accuracy-small.yaml at their reference configuration (seed 1),
# on their own: a check that a change to the numerics (e.g. the mixed-precision gravity of issue 9) moves
# M_LR/M_tot by less than the study's seed-to-seed noise floor (docs/accuracy.md, docs/performance.md).
# Run: build/cli/rubble run campaigns/accuracy-references.yaml --db out/refcheck/results.sqlite --jobs 2
name: accuracy-references
description: The accuracy study's four reference scenes at N_t 500, reference numerics, seed 1
defaults:
  N_t: 500
  preset: standard
  gravity: direct
  x_max_frac: 0.01
  t_end_tdyn: 3
  seed: 1
grid:
  - {b: 0, delta_deg: 90, P_spin_h: [inf, 3], v_imp_mps: 9}
  - {b: 0.7, delta_deg: 90, P_spin_h: 3, v_imp_mps: 20}
  - {b: 0, delta_deg: 0, P_spin_h: 3, v_imp_mps: 8}
