"""KinectNoise LeafSystem: ports, state in the Context, drift dynamics, reproducibility."""

import math
from dataclasses import replace

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectTypeError, KinectValueError
from systems.kinect.images import array_to_image
from systems.kinect.noise import KinectNoise, KinectNoiseConfig, ThermalDriftConfig

K = CameraIntrinsics.from_spec()


def make(config=None, seed=4):
    system = KinectNoise(K, config or KinectNoiseConfig(), random_seed=seed)
    ctx = system.CreateDefaultContext()
    return system, ctx


def test_ports_and_frame_reproduction(rendered):
    system, ctx = make()
    assert [system.get_output_port(i).get_name() for i in range(system.num_output_ports())] \
        == ["depth_image", "depth_ideal", "drift", "frame"]
    system.depth_input_port().FixValue(ctx, array_to_image(rendered.ideal))
    system.set_frame(ctx, 7)
    a = np.array(system.depth_output_port().Eval(ctx).data)
    system.set_frame(ctx, 8)
    b = np.array(system.depth_output_port().Eval(ctx).data)
    other, octx = make()  # a fresh system and context with the same seed
    other.depth_input_port().FixValue(octx, array_to_image(rendered.ideal))
    other.set_frame(octx, 7)
    np.testing.assert_array_equal(a, other.depth_output_port().Eval(octx).data)
    assert not np.array_equal(a, b, equal_nan=True)
    ideal = system.ideal_output_port().Eval(ctx).data[:, :, 0]
    np.testing.assert_array_equal(ideal, rendered.ideal)


def test_drift_state_relaxes_over_the_warm_up():
    drift = ThermalDriftConfig(bias_start=0.004, scale_start=0.003, time_constant=2.0,
                               bias_walk=0.0, scale_walk=0.0)
    system, _ = make(KinectNoiseConfig(drift=drift))
    simulator = Simulator(system)
    ctx = simulator.get_mutable_context()
    system.depth_input_port().FixValue(ctx, array_to_image(np.ones((480, 640), np.float32)))
    simulator.AdvanceTo(3.0 - 1e-9)
    bias, scale = system.drift_output_port().Eval(ctx)
    assert system.frame_output_port().Eval(ctx)[0] == 90  # 30 Hz ticks at 0 .. 2.9667 s
    assert bias == pytest.approx(0.004 * math.exp(-3.0 / 2.0), rel=1e-6)
    assert scale == pytest.approx(0.003 * math.exp(-3.0 / 2.0), rel=1e-6)
    # a reset (new context) restores the initial drift: it lives in the Context
    fresh = system.CreateDefaultContext()
    np.testing.assert_allclose(system.drift_output_port().Eval(fresh), [0.004, 0.003])


def test_drift_random_walk_is_seeded():
    def run(seed):
        system, _ = make(KinectNoiseConfig(drift=ThermalDriftConfig(bias_walk=1e-3)), seed)
        simulator = Simulator(system)
        system.depth_input_port().FixValue(simulator.get_mutable_context(),
                                           array_to_image(np.ones((480, 640), np.float32)))
        simulator.AdvanceTo(1.0)
        return system.drift_output_port().Eval(simulator.get_context()).copy()

    np.testing.assert_array_equal(run(1), run(1))
    assert not np.array_equal(run(1), run(2))


def test_disabled_drift_stays_zero():
    system, ctx = make(KinectNoiseConfig(drift=ThermalDriftConfig(enabled=False)))
    np.testing.assert_array_equal(system.drift_output_port().Eval(ctx), [0.0, 0.0])


def test_noise_system_errors():
    with pytest.raises(KinectTypeError, match="intrinsics"):
        KinectNoise("kinect")
    with pytest.raises(KinectTypeError, match="config"):
        KinectNoise(K, config={"axial": True})
    with pytest.raises(KinectValueError, match="random_seed"):
        KinectNoise(K, random_seed=-1)
    with pytest.raises(KinectValueError, match="rate_hz"):
        KinectNoise(K, rate_hz=0.0)
    with pytest.raises(KinectValueError, match="time_constant"):
        KinectNoise(K, replace(KinectNoiseConfig(), drift=ThermalDriftConfig(time_constant=0)))
