"""Joint-level tracking of the OTG output.

Default, chosen by measurement (``benchmarks.motion``, ``tests/motion/test_tracking.py``):
the plant's PD-controlled actuators (implicit in SAP, so stiff gains are stable at 2 ms)
fed the OTG's desired (q, v), plus Drake's C++ ``InverseDynamics`` (computed torque
M(q) a_d + C(q, v) v - tau_g(q) on a control-model copy of the robot without the payload)
through the actuation input.  With a 0.4 kg part this tracks to about 0.2 mrad rms; PD
alone about 1 mrad, gravity compensation only about 0.7 mrad.  The alternative
``tracking="idc"`` (Drake's InverseDynamicsController, explicit) reaches about 0.45 mrad.
No Python runs per step except the OTG itself.

Timing: the plant's implicit PD reaches the OTG sample held during a step at the end of
that step (a one-cycle set-point delay, as in a real joint controller); the IDC's
feed-forward aims at the sample's own time.  ``tracking_rig.tracking_errors`` measures
each against its own timing.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.controllers import InverseDynamics, InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain, Multiplexer

from diagrams.robot_plant import RobotModel, add_robot, set_arm_pd_gains
from systems.motion.otg import OtgController
from systems.motion.otg_core import MotionLimits

FEEDFORWARD_MODES = ("inverse_dynamics", "gravity", "none")
TRACKING_MODES = ("plant_pd", "idc")


class ArmControlConfigError(ValueError):
    """An arm-control parameter (gains, feed-forward mode) has the wrong form."""


@dataclass
class ArmControlConfig:
    """Arm tracking parameters (YAML-loadable with ``yaml_load_typed``)."""

    kp: list[float] = field(
        default_factory=lambda: [3.0e4, 3.0e4, 1.5e4, 2.0e3, 2.0e3, 1.0e3])  # [N m/rad]
    kd: list[float] = field(
        default_factory=lambda: [6.0e2, 6.0e2, 3.0e2, 2.0e1, 2.0e1, 8.0])  # [N m s/rad]
    feedforward: str = "inverse_dynamics"  # one of FEEDFORWARD_MODES (for "plant_pd")
    dt: float = 0.002  # OTG cycle [s]
    # "plant_pd": the plant's implicit PD actuators (kp, kd) + feed-forward; "idc": Drake's
    # InverseDynamicsController (explicit, acceleration-level gains idc_kp, idc_kd).
    tracking: str = "plant_pd"
    idc_kp: list[float] = field(default_factory=lambda: [1.0e4] * 6)  # [1/s^2] (100 rad/s)
    idc_kd: list[float] = field(default_factory=lambda: [2.0e2] * 6)  # [1/s] (critical)

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ArmControlConfigError if a field has the wrong form (also after YAML)."""
        for name in ("kp", "kd", "idc_kp", "idc_kd"):
            g = np.asarray(getattr(self, name), dtype=float)
            if g.shape != (6,) or np.any(~np.isfinite(g)) or np.any(g < 0):
                raise ArmControlConfigError(f"ArmControlConfig.{name} must be 6 gains >= 0")
        if self.feedforward not in FEEDFORWARD_MODES:
            raise ArmControlConfigError(
                f"ArmControlConfig.feedforward must be one of {FEEDFORWARD_MODES}")
        if self.tracking not in TRACKING_MODES:
            raise ArmControlConfigError(
                f"ArmControlConfig.tracking must be one of {TRACKING_MODES}")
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
                   cfg: ArmControlConfig | None = None) -> None:
    """Give the six arm actuators PD gains (call before ``plant.Finalize()``)."""
    cfg = ArmControlConfig() if cfg is None else cfg
    cfg.validate()
    if plant.is_finalized():
        raise ArmControlConfigError("prepare_arm_pd must be called before plant.Finalize()")
    set_arm_pd_gains(plant, robot, np.asarray(cfg.kp, dtype=float),
                     np.asarray(cfg.kd, dtype=float))


def _selection(names_from: list[str], names_to: list[str]) -> np.ndarray:
    """Matrix S with x_to = S x_from, matching entries by name."""
    S = np.zeros((len(names_to), len(names_from)))
    for i, n in enumerate(names_to):
        S[i, names_from.index(n)] = 1.0
    return S


def _control_plant() -> MultibodyPlant:
    """A continuous-time copy of the robot (arm + sensor + gripper, no payload)."""
    control_plant = MultibodyPlant(0.0)
    add_robot(control_plant, Parser(control_plant))
    control_plant.Finalize()
    return control_plant


