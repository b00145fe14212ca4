# A very small scene for tests of the sweep: seconds to run, not physics.
# Keys and ranges: docs/scene.md.

N_t: 50          # target particles
N_p: 5           # projectile particles
v_imp_mps: 9     # relative speed at first contact, m/s
t_end_tdyn: 0.3  # stop after 0.3 dynamical times (the study ran ~3)
