"""The sensors' per-sample draws are numpy's ``default_rng([seed, stream, k])``, bit for bit
(the block-cached fast path of ``systems.sensors.noise.normal``)."""

import numpy as np

from systems.sensors.noise import STREAM_ACCEL, STREAM_FT, STREAM_GYRO, normal


def _reference(seed, stream, k, size):
    return np.random.default_rng([seed, stream, k]).standard_normal(size)


def test_draws_equal_default_rng_bit_for_bit():
    rng = np.random.default_rng(0)
    cases = [(0, STREAM_FT, 0, 6), (0, STREAM_GYRO, 127, 3), (0, STREAM_ACCEL, 128, 3),
             (1, STREAM_FT, 8599, 6), (2**32 - 1, 4, 5, 6), (7, 0, 2**20 + 3, 1)]
    cases += [(int(rng.integers(0, 2**31)), int(rng.integers(1, 5)),
               int(rng.integers(0, 10**6)), int(rng.integers(1, 8))) for _ in range(200)]
    for seed, stream, k, size in cases:
        np.testing.assert_array_equal(normal(seed, stream, k, size),
                                      _reference(seed, stream, k, size))


def test_a_run_of_samples_and_out_of_range_seeds():
    got = np.array([normal(3, STREAM_FT, k, 6) for k in range(300)])
    ref = np.array([_reference(3, STREAM_FT, k, 6) for k in range(300)])
    np.testing.assert_array_equal(got, ref)
    big = 2**40 + 5  # more than one 32-bit word: numpy's own path
    np.testing.assert_array_equal(normal(big, 1, 2, 3), _reference(big, 1, 2, 3))
    a = normal(3, STREAM_FT, 10, 6)
    a[:] = 0.0  # the caller's copy: the cached block is unchanged
    np.testing.assert_array_equal(normal(3, STREAM_FT, 10, 6), ref[10])
