"""Depth-image faults: dropped frames and depth spikes (ImageDepth32F, NaN = invalid)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageDepth32F

from models.specs import KINECT
from systems.faults.config import FaultConfig, FaultConfigError, FaultTypeError, schedule_rng


def frame_index(t: float, rate_hz: float) -> int:
    """Index of the sensor frame that time ``t`` [s] falls in."""
    return int(np.floor(t * rate_hz + 1e-6))


def _check_rate(name: str, rate: float) -> float:
    if not isinstance(rate, int | float) or not 0 <= rate <= 1:
        raise FaultConfigError(f"{name} must be a probability in [0, 1], got {rate!r}")
    return float(rate)


def _copy_image(image: ImageDepth32F) -> tuple[ImageDepth32F, np.ndarray]:
    if not isinstance(image, ImageDepth32F):
        raise FaultTypeError(f"depth input must be an ImageDepth32F, got {type(image).__name__}")
    out = ImageDepth32F(image.width(), image.height())
    data = out.mutable_data
    data[...] = image.data
    return out, data


def drop_frame(depth: np.ndarray) -> np.ndarray:
    """A lost frame: every pixel invalid (NaN), never zeros that look like a surface."""
    return np.full_like(depth, np.nan)


def add_spikes(depth: np.ndarray, rng: np.random.Generator, fraction: float,
               magnitude: float) -> np.ndarray:
    """Replace ``fraction`` of the valid pixels by depth + U(-magnitude, magnitude) [m]."""
    out = depth.copy()
    flat = out.reshape(-1)
    valid = np.flatnonzero(np.isfinite(flat))
    n = int(round(fraction * valid.size))
    if n:
        idx = rng.choice(valid, size=n, replace=False)
        flat[idx] = flat[idx] + rng.uniform(-magnitude, magnitude, size=n).astype(flat.dtype)
    return out


class _DepthFault(LeafSystem):
    def __init__(self, rate: float, random_seed: int, rate_hz: float, stream: str):
        super().__init__()
        self._rate = _check_rate(f"{stream} rate", rate)
        if not rate_hz > 0:
            raise FaultConfigError(f"{stream} rate_hz must be > 0 [Hz], got {rate_hz}")
        self._seed, self._rate_hz, self._stream = int(random_seed), float(rate_hz), stream
        model = AbstractValue.Make(ImageDepth32F())
        self.depth_input = self.DeclareAbstractInputPort("depth_image", model)
        self.depth_output = self.DeclareAbstractOutputPort(
            "depth_image", lambda: AbstractValue.Make(ImageDepth32F()), self._calc)
        self.faulted_output = self.DeclareVectorOutputPort("faulted", 1, self._calc_faulted)

    def faulted(self, t: float) -> tuple[bool, np.random.Generator]:
        """Whether the frame at ``t`` is faulted, and that frame's generator."""
        rng = schedule_rng(self._seed, self._stream, frame_index(t, self._rate_hz))
        return bool(rng.random() < self._rate), rng

    def _calc_faulted(self, context, output):
        output.SetAtIndex(0, float(self.faulted(context.get_time())[0]))

    def _calc(self, context, output):
        image = self.depth_input.Eval(context)
        hit, rng = self.faulted(context.get_time())
        if not hit:
            output.set_value(image)
            return
        out, data = _copy_image(image)
        data[...] = self._corrupt(np.asarray(image.data), rng)
        output.set_value(out)


class FrameDropper(_DepthFault):
    """Loses whole depth frames by a seeded schedule (paper: Kinect at 30 Hz).

    .. pydrake_system::

        name: FrameDropper
        input_ports:
        - depth_image
        output_ports:
        - depth_image
        - faulted

    Args:
        rate: probability that a frame is lost [-]; a lost frame is all NaN (invalid).
        random_seed: seeds the schedule (frame k is decided by (seed, k) alone).
        rate_hz: frame rate that defines the frame index k = floor(t rate_hz) [Hz].
    """

    def __init__(self, rate: float, random_seed: int = 0, rate_hz: float = KINECT.rate_hz):
        super().__init__(rate, random_seed, rate_hz, "dropped_frames")

    def _corrupt(self, depth, rng):
        return drop_frame(depth)


class DepthSpikes(_DepthFault):
    """Adds depth spikes (outliers) to a seeded choice of frames and pixels.

    .. pydrake_system::

        name: DepthSpikes
        input_ports:
        - depth_image
        output_ports:
        - depth_image
        - faulted

    Args:
        rate: probability that a frame carries spikes [-].
        fraction: fraction of its valid pixels that are hit [-].
        magnitude: largest spike, either sign [m].
        random_seed, rate_hz: as for ``FrameDropper``.
    """

    def __init__(self, rate: float, fraction: float, magnitude: float, random_seed: int = 0,
                 rate_hz: float = KINECT.rate_hz):
        super().__init__(rate, random_seed, rate_hz, "depth_spikes")
        self._fraction = _check_rate("depth_spikes fraction", fraction)
        if not magnitude > 0:
            raise FaultConfigError(f"depth_spikes magnitude must be > 0 [m], got {magnitude}")
        self._magnitude = float(magnitude)

    def _corrupt(self, depth, rng):
        return add_spikes(depth, rng, self._fraction, self._magnitude)


def depth_faults_from_config(config: FaultConfig) -> list[_DepthFault]:
    """The depth-path systems ``config`` asks for, in order (dropper first)."""
    out: list[_DepthFault] = []
    if config.enabled("dropped_frames"):
        out.append(FrameDropper(config.rate("dropped_frames"), config.random_seed))
    if config.enabled("depth_spikes"):
        out.append(DepthSpikes(config.rate("depth_spikes"), config.spike_fraction,
                               config.spike_depth, config.random_seed))
    return out
