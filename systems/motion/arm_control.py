"""Joint-level tracking of the OTG output: the plant's PD actuators plus a feed-forward.

Chosen by measurement (``benchmarks.motion``, ``tests/motion/test_tracking.py``): the
plant's PD-controlled actuators (implicit in SAP, so stiff gains are stable at 2 ms) fed
the OTG's desired (q, v), plus Drake's C++ ``InverseDynamics`` (computed torque
M(q) a_d + C(q, v) v - tau_g(q) on a control-model copy of the robot without the payload)
through the actuation input.  No Python runs per step except the OTG itself.

Timing: the plant's step [t_k, t_k+1] uses the OTG sample held during that step, so the
measured joint angle at t_k+1 tracks the sample the OTG produced at t_k-1 (a one-cycle
set-point delay, as in a real joint controller).  Tracking error is measured against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain, Multiplexer

from diagrams.robot_plant import RobotModel, add_robot
from systems.motion.otg import OtgController
from systems.motion.otg_core import MotionLimits

FEEDFORWARD_MODES = ("inverse_dynamics", "gravity", "none")


class ArmControlConfigError(ValueError):
    """An arm-control parameter (gains, feed-forward mode) has the wrong form."""


@dataclass(frozen=True)
class ArmControlConfig:
    kp: tuple[float, ...] = (3.0e4, 3.0e4, 1.5e4, 2.0e3, 2.0e3, 1.0e3)  # [N m/rad]
    kd: tuple[float, ...] = (6.0e2, 6.0e2, 3.0e2, 2.0e1, 2.0e1, 8.0)  # [N m s/rad]
    feedforward: str = "inverse_dynamics"  # one of FEEDFORWARD_MODES
    dt: float = 0.002  # OTG cycle [s]

    def __post_init__(self):
        for name in ("kp", "kd"):
            g = np.asarray(getattr(self, name), dtype=float)
            if g.shape != (6,) or np.any(~np.isfinite(g)) or np.any(g < 0):
                raise ArmControlConfigError(f"ArmControlConfig.{name} must be 6 gains >= 0")
        if self.feedforward not in FEEDFORWARD_MODES:
            raise ArmControlConfigError(
                f"ArmControlConfig.feedforward must be one of {FEEDFORWARD_MODES}")
        if not self.dt > 0:
            raise ArmControlConfigError("ArmControlConfig.dt [s] must be > 0")


@dataclass
class ArmController:
    """What the supervisor uses; all ports belong to the enclosing builder's systems."""

    otg: OtgController
    target_input: InputPort  # AbstractValue of JointTarget
    q_desired: OutputPort
    v_desired: OutputPort
    a_desired: OutputPort
    target_reached: OutputPort
    status: OutputPort  # AbstractValue of OtgState
    control_plant: MultibodyPlant | None


def prepare_arm_pd(plant: MultibodyPlant, robot: RobotModel,
                   cfg: ArmControlConfig = ArmControlConfig()) -> None:
    """Give the six arm actuators PD gains (call before ``plant.Finalize()``)."""
    if plant.is_finalized():
        raise ArmControlConfigError("prepare_arm_pd must be called before plant.Finalize()")
    # (diagrams.robot_plant.set_arm_pd_gains calls GetJointActuatorIndices, which is empty
    # before Finalize in Drake 1.58, so the actuators are looked up by index here.)
    by_joint = {}
    for i in range(plant.num_actuators()):
        actuator = plant.get_joint_actuator(JointActuatorIndex(i))
        if actuator.model_instance() == robot.rx60:
            by_joint[actuator.joint().name()] = actuator
    for k, name in enumerate(robot.arm_joint_names):
        if name not in by_joint:
            raise ArmControlConfigError(f"no actuator for arm joint {name}")
        by_joint[name].set_controller_gains(PdControllerGains(p=cfg.kp[k], d=cfg.kd[k]))


def _selection(names_from: list[str], names_to: list[str]) -> np.ndarray:
    """Matrix S with x_to = S x_from, matching entries by name."""
    S = np.zeros((len(names_to), len(names_from)))
    for i, n in enumerate(names_to):
        S[i, names_from.index(n)] = 1.0
    return S


