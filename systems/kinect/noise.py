"""KinectNoise: the Kinect v1 depth noise model (pure functions in noise_model) as a system.

The pure functions are re-exported here: ``kinect_frame`` makes one noisy frame,
``axial_sigma``, ``quantization_step``, ``ir_shadow_mask``, ``depth_edges``,
``incidence_angle`` and ``drift_step`` are its parts.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem
from pydrake.systems.sensors import ImageDepth32F

from models.specs import KINECT
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectTypeError, require_int_at_least, require_positive
from systems.kinect.images import depth_model_value, image_to_array, write_array
from systems.kinect.noise_model import (
    KinectNoiseConfig,
    ThermalDriftConfig,
    axial_sigma,
    depth_edges,
    drift_step,
    frame_rng,
    incidence_angle,
    ir_shadow_mask,
    kinect_frame,
    quantization_step,
    quantize_depth,
    sanitize_depth,
)

__all__ = [
    "KinectNoise", "KinectNoiseConfig", "ThermalDriftConfig", "axial_sigma", "depth_edges",
    "drift_step", "frame_rng", "incidence_angle", "ir_shadow_mask", "kinect_frame",
    "quantization_step", "quantize_depth", "sanitize_depth",
]

_FRAME, _BIAS, _SCALE = 0, 1, 2
_DRIFT_STREAM = 1  # random stream of the drift, distinct from the image noise stream 0


class KinectNoise(LeafSystem):
    """Turns an ideal rendered depth image into a Kinect v1 frame.

    .. pydrake_system::

        name: KinectNoise
        input_ports:
        - depth_image
        output_ports:
        - depth_image
        - depth_ideal
        - drift
        - frame

    ``depth_image`` (input): ImageDepth32F [m] from an RgbdSensor (0 = too close, inf = too
    far, as Drake renders).  ``depth_image`` (output): the noisy frame, NaN = invalid.
    ``depth_ideal``: the input with the range limits applied (NaN = invalid), no noise.
    ``drift``: [bias [m], scale [-]] of the thermal drift.  ``frame``: the frame counter.

    State (discrete): [frame counter, bias, scale].  A periodic update at ``rate_hz``
    advances the counter and the drift; it does not read the image, so the renderer only
    runs when someone evaluates the output.  Frame k's noise is drawn from
    ``Generator(PCG64([random_seed, k, 0]))`` (which also seeds OpenCV's Gaussian image
    generator), the drift's random walk from ``PCG64([random_seed, k, 1])``, so a reset
    reproduces every frame.

    Args:
        intrinsics: the depth camera intrinsics (image size, focal length [px]).
        config: the noise switches and parameters.
        random_seed: seeds every random number of this system.
        rate_hz: frame rate [Hz] (the Kinect's 30 Hz).
    """

    def __init__(self, intrinsics: CameraIntrinsics, config: KinectNoiseConfig | None = None,
                 random_seed: int = 0, rate_hz: float = KINECT.rate_hz):
        super().__init__()
        if not isinstance(intrinsics, CameraIntrinsics):
            raise KinectTypeError(f"intrinsics must be a CameraIntrinsics, got {intrinsics!r}")
        config = KinectNoiseConfig() if config is None else config
        if not isinstance(config, KinectNoiseConfig):
            raise KinectTypeError(f"config must be a KinectNoiseConfig, got {config!r}")
        config.validate()
        self._intrinsics = intrinsics
        self._config = config
        self._seed = require_int_at_least("random_seed", random_seed, 0)
        self._period = 1.0 / require_positive("rate_hz", rate_hz, "Hz")
        drift = config.drift
        x0 = [0.0, drift.bias_start, drift.scale_start] if drift.enabled else [0.0, 0.0, 0.0]
        self._state = self.DeclareDiscreteState(np.array(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._advance)
        model = depth_model_value(intrinsics.width, intrinsics.height)
        self._input = self.DeclareAbstractInputPort("depth_image", model)
        self._output = self.DeclareAbstractOutputPort(
            "depth_image", lambda: model.Clone(), self._calc_noisy,
            prerequisites_of_calc={self.input_port_ticket(self._input.get_index()),
                                   self.discrete_state_ticket(self._state)})
        self._ideal = self.DeclareAbstractOutputPort(
            "depth_ideal", lambda: model.Clone(), self._calc_ideal,
            prerequisites_of_calc={self.input_port_ticket(self._input.get_index())})
        self._drift = self.DeclareVectorOutputPort(
            "drift", 2, self._calc_drift,
            prerequisites_of_calc={self.discrete_state_ticket(self._state)})
        self._frame = self.DeclareVectorOutputPort(
            "frame", 1, self._calc_frame,
            prerequisites_of_calc={self.discrete_state_ticket(self._state)})

    @property
    def config(self) -> KinectNoiseConfig:
        return self._config

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def depth_input_port(self):
        return self._input

    def depth_output_port(self):
        return self._output

    def ideal_output_port(self):
        return self._ideal

    def drift_output_port(self):
        return self._drift

    def frame_output_port(self):
        return self._frame

    def set_drift(self, context: Context, bias: float, scale: float) -> None:
        """Sets the thermal drift state: bias [m], relative scale error [-]."""
        x = context.get_mutable_discrete_state(self._state)
        x.SetAtIndex(_BIAS, float(bias))
        x.SetAtIndex(_SCALE, float(scale))

    def set_frame(self, context: Context, frame: int) -> None:
        """Sets the frame counter (selects the random numbers of the next output)."""
        context.get_mutable_discrete_state(self._state).SetAtIndex(_FRAME, float(frame))

    def _advance(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._state).get_value()
        frame = int(x[_FRAME])
        rng = frame_rng(self._seed, frame, _DRIFT_STREAM)
        bias, scale = drift_step(x[_BIAS], x[_SCALE], self._period, self._config.drift, rng)
        discrete_state.set_value(self._state, np.array([frame + 1.0, bias, scale]))

    def _read_input(self, context: Context) -> np.ndarray:
        image = self._input.Eval(context)
        if not isinstance(image, ImageDepth32F):
            raise KinectTypeError(f"depth_image must be an ImageDepth32F, got {type(image)}")
        return image_to_array(image)

    def _calc_noisy(self, context: Context, output: AbstractValue) -> None:
        x = context.get_discrete_state(self._state).get_value()
        rng = frame_rng(self._seed, int(x[_FRAME]))
        noisy = kinect_frame(self._read_input(context), self._intrinsics, self._config, rng,
                             bias=float(x[_BIAS]), scale=float(x[_SCALE]))
        write_array(output.get_mutable_value(), noisy)

    def _calc_ideal(self, context: Context, output: AbstractValue) -> None:
        ideal = sanitize_depth(self._read_input(context), self._config.z_min,
                               self._config.z_max)
        write_array(output.get_mutable_value(), ideal)

    def _calc_drift(self, context: Context, output: BasicVector) -> None:
        x = context.get_discrete_state(self._state).get_value()
        output.SetFromVector(x[[_BIAS, _SCALE]])

    def _calc_frame(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._state).get_value()[_FRAME])
