# Head-on equatorial impact on a non-spinning target (METHOD 5 and 7): the study's first group at 9 m/s.
# Keys and ranges: docs/scene.md. Override any key with `--set key=value`.

b: 0             # sin(theta) at first contact: 0 is head-on
delta_deg: 90    # projectile approaches in the target's equatorial plane, from +x
P_spin_h: inf    # target spin period in hours; inf = no spin
v_imp_mps: 9     # relative speed at first contact, m/s

N_t: 1000        # target particles (the study used 10000); N_p defaults to N_t / 10
