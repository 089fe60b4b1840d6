"""Shared pytest configuration: the repository root is importable."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


import re  # noqa: E402

import pytest  # noqa: E402

# Generated model files (SDF, OBJ) are compared with a fresh generation.  numpy's
# vectorised sin/cos and products differ in the last bit between CPUs (an Intel Xeon with
# AVX-512 against this AMD EPYC: normals 1 ulp apart, a COM of -2.4e-19 for 0): numbers
# may differ by this much, all other text must be the same.
GENERATED_NUMBER_TOL = 1e-12  # [m], [kg], [kg m^2] or [-]
_NUMBER = re.compile(r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)")


def same_generated_text(committed: str, fresh: str, tol: float = GENERATED_NUMBER_TOL) -> bool:
    a, b = _NUMBER.split(committed), _NUMBER.split(fresh)
    if len(a) != len(b):
        return False
    for i, (x, y) in enumerate(zip(a, b)):
        if x == y:
            continue
        if i % 2 == 0 or abs(float(x) - float(y)) > tol:  # odd pieces are the numbers
            return False
    return True


@pytest.fixture
def same_text():
    """``same_text(committed, fresh)``: equal up to GENERATED_NUMBER_TOL in every number."""
    return same_generated_text
