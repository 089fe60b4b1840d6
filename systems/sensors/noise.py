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
    """``np.random.default_rng([seed, stream, k]).standard_normal(size)``, bit for bit.

    Seeding a generator costs ~0.2 ms (the SeedSequence hash in Python, three draws per
    2 ms sample); the seeds of ``_BLOCK`` consecutive samples are hashed at once with
    numpy (``_pcg64_states``) and their draws cached per block."""
    seed, stream, k, size = int(seed), int(stream), int(k), int(size)
    if not (0 <= seed <= _M32 and 0 <= stream <= _M32 and 0 <= k <= _M32 - _BLOCK):
        return np.random.default_rng([seed, stream, k]).standard_normal(size)
    return _normal_block(seed, stream, k // _BLOCK, size)[k % _BLOCK].copy()


# numpy's SeedSequence (entropy [seed, stream, k], each < 2**32: one 32-bit word each,
# pool of 4 words) and PCG64's seeding (pcg64_set_seed), vectorised over k
_BLOCK = 128  # samples per cached block [-]
_M32 = 0xFFFFFFFF
_M128 = (1 << 128) - 1
_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875  # SeedSequence's mixing constants
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED
_MIX_L, _MIX_R = 0xCA01F9DD, 0x4973F715
_PCG_MULT = (2549297995355413924 << 64) | 4865540595714422341  # PCG's 128-bit multiplier


def _pcg64_states(seed: int, stream: int, ks: np.ndarray) -> list[tuple[int, int]]:
    """PCG64's (state, inc) after seeding from ``SeedSequence([seed, stream, k])``."""
    n = ks.size
    u32, sh = np.uint64(_M32), np.uint64(16)
    h = _INIT_A

    def hashmix(v):
        nonlocal h
        v = v ^ np.uint64(h)
        h = (h * _MULT_A) & _M32
        v = (v * np.uint64(h)) & u32
        return v ^ (v >> sh)

    def mix(x, y):
        r = (np.uint64(_MIX_L) * x - np.uint64(_MIX_R) * y) & u32
        return r ^ (r >> sh)

    entropy = (np.full(n, seed, np.uint64), np.full(n, stream, np.uint64),
               ks.astype(np.uint64), np.zeros(n, np.uint64))
    pool = [hashmix(e) for e in entropy]
    for i_src in range(4):
        for i_dst in range(4):
            if i_src != i_dst:
                pool[i_dst] = mix(pool[i_dst], hashmix(pool[i_src]))
    hb, words = _INIT_B, []
    for i in range(8):  # generate_state(4, uint64): 8 words, little-endian pairs
        v = pool[i % 4] ^ np.uint64(hb)
        hb = (hb * _MULT_B) & _M32
        v = (v * np.uint64(hb)) & u32
        words.append(v ^ (v >> sh))
    u64 = [(words[2 * i] | (words[2 * i + 1] << np.uint64(32))).tolist() for i in range(4)]
    out = []
    for a, b, c, d in zip(*u64):  # pcg64_set_seed: initstate (a, b), initseq (c, d)
        inc = ((((c << 64) | d) << 1) | 1) & _M128
        out.append((((inc + ((a << 64) | b)) * _PCG_MULT + inc) & _M128, inc))
    return out


@functools.lru_cache(maxsize=64)
def _normal_block(seed: int, stream: int, block: int, size: int) -> np.ndarray:
    bit_generator = np.random.PCG64()
    gen = np.random.Generator(bit_generator)
    ks = np.arange(block * _BLOCK, (block + 1) * _BLOCK)
    out = np.empty((_BLOCK, size))
    for i, (state, inc) in enumerate(_pcg64_states(seed, stream, ks)):
        bit_generator.state = {"bit_generator": "PCG64", "state": {"state": state, "inc": inc},
                               "has_uint32": 0, "uinteger": 0}
        out[i] = gen.standard_normal(size)
    out.flags.writeable = False
    return out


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
