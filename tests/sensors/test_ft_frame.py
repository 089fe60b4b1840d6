"""The F/T reading and the IMU share the sensor frame of the sample (session 10).

A discrete MultibodyPlant reports the reaction of the step k-1 -> k in the weld's child
frame as it was at k-1; Drake's Gyroscope and Accelerometer use the frame at k.  On a load
spinning at omega the two differ by the rotation omega h, so the weight alone is off by
about m |g| |omega| h.  ``ForceTorqueSensor(child_body_index=...)`` (``add_ft_sensor``)
re-expresses the reaction in the frame of the sample."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import RevoluteJoint, RotationalInertia, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus

from models.specs import FTSensorSpec
from systems.inertial.data_matrix import data_matrix, phi_from_spatial_inertia
from systems.sensors.ft_sensor import ForceTorqueSensor, FtSensorConfigError, add_ft_sensor

H = 0.002
QUIET = FTSensorSpec(force_noise_sigma=0.0, torque_noise_sigma=0.0, offset_force_max=0.0,
                     offset_torque_max=0.0)
M_LOAD = SpatialInertia.MakeFromCentralInertia(
    1.3, [0.02, -0.01, 0.08], RotationalInertia(0.004, 0.005, 0.003, 0.0002, -0.0001, 0.0003))
OMEGA0 = 4.0  # [rad/s], the load's initial spin about a horizontal axis


def _spinning_load(T=0.6):
    """(readings corrected, readings as reported, model wrench) at the sensor samples."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, H)
    # a heavy rotor on a horizontal axis keeps the spin nearly constant
    rotor = plant.AddRigidBody("rotor", SpatialInertia.SolidCylinderWithMass(
        20.0, 0.2, 0.05, [1.0, 0.0, 0.0]))
    joint = plant.AddJoint(RevoluteJoint("spin", plant.world_frame(), rotor.body_frame(),
                                         [1.0, 0.0, 0.0]))
    load = plant.AddRigidBody("load", M_LOAD)
    X_RS = RigidTransform(RollPitchYaw(0.3, -0.5, 0.9), [0.05, 0.1, -0.03])
    weld = plant.WeldFrames(rotor.body_frame(), load.body_frame(), X_RS)
    plant.Finalize()
    fixed = add_ft_sensor(builder, plant, weld, QUIET, name="ft_fixed")
    raw = builder.AddSystem(ForceTorqueSensor(weld.index(), QUIET))
    builder.Connect(plant.get_reaction_forces_output_port(), raw.reaction_forces_input)
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    joint.set_angular_rate(pc, OMEGA0)
    phi = phi_from_spatial_inertia(M_LOAD)
    g_W = plant.gravity_field().gravity_vector()
    kin, out_fixed, out_raw = [], [], []

    def monitor(root):
        p = plant.GetMyContextFromRoot(root)
        X = plant.EvalBodyPoseInWorld(p, load)
        V = plant.EvalBodySpatialVelocityInWorld(p, load)
        A = plant.get_body_spatial_accelerations_output_port().Eval(p)[int(load.index())]
        R_SW = X.rotation().inverse()
        kin.append(data_matrix(R_SW @ A.translational(), R_SW @ g_W, R_SW @ V.rotational(),
                               R_SW @ A.rotational()) @ phi)
        out_fixed.append(np.array(fixed.wrench_output.Eval(fixed.GetMyContextFromRoot(root))))
        out_raw.append(np.array(raw.wrench_output.Eval(raw.GetMyContextFromRoot(root))))
        return EventStatus.Succeeded()

    sim.set_monitor(monitor)
    sim.AdvanceTo(T)
    # (a sensor's output at a monitor call holds its sample of the plant as the monitor
    # sees it: the same call's kinematics)
    return np.array(out_fixed)[5:], np.array(out_raw)[5:], np.array(kin)[5:]


def test_the_reading_is_in_the_frame_of_the_sample():
    fixed, raw, model = _spinning_load()
    m, g = M_LOAD.get_mass(), 9.81
    err_raw = np.linalg.norm(raw[:, :3] - model[:, :3], axis=1)
    err_fixed = np.linalg.norm(fixed[:, :3] - model[:, :3], axis=1)
    # as reported, the weight is turned by omega h against the IMU's frame: m g omega h
    # (0.10 N here; the spin slows under gravity, the median is ~0.09)
    skew = m * g * OMEGA0 * H
    assert np.median(err_raw) == pytest.approx(skew, rel=0.2)
    # in the frame of the sample what is left is the step's own discretisation (~0.012 N:
    # the centripetal acceleration changes by omega h within a step)
    assert np.max(err_fixed) < 0.2 * skew
    # the torque about the frame's origin gets no worse (its residual, ~0.004 N m, is not
    # the frame's: it stays when the gyroscopic term takes omega at k-1 or mid-step)
    tau_raw = np.linalg.norm(raw[:, 3:] - model[:, 3:], axis=1)
    tau_fixed = np.linalg.norm(fixed[:, 3:] - model[:, 3:], axis=1)
    assert np.median(tau_fixed) <= np.median(tau_raw)


def test_the_frame_correction_needs_one_sample_per_plant_step():
    with pytest.raises(FtSensorConfigError, match="plant_time_step"):
        ForceTorqueSensor(0, child_body_index=1, plant_time_step=0.001)
    with pytest.raises(FtSensorConfigError, match="plant_time_step"):
        ForceTorqueSensor(0, child_body_index=1)
    with pytest.raises(FtSensorConfigError, match="child_body_index"):
        ForceTorqueSensor(0, child_body_index=-2, plant_time_step=H)
    with pytest.raises(FtSensorConfigError, match="R_BJc"):
        ForceTorqueSensor(0, child_body_index=1, plant_time_step=H, R_BJc=np.ones((3, 3)))
