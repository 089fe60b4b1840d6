"""InertialPose: the grasp pose G_P_O, the hypothesis set and a confidence from phi-hat.

Evaluated on demand (when the supervisor reads it, e.g. at the switch), because the
geometric disambiguation costs milliseconds.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem, ValueProducer

from models.specs import GRIPPER, GripperSpec
from systems.inertial.consistency import EstimateStatus
from systems.inertial.pose import (
    DisambiguationParams,
    GraspGeometry,
    GraspType,
    ObjectModel,
    PoseResult,
    PoseStatus,
    estimate_grasp_pose,
)


class InertialPose(LeafSystem):
    """
    .. pydrake_system::

        name: InertialPose
        input_ports:
        - phi
        - Sigma_phi (optional)
        - status
        - jaw_opening
        - clue_points_G (optional)
        output_ports:
        - X_GO
        - pose_result
        - confidence

    Args:
        model: the object's principal frame and solid points (see ObjectModel).
        grasp_type: INNER or OUTER.
        X_SG: the gripper frame in the sensor frame.
        gripper: gripper dimensions; jaw_contact_width: y extent of the jaw tips [m].
        params: disambiguation tolerances.

    ``phi`` (10), ``Sigma_phi`` (100, optional: enables the inner-grasp angle refinement)
    and ``status`` (1) from the estimator, ``jaw_opening`` (1) [m];
    ``clue_points_G`` (abstract (K, 2) array, optional) object pixels near the grasp in
    the gripper's x-y plane [m].  ``X_GO`` (RigidTransform), ``pose_result``
    (PoseResult: status, hypotheses, costs, confidence), ``confidence`` (1).  A status
    other than CONSISTENT gives PoseStatus.INVALID_INPUT and confidence 0.
    """

    def __init__(self, model: ObjectModel, grasp_type: GraspType,
                 X_SG: RigidTransform | None = None, gripper: GripperSpec = GRIPPER,
                 jaw_contact_width: float | None = None,
                 params: DisambiguationParams | None = None):
        super().__init__()
        self._model = model
        self._type = GraspType(grasp_type)
        self._X_SG = X_SG if X_SG is not None else RigidTransform(gripper.p_SG)
        self._gripper = gripper
        self._w = jaw_contact_width
        self._params = params if params is not None else DisambiguationParams()
        self.phi_input = self.DeclareVectorInputPort("phi", 10)
        self.Sigma_input = self.DeclareVectorInputPort("Sigma_phi", 100)
        self.status_input = self.DeclareVectorInputPort("status", 1)
        self.jaw_opening_input = self.DeclareVectorInputPort("jaw_opening", 1)
        # optional: the jaws' insertion depth beyond the planned surface [m] (NaN: unknown)
        self.jaw_insertion_input = self.DeclareVectorInputPort("jaw_insertion", 1)
        self.clue_input = self.DeclareAbstractInputPort(
            "clue_points_G", AbstractValue.Make(np.zeros((0, 2))))
        self._cache = self.DeclareCacheEntry(
            "pose", ValueProducer(allocate=lambda: AbstractValue.Make(self._invalid()),
                                  calc=self._calc),
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self.X_GO_output = self.DeclareAbstractOutputPort(
            "X_GO", lambda: AbstractValue.Make(RigidTransform()),
            lambda c, o: o.set_value(self.result(c).X_GO))
        self.pose_result_output = self.DeclareAbstractOutputPort(
            "pose_result", lambda: AbstractValue.Make(self._invalid()),
            lambda c, o: o.set_value(self.result(c)))
        self.confidence_output = self.DeclareVectorOutputPort(
            "confidence", 1, lambda c, o: o.SetFromVector([self.result(c).confidence]))

    def result(self, context) -> PoseResult:
        return self._cache.Eval(context)

    @staticmethod
    def _invalid() -> PoseResult:
        return PoseResult(PoseStatus.INVALID_INPUT, RigidTransform(), (), np.full(4, np.inf),
                          -1, 0.0)

    def _calc(self, context, value):
        status = int(round(self.status_input.Eval(context)[0]))
        if status != EstimateStatus.CONSISTENT:
            value.set_value(self._invalid())
            return
        opening = float(np.clip(self.jaw_opening_input.Eval(context)[0],
                                self._gripper.opening_min, self._gripper.opening_max))
        geo = GraspGeometry(opening, self._type, self._gripper, self._w)
        clue = None
        if self.clue_input.HasValue(context):
            clue = self.clue_input.Eval(context)
            clue = clue if len(clue) else None
        Sigma = (self.Sigma_input.Eval(context).reshape(10, 10)
                 if self.Sigma_input.HasValue(context) else None)
        insertion = (float(self.jaw_insertion_input.Eval(context)[0])
                     if self.jaw_insertion_input.HasValue(context) else None)
        value.set_value(estimate_grasp_pose(self.phi_input.Eval(context), self._model, geo,
                                            self._X_SG, clue, self._params, Sigma, insertion))
