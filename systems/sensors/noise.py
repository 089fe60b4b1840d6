"""Deterministic, Context-friendly random draws: a value is a pure function of
(random_seed, stream, sample index), so a Simulator reset or a Monte-Carlo trial that sets
the seed parameter reproduces every sample without hidden generator state."""

from __future__ import annotations

import functools

import numpy as np

STREAM_FT = 1
STREAM_GYRO = 2
STREAM_ACCEL = 3
STREAM_ENCODER = 4


def normal(seed: int, stream: int, k: int, size: int) -> np.ndarray:
    return np.random.default_rng([int(seed), int(stream), int(k)]).standard_normal(size)


@functools.lru_cache(maxsize=256)
def _in_ball(seed: int, stream: int, radius: float, size: int) -> np.ndarray:
    rng = np.random.default_rng([int(seed), int(stream), 2**31 - 1])
    d = rng.standard_normal(size)
    v = radius * rng.uniform() ** (1.0 / size) * d / np.linalg.norm(d)
    v.flags.writeable = False
    return v


def in_ball(seed: int, stream: int, radius: float, size: int = 3) -> np.ndarray:
    """A constant per seed: uniform in the ball of ``radius`` (the per-grasp offsets)."""
    return _in_ball(int(seed), int(stream), float(radius), int(size))
