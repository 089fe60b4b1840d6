"""RX60 forward kinematics as pure numpy functions, with the tool chain F -> S -> G.

Conventions (``models/specs.py``): q = 0 stands straight up; J1 about +z at the base,
J2 at height ``d1`` about +y, upper arm ``a2`` along z to J3 (about +y), shoulder offset
``d3`` along +y (the J2/J3 axis direction), forearm ``d4`` along z to the wrist centre,
J4 about the forearm (z), J5 about y, J6 about z, flange F ``d6`` beyond the wrist centre.
Sensor frame S is ``FT_SENSOR.thickness`` along z_F, gripper frame G is ``GRIPPER.p_SG``
from S; all three tool frames are parallel.  Poses are 4x4 homogeneous matrices (X_AB)
so that the hot loops stay in numpy; ``to_rigid_transform`` converts for Drake.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import FT_SENSOR, GRIPPER, RX60, RX60Spec


def rot_y(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def make_pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = p
    return X


def invert_pose(X: np.ndarray) -> np.ndarray:
    R = X[:3, :3]
    return make_pose(R.T, -R.T @ X[:3, 3])


def to_rigid_transform(X: np.ndarray) -> RigidTransform:
    return RigidTransform(RotationMatrix(X[:3, :3]), X[:3, 3])


def from_rigid_transform(X: RigidTransform) -> np.ndarray:
    return X.GetAsMatrix4()


def X_FS(ft_thickness: float = FT_SENSOR.thickness) -> np.ndarray:
    """Sensor frame S in the flange frame F."""
    return make_pose(np.eye(3), np.array([0.0, 0.0, ft_thickness]))


def X_FG(ft_thickness: float = FT_SENSOR.thickness, p_SG: np.ndarray | None = None) -> np.ndarray:
    """Gripper frame G in the flange frame F (F, S, G are parallel)."""
    p = GRIPPER.p_SG if p_SG is None else np.asarray(p_SG, dtype=float)
    return make_pose(np.eye(3), np.array([0.0, 0.0, ft_thickness]) + p)


def wrist_center(q: np.ndarray, spec: RX60Spec = RX60) -> np.ndarray:
    """p_W_wc: position of the wrist centre (J4/J5/J6 axes' intersection) [m]."""
    q1, q2, q3 = q[0], q[1], q[2]
    x1 = spec.a2 * np.sin(q2) + spec.d4 * np.sin(q2 + q3)
    z1 = spec.d1 + spec.a2 * np.cos(q2) + spec.d4 * np.cos(q2 + q3)
    c1, s1 = np.cos(q1), np.sin(q1)
    return np.array([c1 * x1 - s1 * spec.d3, s1 * x1 + c1 * spec.d3, z1])


def R_W3(q: np.ndarray) -> np.ndarray:
    """Orientation of the forearm (link 3) frame in W."""
    return rot_z(q[0]) @ rot_y(q[1] + q[2])


def R_36(q: np.ndarray) -> np.ndarray:
    """Wrist rotation Rz(q4) Ry(q5) Rz(q6)."""
    return rot_z(q[3]) @ rot_y(q[4]) @ rot_z(q[5])


def fk_flange(q: np.ndarray, spec: RX60Spec = RX60) -> np.ndarray:
    """X_WF (4x4) of the flange at joint angles q (6,) [rad]."""
    q = np.asarray(q, dtype=float)
    R = R_W3(q) @ R_36(q)
    p = wrist_center(q, spec) + spec.d6 * R[:, 2]
    return make_pose(R, p)


def fk_sensor(q: np.ndarray, spec: RX60Spec = RX60) -> np.ndarray:
    """X_WS (4x4) of the F/T sensor frame."""
    return fk_flange(q, spec) @ X_FS()


def fk_gripper(q: np.ndarray, spec: RX60Spec = RX60) -> np.ndarray:
    """X_WG (4x4) of the gripper frame (jaw-tip centre)."""
    return fk_flange(q, spec) @ X_FG()


def pose_error(X_a: np.ndarray, X_b: np.ndarray) -> tuple[float, float]:
    """(position error [m], rotation angle error [rad]) between two poses."""
    dp = float(np.linalg.norm(X_a[:3, 3] - X_b[:3, 3]))
    R = X_a[:3, :3].T @ X_b[:3, :3]
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    s = np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2.0
    return dp, float(np.arctan2(s, c))


def joint_axes_W(q: np.ndarray) -> np.ndarray:
    """(6, 3): the unit axes of J1..J6 expressed in W at configuration q."""
    e_y, e_z = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    R1 = rot_z(q[0])
    R3 = R_W3(q)
    R4 = R3 @ rot_z(q[3])
    R5 = R4 @ rot_y(q[4])
    return np.array([e_z, R1 @ e_y, R1 @ e_y, R3 @ e_z, R4 @ e_y, R5 @ e_z])


def sensor_kinematics(q, v, a, g_W=(0.0, 0.0, -9.81), h: float = 1e-4):
    """(a_S, g_S, w_S, alpha_S) of the sensor frame S, all expressed in S.

    a_S is the acceleration of the S origin in W; w_S, alpha_S the angular velocity and
    acceleration of S.  Angular terms are analytic (joint axes); the linear acceleration
    is the central second difference of p_WS along q(t +- h) = q +- h v + h^2/2 a (the
    odd jerk terms cancel, so it is second-order accurate).
    """
    q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
    z = joint_axes_W(q)
    w_W = z.T @ v
    alpha_W = z.T @ a
    w_prev = np.zeros(3)
    for i in range(6):
        alpha_W += np.cross(w_prev, z[i]) * v[i]
        w_prev = w_prev + z[i] * v[i]
    X_WS = fk_sensor(q)
    p_plus = fk_sensor(q + h * v + 0.5 * h * h * a)[:3, 3]
    p_minus = fk_sensor(q - h * v + 0.5 * h * h * a)[:3, 3]
    a_W = (p_plus - 2.0 * X_WS[:3, 3] + p_minus) / (h * h)
    R_SW = X_WS[:3, :3].T
    return R_SW @ a_W, R_SW @ np.asarray(g_W, dtype=float), R_SW @ w_W, R_SW @ alpha_W
