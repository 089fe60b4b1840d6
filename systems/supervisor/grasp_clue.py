"""GraspClue: the depth-image clue of the grasp-pose disambiguation, latched per approach.

At the start of each approach (the supervisor's ``grasp_plan`` counter changes) the depth
image is still the one the grasp was planned on: the supervisor's vision lane takes the
next image only once the part is out of the bin.  GraspClue then back-projects the object
pixels around the planned grasp into the gripper's x-y plane
(``systems.inertial.clue.grasp_clue_points``) and holds them until the next approach, so
InertialPose (evaluated during the transfer, when a newer image may already be in) sees
the pile as it was when the part was grasped.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageDepth32F

from systems.inertial.clue import grasp_clue_points
from systems.planner.types import CameraIntrinsics
from systems.supervisor.state import GraspPlan


class GraspClue(LeafSystem):
    """
    .. pydrake_system::

        name: GraspClue
        input_ports:
        - depth_image
        - X_WC
        - grasp_plan
        output_ports:
        - clue_points_G

    ``depth_image`` (ImageDepth32F [m], NaN = no data: the planner's depth input),
    ``X_WC`` (RigidTransform: the camera pose), ``grasp_plan`` (GraspPlan: the supervisor's
    planned X_WG at the grasp and its approach counter).  ``clue_points_G`` (abstract
    (K, 2) array [m]): the latched clue, (0, 2) before the first approach.

    Args:
        intrinsics: the camera's pinhole intrinsics.
        period: how often the approach counter is checked [s].
        radius, min_height, floor_z, max_points: see ``grasp_clue_points``.
    """

    def __init__(self, intrinsics: CameraIntrinsics, period: float = 0.002,
                 radius: float = 0.15, min_height: float = 0.005,
                 floor_z: float | None = None, max_points: int = 400):
        super().__init__()
        if not isinstance(intrinsics, CameraIntrinsics):
            raise TypeError(f"intrinsics must be a CameraIntrinsics, got "
                            f"{type(intrinsics).__name__}")
        if not (isinstance(period, int | float) and np.isfinite(period) and period > 0.0):
            raise ValueError(f"period must be a finite number > 0 [s], got {period!r}")
        self._intr = intrinsics
        self._kw = dict(radius=radius, min_height=min_height, floor_z=floor_z,
                        max_points=max_points)
        self.depth_input = self.DeclareAbstractInputPort(
            "depth_image", AbstractValue.Make(ImageDepth32F(intrinsics.width,
                                                            intrinsics.height)))
        self.X_WC_input = self.DeclareAbstractInputPort(
            "X_WC", AbstractValue.Make(RigidTransform()))
        self.plan_input = self.DeclareAbstractInputPort(
            "grasp_plan", AbstractValue.Make(GraspPlan()))
        # (approach counter seen, clue points)
        self._latch = self.DeclareAbstractState(AbstractValue.Make((0, np.zeros((0, 2)))))
        self.clue_output = self.DeclareAbstractOutputPort(
            "clue_points_G", lambda: AbstractValue.Make(np.zeros((0, 2))),
            lambda c, o: o.set_value(self.latched(c)[1]),
            {self.abstract_state_ticket(self._latch)})
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)

    def latched(self, context) -> tuple[int, np.ndarray]:
        """(the approach counter the clue belongs to, the (K, 2) clue points in G [m])."""
        return context.get_abstract_state(self._latch).get_value()

    def _update(self, context, state):
        seen, _ = self.latched(context)
        plan = self.plan_input.Eval(context)
        if plan.seq == seen:
            return
        pts = np.zeros((0, 2))
        if plan.X_WG is not None:
            pts = grasp_clue_points(self.depth_input.Eval(context), self._intr,
                                    self.X_WC_input.Eval(context), plan.X_WG, **self._kw)
        state.get_mutable_abstract_state(self._latch).set_value((int(plan.seq), pts))
