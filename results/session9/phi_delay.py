"""benchmarks.binpick_phi with the F/T wrench or the IMU delayed by whole samples before the
estimator (session 9: is the grasp-angle bias a timing skew between the sensors?).

    python results/session9/phi_delay.py ft|imu N -- BINPICK_PHI_ARGS...

A Drake DiscreteTimeDelay (2 ms period, N steps) between the sensor and the estimator."""

import sys
from types import SimpleNamespace

from pydrake.systems.primitives import DiscreteTimeDelay

import benchmarks.binpick_phi as bp
import diagrams.inertial_chain as chain

which, n = sys.argv[1], int(sys.argv[2])
i = sys.argv.index("--")
period = 0.002

if which == "ft":
    _insert = chain.insert_faults

    def insert_faults(builder, links, faults):
        src, dst = links["ft"]
        delay = builder.AddSystem(DiscreteTimeDelay(period, n, 6))
        builder.Connect(src, delay.get_input_port())
        return _insert(builder, {"ft": (delay.get_output_port(), dst)}, faults)

    chain.insert_faults = insert_faults
else:
    _add_imu = chain.add_imu

    def add_imu(builder, *args, **kwargs):
        imu = _add_imu(builder, *args, **kwargs)
        dg = builder.AddSystem(DiscreteTimeDelay(period, n, 3))
        da = builder.AddSystem(DiscreteTimeDelay(period, n, 3))
        builder.Connect(imu.gyro_output, dg.get_input_port())
        builder.Connect(imu.accel_output, da.get_input_port())
        return SimpleNamespace(gyro_output=dg.get_output_port(),
                               accel_output=da.get_output_port())

    chain.add_imu = add_imu
bp.main(sys.argv[i + 1:])
