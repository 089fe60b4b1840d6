"""The gripper's own inertial parameters in the sensor frame S (paper Eq. 4)."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import SpatialInertia

from models.specs import GRIPPER, GripperSpec


class OpeningError(ValueError):
    """A jaw opening outside [GripperSpec.opening_min, GripperSpec.opening_max]."""


def gripper_spatial_inertia_S(opening: float, spec: GripperSpec = GRIPPER) -> SpatialInertia:
    """Spatial inertia of palm + both jaws about So, expressed in S, at a jaw ``opening``.

    Args:
        opening: distance between the inner jaw faces [m], within the spec's range.
        spec: gripper dimensions and masses (the model is generated from the same spec).
    Raises:
        OpeningError: if ``opening`` is not a finite number within the range.
    """
    o = float(opening)
    lo, hi = spec.opening_min, spec.opening_max
    if not np.isfinite(o) or o < lo - 1e-12 or o > hi + 1e-12:
        raise OpeningError(f"opening must be a jaw opening in [{lo}, {hi}] m, got {opening!r}")
    pz = spec.palm_size[2]
    jx, _, jz = spec.jaw_size
    M = SpatialInertia.SolidBoxWithMass(spec.palm_mass, *spec.palm_size)
    M_S = M.Shift(-np.array([0.0, 0.0, pz / 2]))  # about So: shift by p_BcmSo = -p_SoBcm
    for sign in (-1.0, 1.0):
        p_SJaw = np.array([sign * (o / 2 + jx / 2), 0.0, pz + jz / 2])
        jaw = SpatialInertia.SolidBoxWithMass(spec.jaw_mass, *spec.jaw_size).Shift(-p_SJaw)
        M_S += jaw
    return M_S


def gripper_inertial_parameters_S(opening: float, spec: GripperSpec = GRIPPER) -> np.ndarray:
    """phi = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz] about So, in S
    (paper Eq. 2 ordering), for the gripper at ``opening`` [m]."""
    M = gripper_spatial_inertia_S(opening, spec)
    m = M.get_mass()
    mc = m * M.get_com()
    I = M.CalcRotationalInertia().CopyToFullMatrix3()
    return np.array([m, *mc, I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]])
