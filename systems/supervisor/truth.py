"""Ground truth for the supervisor's log, and the camera-view test of the arm.

``PlantTruth`` reads the plant's body poses lazily (only when the log needs them, at a few
phase transitions per cycle); nothing in it feeds back into control.  ``arm_in_view`` says
whether any part of the arm is inside the Kinect's view cone of the bin: the next image may
be taken only when it is not (paper Fig. 6).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from pydrake.math import RigidTransform

from models.bins import bin_interior_bounds, inside_box
from models.specs import LAYOUT, RX60
from systems.motion.kinematics import fk_gripper, wrist_center

GRASP_RADIUS = 0.15  # the part nearest G within this counts as held (rod: ~0.09 m) [m]
# The part lifted with the gripper: it rose by at least this fraction of G's rise [-]
# (a rod held loosely near one end pivots in the jaws: seed 0 of the unknown-objects
# campaign, attempt 2, rose 0.052 m of G's 0.12 m and was thrown out in the transfer)
HELD_RISE_FRACTION = 0.2
# ... and by at most this fraction: a part hanging in the jaws cannot rise further than G
# (it swings down, not up, and the pads' compliance is millimetres), while a neighbour the
# depart flings up does (bin-picking campaign, seed 0, on session 7's AMD machine: two
# rods ended the 0.12 m depart 155 and 188 mm high, and the one flung higher would be
# taken for the held one; the log and the feeder's placement check would follow it).
# (assumed) [-]
HELD_RISE_MAX = 1.15
# A part carried along with the held one (hooked on it or lifted in the same jaws): it
# moved with G through the transfer by at least this fraction of G's displacement [-]
# (the transfer is about 0.8 m long, a part left in the bin moves millimetres)
CARRIED_FRACTION = 0.5


def _moved_fractions(before: dict[str, np.ndarray], after: dict[str, np.ndarray],
                     dp_WG: np.ndarray) -> dict[str, float]:
    """Each part's displacement between two snapshots of the part origins, along the
    gripper's ``dp_WG`` [m], as a fraction of it; {} if the gripper did not move."""
    d = np.asarray(dp_WG, dtype=float)
    n2 = float(d @ d)
    if n2 < 1e-6:
        return {}
    return {name: float((after[name] - p0) @ d) / n2 for name, p0 in before.items()
            if name in after}


def held_part(before: dict[str, np.ndarray], after: dict[str, np.ndarray],
              dp_WG: np.ndarray) -> str:
    """The part that moved with the gripper between two snapshots of the part origins
    (``before`` at the grasp, ``after`` once the gripper moved by ``dp_WG`` [m]): the one
    whose displacement along ``dp_WG`` is largest, at least ``HELD_RISE_FRACTION`` and at
    most ``HELD_RISE_MAX`` of it; "" if none.  The part whose origin is nearest G is not
    always the one held: a piston rod's origin is its big-bore centre, and the jaws may
    close on the small end of one rod while another rod's bore lies closer to G."""
    best, best_f = "", HELD_RISE_FRACTION
    for name, f in _moved_fractions(before, after, dp_WG).items():
        if best_f < f <= HELD_RISE_MAX:
            best, best_f = name, f
    return best


def carried_parts(before: dict[str, np.ndarray], after: dict[str, np.ndarray],
                  dp_WG: np.ndarray) -> list[str]:
    """Every part that moved with the gripper between two snapshots (as ``held_part``):
    displaced along ``dp_WG`` by ``CARRIED_FRACTION`` .. ``HELD_RISE_MAX`` of it, the one
    that moved most first; [] if G did not move."""
    moved = _moved_fractions(before, after, dp_WG)
    return sorted((name for name, f in moved.items()
                   if CARRIED_FRACTION <= f <= HELD_RISE_MAX),
                  key=lambda name: (-moved[name], name))


