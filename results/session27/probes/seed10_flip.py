"""Session 27 probe: the place line of bin picking seed 10 with the jaw ring meshes (the
variant tried in session 26, tag session26-jaw-ring-meshes), built from its first knot
(J6 0.603 rad from its -270 deg limit, 60 mm straight down) with each knot's IK as a
target's (wrist room preferred, as line_path did before session 27) and as a line's (the
nearest solution). Prints the knots' J4..J6 and the path's speed limit.

    python results/session27/probes/seed10_flip.py
"""

import numpy as np

from systems.motion.ik import solve_ik_gripper
from systems.motion.kinematics import fk_gripper
from systems.motion.path import path_limits
from systems.motion.primitives import _LIMITS, PrimitiveConfig

Q0 = np.array([1.373725, 0.794702, 1.448331, 0.186702, 1.073697, -4.108683])


def knots(wrist_room: bool):
    X0 = fk_gripper(Q0)
    ls = np.linspace(0.0, 0.06, 7)
    qs, dqs, q = [], [], Q0
    for s in ls:
        X = X0.copy()
        X[2, 3] -= s
        q = solve_ik_gripper(X, q, wrist_room=wrist_room).q
        Xa, Xb = X.copy(), X.copy()
        Xa[2, 3] += 1e-4
        Xb[2, 3] -= 1e-4
        qa = solve_ik_gripper(Xa, q, wrist_room=False).q
        qb = solve_ik_gripper(Xb, q, wrist_room=False).q
        qs.append(q)
        dqs.append((qb - qa) / 2e-4)
    return ls, np.array(qs), np.array(dqs)


if __name__ == "__main__":
    share = PrimitiveConfig().blend_share
    for wrist_room in (True, False):
        ls, qs, dqs = knots(wrist_room)
        v_l = path_limits(ls, qs, dqs, _LIMITS.v_max, _LIMITS.a_max, _LIMITS.j_max, share)[0]
        name = "wrist room preferred (before)" if wrist_room else "nearest solution (now)"
        print(f"{name}: path speed limit {1e3 * v_l:.1f} mm/s; J4..J6 at the knots [rad]:")
        for l, q in zip(ls, qs):
            print(f"  {1e3 * l:4.0f} mm  {np.round(q[3:], 3)}")
