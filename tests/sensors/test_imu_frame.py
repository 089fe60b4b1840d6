"""The IMU and the F/T reaction describe one plant step in one frame (session 10).

A discrete MultibodyPlant evaluates the step k-1 -> k at the configuration of k-1 and
reports the F/T weld's reaction in the child frame as it was then; Drake's Gyroscope and
Accelerometer express the step's velocity and acceleration in the frame at k.  On a load
spinning at omega the rigid-body model V(a - g, omega, alpha) phi on the IMU's vectors then
misses the reaction by about m |g| |omega| h.  ``add_imu(step_start_frame=True)``
re-expresses the IMU's vectors in the frame of the step's start."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import RevoluteJoint, RotationalInertia, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus

from models.specs import ImuSpec
from systems.inertial.data_matrix import data_matrix_from_proper, phi_from_spatial_inertia
from systems.sensors.imu import ImuConfigError, ImuNoise, add_imu

H = 0.002
QUIET = ImuSpec(gyro_noise_density=0.0, accel_noise_sigma=0.0, gyro_bias_max=0.0,
                accel_bias_max=0.0)
M_LOAD = SpatialInertia.MakeFromCentralInertia(
    1.3, [0.02, -0.01, 0.08], RotationalInertia(0.004, 0.005, 0.003, 0.0002, -0.0001, 0.0003))
OMEGA0 = 4.0  # [rad/s], the load's initial spin about a horizontal axis


def _spinning_load(T=0.6):
    """Per 2 ms sample: the weld's reaction as the plant reports it, and the rigid-body
    model on the IMU's readings at k (as Drake's sensors give them) and at the step start."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, H)
    # a heavy rotor on a horizontal axis keeps the spin nearly constant
    rotor = plant.AddRigidBody("rotor", SpatialInertia.SolidCylinderWithMass(
        20.0, 0.2, 0.05, [1.0, 0.0, 0.0]))
    joint = plant.AddJoint(RevoluteJoint("spin", plant.world_frame(), rotor.body_frame(),
                                         [1.0, 0.0, 0.0]))
    load = plant.AddRigidBody("load", M_LOAD)
    weld = plant.WeldFrames(rotor.body_frame(), load.body_frame(),
                            RigidTransform(RollPitchYaw(0.3, -0.5, 0.9), [0.05, 0.1, -0.03]))
    plant.Finalize()
    imus = {name: add_imu(builder, plant, load, RigidTransform(), QUIET,
                          step_start_frame=start, name=name)
            for name, start in (("at_k", False), ("step_start", True))}
    diagram = builder.Build()
    sim = Simulator(diagram)
    joint.set_angular_rate(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), OMEGA0)
    phi = phi_from_spatial_inertia(M_LOAD)
    rows = {"reaction": [], "at_k": [], "step_start": []}
    last = [None]

    def monitor(root):
        p = plant.GetMyContextFromRoot(root)
        F = plant.get_reaction_forces_output_port().Eval(p)[int(weld.index())]
        rows["reaction"].append(np.concatenate([F.translational(), F.rotational()]))
        for name, imu in imus.items():
            c = imu.GetMyContextFromRoot(root)
            w = np.array(imu.gyro_output.Eval(c))
            # alpha as the estimator's "first" difference of the IMU's own gyro samples
            al = (w - last[0][name]) / H if last[0] else np.zeros(3)
            rows[name].append(data_matrix_from_proper(np.array(imu.accel_output.Eval(c)), w, al)
                              @ phi)
        last[0] = {name: np.array(imu.gyro_output.Eval(imu.GetMyContextFromRoot(root)))
                   for name, imu in imus.items()}
        return EventStatus.Succeeded()

    sim.set_monitor(monitor)
    sim.AdvanceTo(T)
    return {k: np.array(v)[5:] for k, v in rows.items()}


def test_the_imu_reads_in_the_frame_the_plant_step_was_evaluated_at():
    r = _spinning_load()
    f = {k: np.linalg.norm(r["reaction"][:, :3] - r[k][:, :3], axis=1)
         for k in ("at_k", "step_start")}
    tau = {k: np.linalg.norm(r["reaction"][:, 3:] - r[k][:, 3:], axis=1) for k in f}
    # as Drake's sensors give them, the weight is turned by omega h: about m g omega h
    # (0.10 N here; the spin slows under gravity, the median is ~0.09)
    skew = M_LOAD.get_mass() * 9.81 * OMEGA0 * H
    assert np.median(f["at_k"]) == pytest.approx(skew, rel=0.2)
    # in the step's start frame the rigid-body model holds to a few percent of that
    assert np.median(f["step_start"]) < 0.05 * skew
    assert np.median(tau["step_start"]) < 0.05 * np.median(tau["at_k"])


def test_the_step_start_frame_needs_one_sample_per_plant_step():
    with pytest.raises(ImuConfigError, match="plant_time_step"):
        ImuNoise(body_index=1, plant_time_step=0.001)
    with pytest.raises(ImuConfigError, match="plant_time_step"):
        ImuNoise(body_index=1)
    with pytest.raises(ImuConfigError, match="body_index"):
        ImuNoise(body_index=-2, plant_time_step=H)
    with pytest.raises(ImuConfigError, match="R_BI"):
        ImuNoise(body_index=1, plant_time_step=H, R_BI=np.ones((3, 3)))