class PlantTruth:
    """Body poses of the parts and of the gripper frame G, from the plant's output."""

    def __init__(self, part_bodies: dict[str, int], gripper_body: int, X_BG: RigidTransform):
        self._parts = dict(part_bodies)
        self._gripper_body = int(gripper_body)
        self._X_BG = X_BG
        self._poses: Callable[[], Sequence[RigidTransform]] | None = None
        self._bin = bin_interior_bounds(LAYOUT)

    def bind(self, poses: Callable[[], Sequence[RigidTransform]]) -> None:
        self._poses = poses

    def _X_W(self, body: int) -> RigidTransform:
        return self._poses()[body]

    def X_WG(self) -> np.ndarray:
        return (self._X_W(self._gripper_body) @ self._X_BG).GetAsMatrix4()

    def X_WO(self, part: str) -> np.ndarray:
        return self._X_W(self._parts[part]).GetAsMatrix4()

    def X_GO(self, part: str) -> np.ndarray:
        X_WG = self._X_W(self._gripper_body) @ self._X_BG
        return (X_WG.inverse() @ self._X_W(self._parts[part])).GetAsMatrix4()

    def part_in_gripper(self) -> str:
        p_WG = self.X_WG()[:3, 3]
        best, best_d = "", GRASP_RADIUS
        for name, body in self._parts.items():
            d = float(np.linalg.norm(self._X_W(body).translation() - p_WG))
            if d < best_d:
                best, best_d = name, d
        return best

    def part_positions(self) -> dict[str, np.ndarray]:
        """Every part's frame origin in W [m]."""
        return {name: np.array(self._X_W(b).translation()) for name, b in self._parts.items()}

    def parts_in_bin(self) -> int:
        lo, hi = self._bin
        return sum(1 for b in self._parts.values()
                   if inside_box(self._X_W(b).translation(), (lo, hi + [0, 0, 0.3])))


def _arm_points(q: np.ndarray) -> list[np.ndarray]:
    """Points along the arm's centre line: shoulder, elbow, wrist centre, tool."""
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    shoulder = np.array([0.0, 0.0, RX60.d1])
    up = np.array([c1 * math.sin(q[1]), s1 * math.sin(q[1]), math.cos(q[1])])
    side = np.array([-s1, c1, 0.0]) * RX60.d3
    elbow = shoulder + RX60.a2 * up + side
    wrist = wrist_center(q)
    tool = fk_gripper(q)[:3, 3]
    pts = [shoulder, elbow, wrist, tool]
    for a, b in ((shoulder, elbow), (elbow, wrist), (wrist, tool)):
        pts += [a + f * (b - a) for f in (0.25, 0.5, 0.75)]
    return pts


def arm_in_view(q: np.ndarray, margin: float = 0.06) -> bool:
    """True if the arm (inflated by ``margin`` [m]) occludes the camera's view of the bin:
    a point of the arm projects, along the ray from the camera, into the bin's interior."""
    p_WC = LAYOUT.p_WC
    z_floor = LAYOUT.bin_floor_top_z
    lo, hi = bin_interior_bounds(LAYOUT)
    for p in _arm_points(np.asarray(q, dtype=float)):
        if p[2] >= p_WC[2] - 1e-6:
            continue
        s = (p_WC[2] - z_floor) / (p_WC[2] - p[2])
        p_floor = p_WC + s * (p - p_WC)
        if np.all(p_floor[:2] > lo[:2] - margin * s) and np.all(p_floor[:2] < hi[:2] + margin * s):
            return True
    return False


MARKER_CLEARANCE = 0.1  # arm centre-line points this close to a marker's ray occlude it [m]


def arm_occludes_markers(q: np.ndarray, clearance: float = MARKER_CLEARANCE) -> bool:
    """True if a point of the arm's centre line (``_arm_points``) lies within ``clearance``
    [m] of the ray from the camera to a calibration marker (``LAYOUT.markers``): the
    marker depth correction would lose that marker (the links are ~0.1 m thick)."""
    p_WC = LAYOUT.p_WC
    for p in _arm_points(np.asarray(q, dtype=float)):
        for m in LAYOUT.markers:
            d = np.asarray(m, dtype=float) - p_WC
            s = float(np.clip((p - p_WC) @ d / (d @ d), 0.0, 1.0))
            if np.linalg.norm(p - (p_WC + s * d)) < clearance:
                return True
    return False
