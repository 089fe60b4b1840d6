"""Candidates for an inner grasp's angle about the approach axis from the jaw constraint.

In an inner grasp the coupled jaws centre the hole on the jaw axis: the hole centre has
``x_G = 0``.  With the hole axis along z_G (the snapped pose) the COM then fixes the angle
up to a reflection: ``c_x + [Rz(theta) u]_x = 0`` with ``u`` the COM-to-hole vector of the
object (after the hypothesis' flip).  Both solutions are returned (the gripper geometry
decides between them: the other one puts the hole off the jaws); each is fused with the
inertia-based angle when they agree, weighted by the variances: the COM-based one from
the COM's x variance (``sigma_cx / |d [Rz u]_x / d theta|``), the inertia-based one by
the scaled unscented transform of the principal-axis angle over Sigma-phi.  Near
``sin = 0`` (object axis along the jaw axis) the COM says little and the inertia angle
dominates, and vice versa.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from systems.inertial.consistency import com_and_central_inertia
from systems.inertial.skld import UnscentedParams, scaled_unscented_transform


def _wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def _axis_angle_G(phi, R_GS, ref_dir_G) -> float:
    """Angle in the G x-y plane of the smallest-moment principal axis (sign near ref)."""
    _, I_C = com_and_central_inertia(phi)
    ev, R = np.linalg.eigh(0.5 * (I_C + I_C.T))
    e = R_GS @ R[:, 0]
    if e[:2] @ ref_dir_G[:2] < 0.0:
        e = -e
    return float(np.arctan2(e[1], e[0]))


def inner_angle_candidates(X_GO: RigidTransform, phi, Sigma_phi, X_GS: RigidTransform,
                           p_OC, hole_O, ut: UnscentedParams | None = None):
    """Both COM-constraint solutions for the hole ``hole_O`` centred on the jaw axis.

    Returns [(X_GO candidate, fused angle sigma [rad])] (empty if the COM is farther
    from the jaw plane than the hole): each candidate is fused with the inertia angle
    of ``X_GO`` when the two agree within 3 sigma, else it stands alone.
    """
    ut = ut or UnscentedParams()
    R = X_GO.rotation().matrix()
    flip = np.diag([1.0, 1.0, 1.0]) if R[2, 2] >= 0.0 else np.diag([1.0, -1.0, -1.0])
    x_dir = R[:, 0]
    theta_I = float(np.arctan2(x_dir[1], x_dir[0]))
    R_GS = X_GS.rotation().matrix()
    m = float(phi[0])
    p_GC = X_GS @ (np.asarray(phi[1:4]) / m)
    p_OC = np.asarray(p_OC, dtype=float)
    u = flip @ (np.asarray(hole_O, dtype=float) - p_OC)
    r, beta = float(np.hypot(u[0], u[1])), float(np.arctan2(u[1], u[0]))
    S = np.asarray(Sigma_phi, dtype=float)
    _, var_I = scaled_unscented_transform(
        lambda p: np.array([_wrap(_axis_angle_G(p, R_GS, x_dir) - theta_I)]), phi, S, ut)
    var_I = float(max(var_I[0, 0], 1e-12))
    if r < 1e-6 or abs(p_GC[0]) > r:
        return []
    sigma_cx = float(np.sqrt(max((R_GS @ S[1:4, 1:4] @ R_GS.T)[0, 0], 0.0))) / m
    out = []
    for sgn in (1.0, -1.0):
        theta_C = _wrap(-beta + sgn * np.arccos(-p_GC[0] / r))
        slope = abs(r * np.sin(theta_C + beta))
        var_C = (sigma_cx / max(slope, 1e-9)) ** 2 + 1e-12
        d = _wrap(theta_C - theta_I)
        if d * d < 9.0 * (var_I + var_C):
            theta = theta_I + d * var_I / (var_I + var_C)
            var = var_I * var_C / (var_I + var_C)
        else:
            theta, var = theta_C, var_C
        R_new = RotationMatrix.MakeZRotation(theta).matrix() @ flip
        out.append((RigidTransform(RotationMatrix(R_new), p_GC - R_new @ p_OC),
                    float(np.sqrt(var))))
    return out
