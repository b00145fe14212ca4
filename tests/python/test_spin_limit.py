"""scripts/spin_limit.py: the ellipsoid's potential coefficients and the Drucker-Prager friction angle against
closed forms (no solver runs)."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import SRC, main, need_module  # noqa: E402

need_module("numpy")
sys.path.insert(0, os.path.join(SRC, "scripts"))
import spin_limit  # noqa: E402


def test_potential_coefficients():
    # Sphere: A = 2/3 on every axis. Any ellipsoid: the three sum to 2. Tolerance: the script's quadrature
    # (200000 points on the mapped interval) measured 8e-9 on the sphere.
    for a in spin_limit.potential_coefficients(1.0, 1.0, 1.0):
        assert abs(a - 2.0 / 3.0) < 1e-6, a
    A = spin_limit.potential_coefficients(1.0, 0.8, 0.5)
    assert abs(sum(A) - 2.0) < 1e-6, A
    assert A[0] < A[1] < A[2]  # the shortest axis has the strongest pull
    # Oblate spheroid a = b = 1, c = 0.5 (eccentricity e): A_z = 2/e^2 (1 - sqrt(1-e^2) arcsin(e)/e) in the
    # normalisation with sum 2.
    e = math.sqrt(1.0 - 0.25)
    A_z = 2.0 / e**2 * (1.0 - math.sqrt(1.0 - e**2) * math.asin(e) / e)
    assert abs(spin_limit.potential_coefficients(1.0, 1.0, 0.5)[2] - A_z) < 1e-6


def test_friction_angle_sphere():
    # Sphere, stresses in units of pi G rho^2 a^2 / 5: sigma_x = sigma_y = Omega^2 - 4/3, sigma_z = -4/3, so
    # sqrt(J2) = Omega^2 / sqrt(3), -I1 = 4 - 2 Omega^2, and the limit spin at angle phi is
    # Omega^2 = 4 s / (1/sqrt(3) + 2 s), s = 2 sin(phi) / (sqrt(3) (3 - sin(phi))).
    for phi in (10.0, 25.0, 40.0):
        x = math.sin(math.radians(phi))
        s = 2.0 * x / (math.sqrt(3.0) * (3.0 - x))
        omega2 = 4.0 * s / (1.0 / math.sqrt(3.0) + 2.0 * s)
        assert abs(spin_limit.friction_angle_needed(omega2, 1.0, 1.0) - phi) < 1e-4
    # A sphere at rest is compressed equally on every axis: no shear, no friction needed.
    assert spin_limit.friction_angle_needed(0.0, 1.0, 1.0) < 1e-3
    # Faster spin needs more friction.
    assert spin_limit.friction_angle_needed(0.8, 1.0, 1.0) > spin_limit.friction_angle_needed(0.5, 1.0, 1.0)


if __name__ == "__main__":
    main([test_potential_coefficients, test_friction_angle_sphere])
