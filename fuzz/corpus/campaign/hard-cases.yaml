# Hard cases at full size (issue 6; docs/stability.md): where a soft-sphere code goes wrong silently.
# The reduced-size versions are the `hard` test label (tests/hard/test_hard_cases.cpp, `ctest -L hard`).
# Every case must end `done` within its bounds (drifts, overlap < 10% r, 0 <= M_LR/M_tot <= 1) or `failed`
# with the solver's named error (exit 3: overlap or non-finite state, with particles, step and time).
#   rubble run campaigns/hard-cases.yaml --db hard.sqlite --jobs 2 --threads-per-job 1
#   rubble query --db hard.sqlite "SELECT * FROM results"      # the drifts are in result.json per case
# N_t 1000, N_p 100 (N_t / 10), standard numerics, 3 t_dyn: ~1e8-1e9 particle-steps per case (the 30 m/s
# cases with k_n for 30 m/s are 3x the steps); budget hours on 2 cores.
name: hard-cases
description: Stability cases (fast spin, 30 m/s oblique, pole-on, grazing, merging, eps, mu_s, tiny, max dt)
defaults:
  N_t: 1000
  b: 0
  delta_deg: 90
  P_spin_h: inf
  v_imp_mps: 9
grid:
  # Spin just slower than break-up (2.33 h for a strengthless sphere at 2000 kg/m^3) and at break-up. The
  # solver's omega_crit uses the built pile's bulk radius, so 2.334 h is break-up to ~0.1%.
  - {P_spin_h: [2.4, 2.334]}
  # 30 m/s at b = +-0.7: k_n chosen for 10 m/s (overlaps ~3x the design 1%) and from the case's own speed.
  - {v_imp_mps: 30, b: [0.7, -0.7], v_max_mps: [10, 30]}
  # Pole-on onto a spinning target: super-catastrophic.
  - {delta_deg: 0, v_imp_mps: 10, P_spin_h: 3}
  # Grazing (hit-and-run) and merging (below the ~1.1 m/s escape speed: contacts last the whole run).
  - {b: 0.9}
  - {v_imp_mps: 1}
  # Restitution extremes and no friction.
  - {eps_n: [1.0, 0.05]}
  - {eps_n: 1.0, mu_s: 0}
  - {mu_s: 0}
  # A tiny pile: 10 + 1 particles.
  - {N_t: 10}
  # The largest time step the solver accepts: dt = tau / 5 (it refuses dt > tau / 5).
  - {steps_per_contact: 5}
