"""FrameAverager: NaN-aware mean, k of n, sqrt(n) noise reduction, on-demand acquisition."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from systems.kinect.averaging import FrameAverager, nan_mean_frames
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectTypeError, KinectValueError
from systems.kinect.images import array_to_image, depth_model_value
from systems.kinect.noise_model import (
    KinectNoiseConfig,
    ThermalDriftConfig,
    axial_sigma,
    frame_rng,
    kinect_frame,
)

K = CameraIntrinsics.from_spec()


def test_nan_mean_known_answer_and_k_of_n():
    a = np.array([[1.0, np.nan, np.nan], [2.0, 4.0, np.nan]], dtype=np.float32)
    b = np.array([[3.0, 2.0, np.nan], [np.nan, 6.0, 1.0]], dtype=np.float32)
    c = np.array([[5.0, np.nan, np.nan], [4.0, np.nan, np.nan]], dtype=np.float32)
    m2 = nan_mean_frames([a, b, c], min_valid=2)
    np.testing.assert_allclose(m2, [[3.0, np.nan, np.nan], [3.0, 5.0, np.nan]])
    m1 = nan_mean_frames([a, b, c], min_valid=1)
    np.testing.assert_allclose(m1, [[3.0, 2.0, np.nan], [3.0, 5.0, 1.0]])
    with pytest.raises(KinectValueError, match="min_valid"):
        nan_mean_frames([a, b], min_valid=3)
    with pytest.raises(KinectValueError, match="frames"):
        nan_mean_frames(a, min_valid=1)


@pytest.mark.parametrize("n", [3, 9])
def test_averaging_n_frames_divides_sigma_by_sqrt_n(n):
    cfg = KinectNoiseConfig(lateral=False, shadows=False, dropouts=False,
                            drift=ThermalDriftConfig(enabled=False))
    z = np.full((K.height, K.width), 1.09, dtype=np.float32)
    frames = [kinect_frame(z, K, cfg, frame_rng(2, f)) for f in range(n)]
    single = np.std(frames[0])
    mean = nan_mean_frames(frames, 1)
    assert single == pytest.approx(axial_sigma(1.09, 0.0, cfg), rel=0.2)
    assert np.std(mean) == pytest.approx(single / np.sqrt(n), rel=0.1)


class CountingDepthSource(LeafSystem):
    """A constant depth image whose output depends on time, counting its evaluations."""

    def __init__(self, depth: np.ndarray):
        super().__init__()
        self.calls = 0
        self._image = array_to_image(depth)
        self.DeclareAbstractOutputPort(
            "depth_image", lambda: depth_model_value(depth.shape[1], depth.shape[0]),
            self._calc, prerequisites_of_calc={self.time_ticket()})

    def _calc(self, context, output):
        self.calls += 1
        output.set_value(self._image)


def build(request: float, n: int = 3):
    depth = np.full((8, 6), 1.5, dtype=np.float32)
    depth[0, 0] = np.nan
    builder = DiagramBuilder()
    source = builder.AddSystem(CountingDepthSource(depth))
    averager = builder.AddSystem(FrameAverager(6, 8, n_frames=n, min_valid_frames=1))
    builder.Connect(source.get_output_port(), averager.depth_input_port())
    trigger = builder.AddSystem(ConstantVectorSource([request]))
    builder.Connect(trigger.get_output_port(), averager.acquire_input_port())
    diagram = builder.Build()
    return diagram, source, averager, trigger


def test_no_frame_is_read_without_a_request():
    diagram, source, averager, _ = build(request=0.0)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(2.0)
    ctx = averager.GetMyContextFromRoot(simulator.get_context())
    assert source.calls == 0
    assert averager.sequence_output_port().Eval(ctx)[0] == 0
    assert averager.ready_output_port().Eval(ctx)[0] == 0
    assert np.isnan(averager.acquisition_time_output_port().Eval(ctx)[0])
    assert np.isnan(averager.depth_output_port().Eval(ctx).data).all()


def test_a_request_acquires_n_frames_in_n_over_30_s():
    diagram, source, averager, trigger = build(request=1.0)
    simulator = Simulator(diagram)
    root = simulator.get_context()
    ctx = averager.GetMyContextFromRoot(root)
    simulator.AdvanceTo(2.5 / 30)  # frames read at t = 0, 1/30, 2/30
    assert source.calls == 3
    assert averager.ready_output_port().Eval(ctx)[0] == 0
    simulator.AdvanceTo(3.5 / 30)  # published at n / 30
    assert averager.ready_output_port().Eval(ctx)[0] == 1
    assert averager.sequence_output_port().Eval(ctx)[0] == 1
    assert averager.acquisition_time_output_port().Eval(ctx)[0] == 0.0
    image = averager.depth_output_port().Eval(ctx).data[:, :, 0]
    assert np.isnan(image[0, 0]) and np.allclose(image[1:], 1.5)
    simulator.AdvanceTo(1.0)
    assert source.calls == 3  # idle again
    # a new request number starts the next acquisition at the next tick
    trigger.get_mutable_source_value(trigger.GetMyMutableContextFromRoot(root)).set_value([2.0])
    simulator.AdvanceTo(1.0 + 4.5 / 30)
    assert source.calls == 6
    assert averager.sequence_output_port().Eval(ctx)[0] == 2
    assert averager.acquisition_time_output_port().Eval(ctx)[0] == 1.0  # the tick at 1 s


def test_averager_errors():
    with pytest.raises(KinectValueError, match="min_valid_frames"):
        FrameAverager(6, 8, n_frames=3, min_valid_frames=4)
    with pytest.raises(KinectTypeError, match="n_frames"):
        FrameAverager(6, 8, n_frames=2.0)
    with pytest.raises(KinectValueError, match="rate_hz"):
        FrameAverager(6, 8, rate_hz=0.0)
    # a wrongly sized image is a wiring error, reported at the first frame read
    builder = DiagramBuilder()
    source = builder.AddSystem(CountingDepthSource(np.ones((4, 4), np.float32)))
    averager = builder.AddSystem(FrameAverager(6, 8))
    builder.Connect(source.get_output_port(), averager.depth_input_port())
    trigger = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(trigger.get_output_port(), averager.acquire_input_port())
    with pytest.raises(KinectValueError, match="depth_image must be 8 x 6"):
        Simulator(builder.Build()).AdvanceTo(0.1)
