"""Typed errors of the Kinect chain: each message names the quantity and its expected form."""

from __future__ import annotations


class KinectValueError(ValueError):
    """A Kinect parameter has a value outside its valid range or the wrong shape."""


class KinectTypeError(TypeError):
    """A Kinect parameter or port value has the wrong type."""


def require_positive(name: str, value: float, unit: str) -> float:
    """Returns ``value`` as a float, or raises KinectValueError if it is not finite and > 0."""
    try:
        x = float(value)
    except (TypeError, ValueError) as e:
        raise KinectTypeError(f"{name} must be a real number [{unit}], got {value!r}") from e
    if not x > 0.0 or x == float("inf"):
        raise KinectValueError(f"{name} must be finite and > 0 [{unit}], got {value!r}")
    return x


def require_int_at_least(name: str, value: int, minimum: int) -> int:
    """Returns ``value`` or raises if it is not an int >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise KinectTypeError(f"{name} must be an int >= {minimum}, got {value!r}")
    if value < minimum:
        raise KinectValueError(f"{name} must be an int >= {minimum}, got {value}")
    return value


def require_probability(name: str, value: float) -> float:
    """Returns ``value`` or raises if it is not in [0, 1]."""
    x = float(value)
    if not 0.0 <= x <= 1.0:
        raise KinectValueError(f"{name} must be a probability in [0, 1], got {value!r}")
    return x