def add_arm_controller(builder: DiagramBuilder, plant: MultibodyPlant, robot: RobotModel,
                       cfg: ArmControlConfig = ArmControlConfig(), q0=None,
                       limits: MotionLimits | None = None) -> ArmController:
    """Add the OTG and the feed-forward, wired to ``plant`` (finalized, PD gains set by
    ``prepare_arm_pd``); returns the ports the supervisor needs."""
    if not plant.is_finalized():
        raise ArmControlConfigError("add_arm_controller needs a finalized plant")
    actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(robot.rx60)]
    if [a.joint().name() for a in actuators] != list(robot.arm_joint_names):
        raise ArmControlConfigError("the arm actuators must be ordered J1..J6")
    if not all(a.has_controller() for a in actuators):
        raise ArmControlConfigError("the arm actuators have no PD gains: call prepare_arm_pd "
                                    "before plant.Finalize()")
    otg = builder.AddNamedSystem("otg", OtgController(limits, cfg.dt, q0))
    builder.Connect(otg.state_desired_port, plant.get_desired_state_input_port(robot.rx60))
    control_plant = None
    if cfg.feedforward == "none":
        zero = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
        builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(robot.rx60))
    else:
        control_plant = MultibodyPlant(0.0)
        add_robot(control_plant, Parser(control_plant))
        control_plant.Finalize()
        nq = control_plant.num_positions()
        mode = (InverseDynamics.InverseDynamicsMode.kInverseDynamics
                if cfg.feedforward == "inverse_dynamics"
                else InverseDynamics.InverseDynamicsMode.kGravityCompensation)
        inv = builder.AddNamedSystem("arm_feedforward", InverseDynamics(control_plant, mode))
        # estimated state [rx60 x (12); gripper x (4)] -> control-plant state order
        names = (plant.GetStateNames(robot.rx60, add_model_instance_prefix=True)
                 + plant.GetStateNames(robot.gripper, add_model_instance_prefix=True))
        ctrl_names = control_plant.GetStateNames(add_model_instance_prefix=True)
        mux = builder.AddSystem(Multiplexer([12, len(names) - 12]))
        builder.Connect(plant.get_state_output_port(robot.rx60), mux.get_input_port(0))
        builder.Connect(plant.get_state_output_port(robot.gripper), mux.get_input_port(1))
        reorder = builder.AddSystem(MatrixGain(_selection(names, ctrl_names)))
        builder.Connect(mux.get_output_port(), reorder.get_input_port())
        builder.Connect(reorder.get_output_port(), inv.get_input_port_estimated_state())
        v_names = control_plant.GetVelocityNames(add_model_instance_prefix=True)
        arm_names = plant.GetVelocityNames(robot.rx60, add_model_instance_prefix=True)
        if cfg.feedforward == "inverse_dynamics":
            acc_mux = builder.AddSystem(Multiplexer([6, nq - 6]))
            builder.Connect(otg.a_desired_port, acc_mux.get_input_port(0))
            jaw_zero = builder.AddSystem(ConstantVectorSource(np.zeros(nq - 6)))
            builder.Connect(jaw_zero.get_output_port(), acc_mux.get_input_port(1))
            acc_order = builder.AddSystem(MatrixGain(
                _selection(arm_names + [n for n in v_names if n not in arm_names], v_names)))
            builder.Connect(acc_mux.get_output_port(), acc_order.get_input_port())
            builder.Connect(acc_order.get_output_port(),
                            inv.get_input_port_desired_acceleration())
        pick = builder.AddSystem(MatrixGain(_selection(v_names, arm_names)))
        builder.Connect(inv.get_output_port_generalized_force(), pick.get_input_port())
        builder.Connect(pick.get_output_port(), plant.get_actuation_input_port(robot.rx60))
    return ArmController(otg, otg.get_target_input_port(), otg.q_desired_port,
                         otg.v_desired_port, otg.a_desired_port, otg.target_reached_port,
                         otg.status_port, control_plant)
