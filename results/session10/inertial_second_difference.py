"""``python -m benchmarks.inertial`` with the estimator's default alpha (the second-order
difference, alpha at the sample) instead of the rig's first difference (session 10), for a
side-by-side run on the same trials:

    python results/session10/inertial_second_difference.py --trials 50 --seed 1 [...]
"""

import dataclasses

import benchmarks.inertial as bench

_Config = bench.EstimatorConfig


def _second(*args, **kwargs):
    return dataclasses.replace(_Config(*args, **kwargs), alpha_difference="second")


if __name__ == "__main__":
    bench.EstimatorConfig = _second
    bench.main()
