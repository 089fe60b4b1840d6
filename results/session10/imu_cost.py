"""CPU cost of the IMU's step-start frame alone (session 10): 2000 steps of a one-body plant
with ``add_imu`` with and without ``step_start_frame``, median of 5 runs each.

    python results/session10/imu_cost.py
"""
import time

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from systems.sensors.imu import add_imu


def run(start, T=4.0):
    b = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(b, 0.002)
    body = plant.AddRigidBody("load", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    plant.Finalize()
    add_imu(b, plant, body, RigidTransform(), step_start_frame=start)
    sim = Simulator(b.Build())
    t0 = time.process_time()
    sim.AdvanceTo(T)
    return time.process_time() - t0


if __name__ == "__main__":
    res = {True: [], False: []}
    for _ in range(5):
        for start in (False, True):
            res[start].append(run(start))
    for start, v in res.items():
        print(f"step_start_frame {start}: CPU s for 2000 steps, median of 5: {np.median(v):.3f}")
