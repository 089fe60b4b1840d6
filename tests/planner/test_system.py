"""GripperPosePlanner: ports, on-demand planning latched on the request input, timing,
no exception for bad images, typed constructor errors."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.sensors import ImageDepth32F

from systems.planner import PlannerParams, PlannerTypeError, PlanStatus
from systems.planner.planner_system import GripperPosePlanner
from systems.planner.synthetic import Box, render
from tests.planner.helpers import Z_FLOOR


def _image(intrinsics, shapes):
    image = ImageDepth32F(intrinsics.width, intrinsics.height)
    image.mutable_data[:, :, 0] = render(shapes, intrinsics, Z_FLOOR)
    return image


BOX = Box(0.02, -0.01, 0.03, 0.06, 0.3, Z_FLOOR - 0.04, Z_FLOOR)


def test_ports_and_forced_plan(intrinsics, X_WC):
    planner = GripperPosePlanner(intrinsics)
    assert planner.get_input_port(0).get_name() == "depth_image"
    assert [planner.get_output_port(i).get_name() for i in range(3)] == [
        "best_pose", "hypotheses", "debug"]
    context = planner.CreateDefaultContext()
    planner.get_depth_image_input_port().FixValue(context, _image(intrinsics, [BOX]))
    best = planner.get_best_pose_output_port().Eval(context)
    assert best.status is PlanStatus.NOT_REQUESTED and best.pose is None
    planner.ExecuteForcedEvents(context)  # request port unconnected: plan now
    best = planner.get_best_pose_output_port().Eval(context)
    assert best.status is PlanStatus.FOUND and best.request_seq == 1
    assert best.total_s > 0 and best.total_s >= best.correlation_s
    # Unconnected X_WC: the cell's Kinect pose from the specs.
    np.testing.assert_allclose(best.pose.X_WG.translation(),
                               X_WC.multiply(best.pose.p_CG), atol=1e-12)
    hyps = planner.get_hypotheses_output_port().Eval(context)
    assert hyps and hyps[0].verdict.value == "accepted"
    debug = planner.get_debug_output_port().Eval(context)
    assert debug.correlation.ndim == 2 and debug.patches
    assert planner.latest_result(context).best is best.pose


def test_X_WC_input_is_used(intrinsics):
    planner = GripperPosePlanner(intrinsics)
    context = planner.CreateDefaultContext()
    planner.get_depth_image_input_port().FixValue(context, _image(intrinsics, [BOX]))
    X_WC = RigidTransform(RotationMatrix.MakeZRotation(0.3) @ RotationMatrix.MakeXRotation(math.pi),
                          [1.0, 2.0, 3.0])
    planner.get_X_WC_input_port().FixValue(context, X_WC)
    planner.ExecuteForcedEvents(context)
    pose = planner.get_best_pose_output_port().Eval(context).pose
    assert pose.X_WG.IsNearlyEqualTo(X_WC @ RigidTransform(RotationMatrix.MakeZRotation(pose.phi),
                                                           pose.p_CG), 1e-12)


class _CountingDepth(LeafSystem):
    """Test source: a fixed depth image; counts how often its output is computed."""

    def __init__(self, image):
        super().__init__()
        self.calls = 0
        self._image = image
        self.DeclareAbstractOutputPort("depth", lambda: AbstractValue.Make(image), self._calc,
                                       {self.time_ticket()})

    def _calc(self, context, output):
        self.calls += 1
        output.set_value(self._image)


class _Requester(LeafSystem):
    """Test supervisor: raises the request number at given times (periodic steps 10 ms)."""

    def __init__(self, times):
        super().__init__()
        self._times = times
        state = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(0.01, 0.0, self._update)
        self.DeclareStateOutputPort("request", state)

    def _update(self, context, discrete_state):
        n = sum(1 for t in self._times if context.get_time() >= t - 1e-9)
        discrete_state.set_value([float(n)])


def test_plans_only_on_request_never_every_step(intrinsics):
    builder = DiagramBuilder()
    source = builder.AddSystem(_CountingDepth(_image(intrinsics, [BOX])))
    requester = builder.AddSystem(_Requester([0.05, 0.5]))
    planner = builder.AddSystem(GripperPosePlanner(intrinsics))
    builder.Connect(source.get_output_port(), planner.get_depth_image_input_port())
    builder.Connect(requester.get_output_port(), planner.get_request_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = planner.GetMyContextFromRoot(simulator.get_context())
    simulator.AdvanceTo(0.3)
    assert source.calls == 1  # ~30 steps, one request: one image read, one plan
    first = planner.get_best_pose_output_port().Eval(context)
    assert first.status is PlanStatus.FOUND and first.request_seq == 1
    simulator.AdvanceTo(1.0)
    assert source.calls == 2
    second = planner.get_best_pose_output_port().Eval(context)
    assert second.request_seq == 2
    for _ in range(5):  # evaluating the outputs costs nothing and plans nothing
        planner.get_best_pose_output_port().Eval(context)
    assert source.calls == 2


@pytest.mark.parametrize("make", [
    lambda k: ImageDepth32F(320, 240),  # wrong size
    lambda k: ImageDepth32F(k.width, k.height),  # all zeros = no data
    lambda k: _nan_image(k),
])
def test_bad_images_give_a_status_not_an_exception(intrinsics, make):
    planner = GripperPosePlanner(intrinsics)
    context = planner.CreateDefaultContext()
    planner.get_depth_image_input_port().FixValue(context, make(intrinsics))
    planner.get_request_input_port().FixValue(context, BasicVector([1.0]))
    Simulator(planner, context).AdvanceTo(0.01)
    best = planner.get_best_pose_output_port().Eval(context)
    assert best.status is PlanStatus.INVALID_INPUT and best.message
    assert best.request_seq == 1


def _nan_image(intrinsics):
    image = ImageDepth32F(intrinsics.width, intrinsics.height)
    image.mutable_data[:] = np.nan
    return image


def test_missing_depth_input_is_a_status(intrinsics):
    planner = GripperPosePlanner(intrinsics)
    context = planner.CreateDefaultContext()
    planner.ExecuteForcedEvents(context)
    assert planner.get_best_pose_output_port().Eval(context).status is PlanStatus.INVALID_INPUT


def test_constructor_typed_errors(intrinsics):
    with pytest.raises(PlannerTypeError, match="intrinsics"):
        GripperPosePlanner({"fx": 580.0})
    with pytest.raises(PlannerTypeError, match="gripper"):
        GripperPosePlanner(intrinsics, gripper="wsg50")
    with pytest.raises(PlannerTypeError, match="params"):
        GripperPosePlanner(intrinsics, params={"mode": "outer"})
    with pytest.raises(PlannerTypeError, match="X_WC"):
        GripperPosePlanner(intrinsics, X_WC=np.eye(4))
    GripperPosePlanner(intrinsics, params=PlannerParams(mode="inner"))
