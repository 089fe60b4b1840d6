"""``python -m benchmarks.inertial`` with the IMU's vectors in the frame at the sample (the
sensors of sessions 1-9) instead of the plant step's start (session 10), for a side-by-side
run on the same trials:

    python results/session10/inertial_old_sensors.py --trials 50 --seed 1 [...]
"""

import benchmarks.inertial as bench

_add_imu = bench.add_imu


def _imu_at_k(*args, **kwargs):
    return _add_imu(*args, **{**kwargs, "step_start_frame": False})


if __name__ == "__main__":
    bench.add_imu = _imu_at_k
    bench.main()
