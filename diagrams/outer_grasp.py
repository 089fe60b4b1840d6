"""The gripper the cell plans its outer grasps with: the real jaws plus a safety margin.

Algorithm 1 checks the open jaws' footprints exactly: the 12 x 14 mm jaw rectangles at
the full opening must reach the approach depth with nothing under them, and the object
must fit between them.  The real jaws come down where the arm puts them, not where the
image says: the Kinect's depth noise and pixel size (~1.9 mm at 1.1 m), the segmentation
of a part's edges and the arm's tracking error each shift them by a millimetre or two.
An exact check then lets the jaws land on a neighbour's edge that lay just outside the
14 mm strip, or on the object's own edge when it is nearly as wide as the opening
(unknown-objects campaign of session 3: all 7 collisions on approach were a jaw on a
part ~1 mm outside the checked footprint, or an object 58-66 mm wide for a 65 mm
opening).

``planning_gripper`` returns the spec the planner is given: each jaw widened by
``margin_y`` on both sides along G_y and by ``margin_x`` inwards along G_x (the opening
narrowed by 2 ``margin_x``, the jaw's outer face kept).  The planned footprints then
contain the real ones with the margin on every side that faces the object or a
neighbour along the jaw, the widest object accepted is ``opening_max - 2 margin_x``, and
the correlation kernel K'_G is built for the same jaws.  The gripper in the simulation
is unchanged.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from models.specs import GripperSpec


class OuterGraspMarginError(ValueError):
    """A planning margin is negative, not finite, or leaves no opening."""


@dataclass(frozen=True)
class OuterGraspMargins:
    # 0: the exact jaws (main's planning).  3 mm / 3 mm removed 6 of the 7 collisions of
    # the targeted seeds but did not raise the 30-trial success and made a lone piston
    # rod (tests/campaign/test_runner_faults.py, seed 0) slip in the transfer: opt-in only
    margin_x: float = 0.0  # (assumed) jaw inner face moved inwards along G_x [m]
    margin_y: float = 0.0  # (assumed) jaw widened on both sides along G_y [m]

    def validate(self, spec: GripperSpec) -> None:
        for name in ("margin_x", "margin_y"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise OuterGraspMarginError(f"{name} must be a finite number >= 0 [m], "
                                            f"got {v!r}")
        if spec.opening_max - 2.0 * self.margin_x <= spec.opening_min:
            raise OuterGraspMarginError(
                f"margin_x = {self.margin_x} m leaves an opening of "
                f"{spec.opening_max - 2.0 * self.margin_x:.4f} m, not above the minimum "
                f"opening {spec.opening_min} m")


DEFAULT_MARGINS = OuterGraspMargins()

# The cell's outer grasps (unknown objects) are planned with PlannerParams.max_lever = this:
# a pose whose lever (G to the centroid of the object's visible top along the jaws' G_y)
# exceeds it is evaluated again at the centroid (PlannerParams.recentre), else rejected and
# the next maximum of C is tried.  The matched filter's first
# maxima on a long part lie at its ends (the synthetic 240 mm bar of
# tests/planner/test_lever.py: ~90 mm from its centre); there the part's weight turns it
# in the jaws about the closing axis, which only the pads' torsional friction resists
# (a piston rod held with its big bore 100 mm from G swung to hanging in the depart and fell
# in the transfer: results/session14/held_seed28.log).  Unknown objects, the same 140
# seeds: 97.8 % of 279 attempts with it, 95.8 % of 285 without (results/session14).
# CellOptions.max_lever.
MAX_LEVER = 0.04  # (assumed) [m]


def max_lever_from_mm(mm: float) -> float | None:
    """CellOptions.max_lever [m] from the command lines' MM (0: None, no check)."""
    return 1e-3 * mm or None


def planning_gripper(spec: GripperSpec, margins: OuterGraspMargins | None = None
                     ) -> GripperSpec:
    """``spec`` with the jaws enlarged by the planning margins (module docstring)."""
    m = DEFAULT_MARGINS if margins is None else margins
    m.validate(spec)
    jx, jy, jz = spec.jaw_size
    return dataclasses.replace(spec, opening_max=spec.opening_max - 2.0 * m.margin_x,
                               jaw_size=(jx + m.margin_x, jy + 2.0 * m.margin_y, jz))


@dataclass(frozen=True)
class OuterMotion:
    """How the arm moves a part held by an outer grasp (friction on two 12 x 14 mm pads).

    The defaults are the cell's default primitives (0.7 of the RX60's limits for the
    transfer, 0.8 along the lines, the depart left at 0.5 m/s).  Measured on the
    unknown-objects campaign, seeds 0-21 (results/u2/README.md): a gentler set (0.4,
    0.25 m/s, 0.5) did not reduce the slips and raised the failures from 7 of 61 attempts
    to 11 of 53 (toys: 4 failures where main had none), so it is not the default; the
    values stay here to be tuned per cell."""

    transfer_limit_scale: float = 0.7  # share of the RX60's v, a, j in the transfer [-]
    depart_speed: float = 0.5  # G's speed up at the top of the depart [m/s]
    blend_share: float = 0.8  # share of the line limits (approach, depart) [-]


DEFAULT_MOTION = OuterMotion()


def outer_primitive_config(motion: OuterMotion | None = None):
    """The PrimitiveConfig of the outer-grasp cycle (``OuterMotion``'s values)."""
    from systems.motion.primitives import PrimitiveConfig

    m = DEFAULT_MOTION if motion is None else motion
    return PrimitiveConfig(transfer_limit_scale=m.transfer_limit_scale,
                           depart_speed=m.depart_speed, blend_share=m.blend_share)
