"""Shared helpers of the inertial tests: random physical bodies and random motions."""

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import GRIPPER
from systems.inertial.data_matrix import phi_from_parts

X_SG = RigidTransform(GRIPPER.p_SG)  # the gripper frame G in the F/T sensor frame S
# a tight estimate covariance of phi (m, m c, inertia): the pose fits' tests
TIGHT_SIGMA_PHI = np.diag(np.array([1e-3] + [1e-5] * 3 + [1e-6] * 6) ** 2)


def random_rotation(rng) -> np.ndarray:
    return (RotationMatrix.MakeFromOneVector(rng.normal(size=3), 2).matrix()
            @ RotationMatrix.MakeZRotation(rng.uniform(-np.pi, np.pi)).matrix())


def random_phi(rng, mass_range=(0.1, 2.0), com_scale=0.1) -> np.ndarray:
    """A physical phi: random mass, COM and central inertia (triangle inequality holds)."""
    m = rng.uniform(*mass_range)
    # principal moments from a box of random size: always physical
    size = rng.uniform(0.02, 0.2, size=3)
    x, y, z = size
    I_p = m / 12.0 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])
    R = random_rotation(rng)
    return phi_from_parts(m, rng.normal(scale=com_scale, size=3), R @ np.diag(I_p) @ R.T)


def random_motion(rng, scale=3.0):
    """(a_S, g_S, omega_S, alpha_S) of a random motion."""
    g = random_rotation(rng) @ np.array([0.0, 0.0, -9.81])
    return (rng.normal(scale=scale, size=3), g, rng.normal(scale=scale, size=3),
            rng.normal(scale=5 * scale, size=3))


def rod_phi_S(X_SO):
    """phi (in S) of the piston rod held with its object frame O at X_SO."""
    from systems.inertial.reference import rod_mass_properties

    mp = rod_mass_properties()
    R = X_SO.rotation().matrix()
    return phi_from_parts(mp.mass, X_SO @ mp.p_OC, R @ mp.I_C_O @ R.T)
