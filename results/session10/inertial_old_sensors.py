"""``python -m benchmarks.inertial`` as in sessions 1-9: the IMU's vectors in the frame at
the sample (not the plant step's start) and alpha as the second-order difference (not the
step's first difference), for a side-by-side run on the same trials:

    python results/session10/inertial_old_sensors.py --trials 50 --seed 1 [...]
"""

import dataclasses

import benchmarks.inertial as bench

_add_imu = bench.add_imu
_Config = bench.EstimatorConfig


def _imu_at_k(*args, **kwargs):
    return _add_imu(*args, **{**kwargs, "step_start_frame": False})


def _second(*args, **kwargs):
    return dataclasses.replace(_Config(*args, **kwargs), alpha_difference="second")


if __name__ == "__main__":
    bench.add_imu = _imu_at_k
    bench.EstimatorConfig = _second
    bench.main()
