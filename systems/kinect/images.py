"""Conversions between numpy depth arrays [m] and Drake ImageDepth32F (NaN = invalid)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.sensors import ImageDepth32F

from systems.kinect.errors import KinectTypeError, KinectValueError


def depth_model_value(width: int, height: int) -> AbstractValue:
    """An AbstractValue holding a NaN-filled ImageDepth32F (the model of a depth port)."""
    image = ImageDepth32F(width, height)
    image.mutable_data[:] = np.nan
    return AbstractValue.Make(image)


def image_to_array(image: ImageDepth32F) -> np.ndarray:
    """A read-only H x W float32 view of a depth image [m]."""
    if not isinstance(image, ImageDepth32F):
        raise KinectTypeError(f"depth image must be an ImageDepth32F, got {type(image).__name__}")
    return image.data[:, :, 0]


def write_array(image: ImageDepth32F, depth: np.ndarray) -> None:
    """Writes an H x W depth array [m] into ``image`` (resized if needed)."""
    depth = np.asarray(depth)
    if depth.ndim != 2:
        raise KinectValueError(f"depth must be a 2-D array H x W [m], got shape {depth.shape}")
    h, w = depth.shape
    if image.width() != w or image.height() != h:
        image.resize(w, h)
    image.mutable_data[:, :, 0] = depth


def array_to_image(depth: np.ndarray) -> ImageDepth32F:
    """A new ImageDepth32F holding the H x W depth array [m]."""
    depth = np.asarray(depth)
    if depth.ndim != 2:
        raise KinectValueError(f"depth must be a 2-D array H x W [m], got shape {depth.shape}")
    image = ImageDepth32F(depth.shape[1], depth.shape[0])
    write_array(image, depth)
    return image