class _Wiring:
    """Maps between the cell plant's per-instance ports and the control plant's order."""

    def __init__(self, builder, plant, robot, ctrl):
        self.b, self.plant, self.robot, self.ctrl = builder, plant, robot, ctrl
        self.x_names = (plant.GetStateNames(robot.rx60, add_model_instance_prefix=True)
                        + plant.GetStateNames(robot.gripper, add_model_instance_prefix=True))
        self.ctrl_x = ctrl.GetStateNames(add_model_instance_prefix=True)
        self.ctrl_v = ctrl.GetVelocityNames(add_model_instance_prefix=True)
        self.arm_v = plant.GetVelocityNames(robot.rx60, add_model_instance_prefix=True)

    def state(self, arm_state_port: OutputPort) -> OutputPort:
        """[arm x (12) from ``arm_state_port``; actual jaw x (4)] in control-plant order."""
        mux = self.b.AddSystem(Multiplexer([12, len(self.x_names) - 12]))
        self.b.Connect(arm_state_port, mux.get_input_port(0))
        self.b.Connect(self.plant.get_state_output_port(self.robot.gripper),
                       mux.get_input_port(1))
        reorder = self.b.AddSystem(MatrixGain(_selection(self.x_names, self.ctrl_x)))
        self.b.Connect(mux.get_output_port(), reorder.get_input_port())
        return reorder.get_output_port()

    def acceleration(self, arm_accel_port: OutputPort) -> OutputPort:
        """[arm a (6); zero jaw acceleration] in control-plant order."""
        n_jaw = len(self.ctrl_v) - 6
        mux = self.b.AddSystem(Multiplexer([6, n_jaw]))
        self.b.Connect(arm_accel_port, mux.get_input_port(0))
        zero = self.b.AddSystem(ConstantVectorSource(np.zeros(n_jaw)))
        self.b.Connect(zero.get_output_port(), mux.get_input_port(1))
        names = self.arm_v + [n for n in self.ctrl_v if n not in self.arm_v]
        order = self.b.AddSystem(MatrixGain(_selection(names, self.ctrl_v)))
        self.b.Connect(mux.get_output_port(), order.get_input_port())
        return order.get_output_port()

    def actuate_arm(self, generalized_force_port: OutputPort) -> None:
        pick = self.b.AddSystem(MatrixGain(_selection(self.ctrl_v, self.arm_v)))
        self.b.Connect(generalized_force_port, pick.get_input_port())
        self.b.Connect(pick.get_output_port(),
                       self.plant.get_actuation_input_port(self.robot.rx60))


def add_arm_controller(builder: DiagramBuilder, plant: MultibodyPlant, robot: RobotModel,
                       cfg: ArmControlConfig | None = None, q0=None,
                       limits: MotionLimits | None = None) -> ArmController:
    """Add the OTG and the tracking controller, wired to ``plant`` (finalized; for the
    "plant_pd" tracking with PD gains set by ``prepare_arm_pd``); returns the ports the
    supervisor needs."""
    cfg = ArmControlConfig() if cfg is None else cfg
    cfg.validate()
    if not plant.is_finalized():
        raise ArmControlConfigError("add_arm_controller needs a finalized plant")
    actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(robot.rx60)]
    if [a.joint().name() for a in actuators] != list(robot.arm_joint_names):
        raise ArmControlConfigError("the arm actuators must be ordered J1..J6")
    if cfg.tracking == "plant_pd" and not all(a.has_controller() for a in actuators):
        raise ArmControlConfigError("the arm actuators have no PD gains: call prepare_arm_pd "
                                    "before plant.Finalize()")
    if limits is None:  # q, v limits from the model; a, j (assumed) from models/specs.py
        limits = MotionLimits.from_plant(plant, robot)
    otg = builder.AddNamedSystem("otg", OtgController(limits, cfg.dt, q0))
    control_plant = None
    if cfg.tracking == "idc":
        control_plant = _control_plant()
        w = _Wiring(builder, plant, robot, control_plant)
        n = control_plant.num_velocities()
        gains = [np.ones(n) * 0.0 for _ in range(3)]
        arm_idx = [w.ctrl_v.index(name) for name in w.arm_v]
        gains[0][arm_idx], gains[2][arm_idx] = cfg.idc_kp, cfg.idc_kd
        idc = builder.AddNamedSystem("arm_idc", InverseDynamicsController(
            control_plant, gains[0], gains[1], gains[2], True))
        builder.Connect(w.state(plant.get_state_output_port(robot.rx60)),
                        idc.get_input_port_estimated_state())
        builder.Connect(w.state(otg.state_desired_port), idc.get_input_port_desired_state())
        builder.Connect(w.acceleration(otg.a_desired_port),
                        idc.get_input_port_desired_acceleration())
        w.actuate_arm(idc.get_output_port_control())
    else:
        builder.Connect(otg.state_desired_port, plant.get_desired_state_input_port(robot.rx60))
        if cfg.feedforward == "none":
            zero = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
            builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(robot.rx60))
        else:
            control_plant = _control_plant()
            w = _Wiring(builder, plant, robot, control_plant)
            mode = (InverseDynamics.InverseDynamicsMode.kInverseDynamics
                    if cfg.feedforward == "inverse_dynamics"
                    else InverseDynamics.InverseDynamicsMode.kGravityCompensation)
            inv = builder.AddNamedSystem("arm_feedforward", InverseDynamics(control_plant, mode))
            builder.Connect(w.state(plant.get_state_output_port(robot.rx60)),
                            inv.get_input_port_estimated_state())
            if cfg.feedforward == "inverse_dynamics":
                builder.Connect(w.acceleration(otg.a_desired_port),
                                inv.get_input_port_desired_acceleration())
            w.actuate_arm(inv.get_output_port_generalized_force())
    return ArmController(otg, otg.get_target_input_port(), otg.q_desired_port,
                         otg.v_desired_port, otg.a_desired_port, otg.target_reached_port,
                         otg.status_port, control_plant)
