"""FrameAverager: on-demand acquisition of n Kinect frames and their NaN-aware mean.

Rendering is the expensive part of the depth chain, so frames are only read while an
acquisition runs: a change of the ``acquire`` input (a request number) starts one; the
frames are read at n consecutive ticks of the 30 Hz frame clock and the mean is published
one frame period after the last one, i.e. n/30 s after the first (paper Sec. IV-A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, EventStatus, LeafSystem, State

from models.specs import KINECT
from systems.kinect.errors import (
    KinectValueError,
    require_int_at_least,
    require_positive,
)
from systems.kinect.images import depth_model_value, image_to_array, write_array


def nan_mean_frames(frames, min_valid: int) -> np.ndarray:
    """Per-pixel mean of the valid (finite) values of ``frames`` (n x H x W or a sequence);
    NaN where fewer than ``min_valid`` frames are valid."""
    if isinstance(frames, np.ndarray) and frames.ndim != 3:
        raise KinectValueError(f"frames must be n x H x W, got shape {frames.shape}")
    frames = [np.asarray(f, dtype=np.float32) for f in frames]
    if len(frames) < 1 or any(f.ndim != 2 or f.shape != frames[0].shape for f in frames):
        raise KinectValueError("frames must be n >= 1 images H x W of one size, got shapes "
                               f"{[f.shape for f in frames]}")
    require_int_at_least("min_valid", min_valid, 1)
    if min_valid > len(frames):
        raise KinectValueError(f"min_valid must be <= n = {len(frames)}, got {min_valid}")
    total = np.zeros(frames[0].shape, dtype=np.float32)
    count = np.zeros(frames[0].shape, dtype=np.float32)
    for f in frames:
        valid = np.isfinite(f)
        np.add(total, f, out=total, where=valid)
        count += valid
    with np.errstate(invalid="ignore", divide="ignore"):
        total /= count
    total[count < min_valid] = np.nan
    return total


@dataclass(frozen=True)
class _Acquisition:
    """The averager's abstract state; immutable (a new one per update), so that Drake's
    state clones can share it (``__deepcopy__`` returns ``self``)."""

    handled_request: float = 0.0  # last request number that started an acquisition
    frames: tuple = ()  # frames of the acquisition in progress (H x W float32 [m])
    acquiring: bool = False
    t_start: float = math.nan  # time of the first frame of the acquisition in progress [s]
    sequence: int = 0  # number of completed acquisitions
    image: np.ndarray | None = None  # the latest mean (H x W float32 [m])
    t_image: float = math.nan  # time of the first frame of ``image`` [s]

    def __deepcopy__(self, memo):
        return self


class FrameAverager(LeafSystem):
    """Averages ``n_frames`` depth frames on request.

    .. pydrake_system::

        name: FrameAverager
        input_ports:
        - depth_image
        - acquire
        output_ports:
        - depth_image
        - sequence
        - ready
        - acquisition_time

    ``depth_image`` (input): ImageDepth32F [m], NaN = invalid; read only while acquiring.
    ``acquire``: 1-vector request number; whenever it differs from the last request that
    started an acquisition, a new one starts at the next frame tick (a request arriving
    during an acquisition starts the next one after it).  Unconnected: no acquisitions.
    ``depth_image`` (output): the mean of the latest completed acquisition (all NaN before
    the first).  ``sequence``: number of completed acquisitions.  ``ready``: 1 when at
    least one acquisition is complete and none is running, else 0.  ``acquisition_time``:
    time [s] of the first frame of the latest completed acquisition (NaN before).

    Args:
        width, height: image size [px].
        n_frames: frames per acquisition (the paper's n = 3).
        min_valid_frames: a pixel valid in fewer frames is NaN in the mean.
        rate_hz: frame rate [Hz].
    """

    def __init__(self, width: int, height: int, n_frames: int = KINECT.n_average,
                 min_valid_frames: int = 2, rate_hz: float = KINECT.rate_hz):
        super().__init__()
        require_int_at_least("width", width, 1)
        require_int_at_least("height", height, 1)
        self._n = require_int_at_least("n_frames", n_frames, 1)
        self._k = require_int_at_least("min_valid_frames", min_valid_frames, 1)
        if self._k > self._n:
            raise KinectValueError(f"min_valid_frames must be <= n_frames = {self._n}, "
                                   f"got {min_valid_frames}")
        self._period = 1.0 / require_positive("rate_hz", rate_hz, "Hz")
        self._shape = (height, width)
        self._state = self.DeclareAbstractState(AbstractValue.Make(_Acquisition()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._tick)
        model = depth_model_value(width, height)
        self._image_in = self.DeclareAbstractInputPort("depth_image", model)
        self._acquire = self.DeclareVectorInputPort("acquire", 1)
        ticket = {self.abstract_state_ticket(self._state)}
        self._image_out = self.DeclareAbstractOutputPort(
            "depth_image", lambda: model.Clone(), self._calc_image, prerequisites_of_calc=ticket)
        self._sequence = self.DeclareVectorOutputPort(
            "sequence", 1, lambda c, o: o.SetAtIndex(0, self._get(c).sequence),
            prerequisites_of_calc=ticket)
        self._ready = self.DeclareVectorOutputPort("ready", 1, self._calc_ready,
                                                   prerequisites_of_calc=ticket)
        self._time = self.DeclareVectorOutputPort(
            "acquisition_time", 1, lambda c, o: o.SetAtIndex(0, self._get(c).t_image),
            prerequisites_of_calc=ticket)

    @property
    def n_frames(self) -> int:
        return self._n

    @property
    def period(self) -> float:
        return self._period

    def depth_input_port(self):
        return self._image_in

    def acquire_input_port(self):
        return self._acquire

    def depth_output_port(self):
        return self._image_out

    def sequence_output_port(self):
        return self._sequence

    def ready_output_port(self):
        return self._ready

    def acquisition_time_output_port(self):
        return self._time

    def _get(self, context: Context) -> _Acquisition:
        return context.get_abstract_state(self._state).get_value()

    def _read_frame(self, context: Context) -> np.ndarray:
        frame = np.array(image_to_array(self._image_in.Eval(context)), dtype=np.float32)
        if frame.shape != self._shape:
            raise KinectValueError(f"depth_image must be {self._shape[0]} x {self._shape[1]} "
                                   f"px, got {frame.shape}")
        return frame

    def _tick(self, context: Context, state: State) -> EventStatus:
        s = self._get(context)
        request = (float(self._acquire.Eval(context)[0]) if self._acquire.HasValue(context)
                   else s.handled_request)
        t = context.get_time()
        if s.acquiring and len(s.frames) == self._n:
            mean = nan_mean_frames(s.frames, self._k)
            mean.flags.writeable = False
            s = replace(s, frames=(), acquiring=False, sequence=s.sequence + 1, image=mean,
                        t_image=s.t_start)
        elif s.acquiring:
            s = replace(s, frames=s.frames + (self._read_frame(context),))
        if not s.acquiring and request != s.handled_request:
            s = replace(s, handled_request=request, acquiring=True, t_start=t,
                        frames=(self._read_frame(context),))
        if s is self._get(context):
            return EventStatus.DidNothing()  # idle: keeps downstream caches valid
        state.get_mutable_abstract_state(self._state).set_value(s)
        return EventStatus.Succeeded()

    def _calc_image(self, context: Context, output: AbstractValue) -> None:
        image = self._get(context).image
        if image is None:
            image = np.full(self._shape, np.nan, dtype=np.float32)
        write_array(output.get_mutable_value(), image)

    def _calc_ready(self, context: Context, output: BasicVector) -> None:
        s = self._get(context)
        output.SetAtIndex(0, 1.0 if (s.sequence > 0 and not s.acquiring) else 0.0)

