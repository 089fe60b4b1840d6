"""insert_faults in a small diagram: source -> fault system(s) -> sink, or direct."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource, PassThrough
from pydrake.systems.sensors import ImageDepth32F

from systems.faults import FaultConfig, FaultConfigError, FaultTypeError, insert_faults
from systems.planner.types import BestPose, PlanStatus

WRENCH = np.array([0.5, -1.0, 12.0, 0.01, -0.02, 0.03])


def build(config):
    b = DiagramBuilder()
    img = ImageDepth32F(8, 6)
    img.mutable_data[:] = 1.0
    depth_src = b.AddSystem(ConstantValueSource(AbstractValue.Make(img)))
    depth_sink = b.AddSystem(PassThrough(AbstractValue.Make(ImageDepth32F())))
    ft_src = b.AddSystem(ConstantVectorSource(WRENCH))
    ft_sink = b.AddSystem(PassThrough(6))
    model = BestPose(PlanStatus.NOT_REQUESTED, None, 0, 0.0, 0.0, 0.0)
    plan_src = b.AddSystem(ConstantValueSource(AbstractValue.Make(model)))
    plan_sink = b.AddSystem(PassThrough(AbstractValue.Make(model)))
    insert_faults(b, {"depth": (depth_src.get_output_port(), depth_sink.get_input_port()),
                      "ft": (ft_src.get_output_port(), ft_sink.get_input_port()),
                      "plan": (plan_src.get_output_port(), plan_sink.get_input_port())},
                  config)
    for name, sink in (("depth", depth_sink), ("ft", ft_sink), ("plan", plan_sink)):
        b.ExportOutput(sink.get_output_port(), name)
    return b.Build()


def names(diagram):
    return sorted(s.get_name() for s in diagram.GetSystems() if s.get_name().startswith("fault"))


def test_direct_when_no_fault_applies():
    for config in (None, FaultConfig(names=["slip", "knock_out"])):  # runner faults only
        d = build(config)
        assert names(d) == []
        ctx = d.CreateDefaultContext()
        np.testing.assert_array_equal(d.GetOutputPort("ft").Eval(ctx), WRENCH)
        assert np.all(d.GetOutputPort("depth").Eval(ctx).data == 1.0)


def test_faults_on_their_paths():
    config = FaultConfig(names=["dropped_frames", "depth_spikes", "ft_spikes", "no_candidate"],
                         rates={"dropped_frames": 1.0, "ft_spikes": 1.0})
    d = build(config)
    assert names(d) == ["fault_depth_0", "fault_depth_1", "fault_ft_0", "fault_plan_0"]
    ctx = d.CreateDefaultContext()
    ctx.SetTime(0.25)
    assert np.all(np.isnan(d.GetOutputPort("depth").Eval(ctx).data))  # dropped, then spiked
    dw = d.GetOutputPort("ft").Eval(ctx) - WRENCH
    assert np.linalg.norm(dw[:3]) == pytest.approx(config.ft_spike_force)
    assert np.linalg.norm(dw[3:]) == pytest.approx(config.ft_spike_torque)
    # no request answered yet: the plan passes unchanged
    assert d.GetOutputPort("plan").Eval(ctx).status is PlanStatus.NOT_REQUESTED


def test_insert_faults_errors():
    b = DiagramBuilder()
    src = b.AddSystem(ConstantVectorSource(WRENCH))
    sink = b.AddSystem(PassThrough(6))
    with pytest.raises(FaultConfigError, match="fault path"):
        insert_faults(b, {"imu": (src.get_output_port(), sink.get_input_port())}, None)
    with pytest.raises(FaultTypeError, match="tuple"):
        insert_faults(b, {"ft": [src.get_output_port(), sink.get_input_port()]}, None)
    with pytest.raises(FaultTypeError, match="FaultConfig"):
        insert_faults(b, {}, {"names": ["ft_spikes"]})
