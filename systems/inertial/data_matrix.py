"""The 6 x 10 data matrix V(a, g, omega, alpha) of Eq. 3 and phi <-> SpatialInertia.

Conventions (the whole package uses them):
  * ``phi = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]`` in the sensor
    frame S; ``I`` is the inertia matrix about the S origin, its off-diagonal entries are
    the matrix entries (Drake's convention, ``I_xy = -integral(x y dm)``).
  * ``[f; tau] = V phi`` is the wrench the sensor exerts on the load (tool side), at the
    S origin and expressed in S (the F/T weld's ``F_CJc_Jc``).
  * ``a`` is the acceleration of the S origin in the world, ``g`` gravity, ``omega`` and
    ``alpha`` the angular velocity and acceleration of S; all expressed in S.  V depends
    on ``a - g`` only, which is exactly an accelerometer's proper acceleration.

Newton-Euler about the S origin: ``f = m (a - g) + (alpha x + omega x omega x) m c`` and
``tau = I alpha + omega x (I omega) + m c x (a - g)``.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import RotationalInertia, SpatialInertia


class DataMatrixInputError(ValueError):
    """A kinematic input of V is not a finite 3-vector."""


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix ``[v]x`` with ``[v]x u = v x u``."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def inertia_operator(w: np.ndarray) -> np.ndarray:
    """3 x 6 matrix L(w) with ``I w = L(w) [I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]``."""
    wx, wy, wz = w
    return np.array(
        [[wx, wy, wz, 0.0, 0.0, 0.0], [0.0, wx, 0.0, wy, wz, 0.0], [0.0, 0.0, wx, 0.0, wy, wz]]
    )


def _vec3(name: str, v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise DataMatrixInputError(f"{name} must be a finite 3-vector expressed in S, got {v!r}")
    return v


def data_matrix(a_S, g_S, omega_S, alpha_S) -> np.ndarray:
    """V(a, g, omega, alpha) of Eq. 3 (6 x 10); all arguments 3-vectors in S [SI]."""
    a = _vec3("a_S", a_S) - _vec3("g_S", g_S)
    return data_matrix_unchecked(a, _vec3("omega_S", omega_S), _vec3("alpha_S", alpha_S))


def data_matrix_unchecked(a, w, al) -> np.ndarray:
    """V from (a - g, omega, alpha) without argument checks (the 500 Hz path)."""
    V = np.zeros((6, 10))
    V[0:3, 0] = a
    V[0:3, 1:4] = skew(al) + skew(w) @ skew(w)
    V[3:6, 1:4] = -skew(a)
    V[3:6, 4:10] = inertia_operator(al) + skew(w) @ inertia_operator(w)
    return V


def data_matrix_from_proper(accel_S, omega_S, alpha_S) -> np.ndarray:
    """V from an accelerometer's proper acceleration ``a - g`` (no double-counted g)."""
    return data_matrix(accel_S, np.zeros(3), omega_S, alpha_S)


def inertia_matrix(phi: np.ndarray) -> np.ndarray:
    """The symmetric 3 x 3 inertia matrix about the S origin stored in phi."""
    _, _, _, _, ixx, ixy, ixz, iyy, iyz, izz = phi
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def phi_from_parts(m: float, p_SC: np.ndarray, I_SC_S: np.ndarray) -> np.ndarray:
    """phi of a body with mass m, COM p_SC and inertia I_SC_S about its COM (all in S)."""
    c = np.asarray(p_SC, dtype=float)
    I_S = np.asarray(I_SC_S, dtype=float) + m * (c @ c * np.eye(3) - np.outer(c, c))
    return np.array(
        [m, *(m * c), I_S[0, 0], I_S[0, 1], I_S[0, 2], I_S[1, 1], I_S[1, 2], I_S[2, 2]]
    )


def phi_from_spatial_inertia(M_SSo_S: SpatialInertia) -> np.ndarray:
    """phi of a Drake SpatialInertia about the S origin, expressed in S."""
    m = M_SSo_S.get_mass()
    c = M_SSo_S.get_com()
    I_S = M_SSo_S.CalcRotationalInertia().CopyToFullMatrix3()
    return np.array(
        [m, *(m * c), I_S[0, 0], I_S[0, 1], I_S[0, 2], I_S[1, 1], I_S[1, 2], I_S[2, 2]]
    )


def spatial_inertia_from_phi(phi: np.ndarray) -> SpatialInertia:
    """Drake SpatialInertia about the S origin (raises if phi is not physical)."""
    m = float(phi[0])
    c = np.asarray(phi[1:4]) / m
    I = inertia_matrix(phi) - m * (c @ c * np.eye(3) - np.outer(c, c))
    return SpatialInertia.MakeFromCentralInertia(
        m, c, RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
    )
