"""The whole cell as one Drake Diagram (shared/DESIGN.md, "The Diagram").

``build_cell(options)`` wires: MultibodyPlant + SceneGraph (RX60, F/T weld, gripper with
contact, bin, feeder, markers, Kinect mount, a settled pile) -> Kinect chain -> gripper
pose planner -> CellSupervisor -> OtgController + PD/inverse-dynamics tracking, the
pneumatic gripper and its driver, the inertial chain (F/T, IMU, encoder Kalman filter ->
estimator -> pose hypotheses and SKLD switch, see ``diagrams.inertial_chain``; in known
mode GraspClue feeds InertialPose the depth pixels around the planned grasp), and an
optional MeshcatVisualizer.  Returns a ``Cell`` with the diagram and handles.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddRigidHydroelasticProperties,
    Meshcat,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    ProximityProperties,
    Role,
    RoleAssign,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder

from diagrams import outer_grasp
from diagrams.cell_models import add_cell_models
from diagrams.kinect import KinectChain, KinectConfig, add_kinect
from diagrams.pile import Pile, PileConfig, generate_pile, part_body
from diagrams.render_scene import add_render_scene
from diagrams.ring_contact import add_ring_meshes, filter_ring_contact
from diagrams.robot_plant import RobotModel
from diagrams.sleep import PartSleeper, Seat, SleepConfig
from models.bins import bin_interior_bounds
from models.parts import PART_LIBRARY
from models.specs import GRIPPER, PISTON_ROD, GripperSpec
from systems.faults import FaultConfig
from systems.faults.insert import insert_faults
from systems.gripper.pneumatic import PneumaticGripper
from systems.kinect.meshes import make_meshes_renderable
from systems.motion.arm_control import ArmControlConfig, add_arm_controller, prepare_arm_pd
from systems.motion.excitation import ExcitationParams, estimation_excitation
from systems.motion.gripper_driver import GripperDriver
from systems.planner.planner_system import PLANNERS, GripperPosePlanner
from systems.planner.roi import bin_roi
from systems.planner.types import CameraIntrinsics, GraspMode, PlannerParams
from systems.supervisor.cell_supervisor import CellSupervisor
from systems.supervisor.grasp_clue import GraspClue
from systems.supervisor.state import SupervisorConfig
from systems.supervisor.truth import PlantTruth


class CellOptionsError(ValueError):
    """A cell option is out of range or of the wrong form."""


# Inner grasps (known mode) open the jaws against the known rod's big-end bore: a "hole"
# whose wall lies farther along the jaw axis than the bore's radius plus this margin on
# either side is not the bore.  With the full 65 mm opening the walls may stand 44.5 mm
# out: on seed 9's first attempt (session 5, empty_grasp) the only walls above the jaw
# tips were a neighbour's shank, the tips stopped 0.9 mm above a rod's ring without
# entering its bore and the jaws opened into the air to the stroke's end.  The margin
# covers a pixel (~2 mm at the bin), the centring error and the wall pixels' edge.
INNER_WALL_MARGIN = 0.006  # (assumed) [m]


# Inner grasps need the jaw tips epsilon_p_inner into the rim beside both jaws, measured
# from the top of the wall there (PlannerParams.inner_rim_depth), not from the annulus'
# reference height: seed 43's first attempt (B6) held a tilted rod with the tips 2.7 mm in.
INNER_RIM_DEPTH = True


# Known mode: an attempt whose depart lifted more than the known rod's weight (neighbours
# hooked into it) is aborted over the pile (SupervisorConfig.known_mass; results/bp).
ENTANGLED_CHECK = True


# A rearrangement's outer grasp only has to lift a rod a few centimetres and move it over
# the bin: a slip changes the pile as well.  So it is planned with a shallower minimum
# approach depth than a pick (10 mm, the inner grasps' epsilon_p, against 15) and without
# the friction-cone check (contact_obliquity).  Bin picking seed 43's pile had no outer
# pose either with the pick's settings: 3 too shallow (one at 14.8 mm), 2 oblique, 1 flat.
REARRANGE_PLANNING = {"epsilon_p": GRIPPER.epsilon_p_inner, "contact_obliquity": False}


# Known mode (inner grasps in the rods' bores, into the feeder): the jaw pads are softer,
# 3 MPa instead of the gripper model's 10 MPa, the fingers a cell would fit for this task.
# Measured on bin picking, seeds 0-199 (sessions 17-18, results/session18/README.md): the
# grasp-angle error 0.962 deg mean over 211 estimates against 1.071 over 212, the first
# attempts paired -0.096 +- 0.045 deg (145 pairs; the same sign on each 50-seed set), every
# rod seated.  Unknown mode keeps 10 MPa: with 3 MPa, unknown-objects seed 72's SAP solve
# failed when the closing jaws pressed two rods together (results/session18/README.md).
KNOWN_MODE_PAD_MODULUS = 3.0e6  # [Pa]


def jaw_pad_modulus(options: CellOptions) -> float | None:
    """The jaw pads' modulus [Pa] a cell of ``options`` uses, None for the model's own."""
    if options.jaw_pad_modulus is not None:
        return float(options.jaw_pad_modulus)
    return KNOWN_MODE_PAD_MODULUS if options.mode == "known" else None


def set_jaw_pad_modulus(plant: MultibodyPlant, scene_graph, robot: RobotModel,
                        modulus: float) -> None:
    """Give both jaws' compliant-hydroelastic collision geometry the modulus ``modulus``
    [Pa], every other property kept (``CellOptions.jaw_pad_modulus``)."""
    inspector = scene_graph.model_inspector()
    for joint in robot.jaw_joints:
        for g in plant.GetCollisionGeometriesForBody(joint.child_body()):
            old = inspector.GetProximityProperties(g)
            if not old.HasProperty("hydroelastic", "hydroelastic_modulus"):
                raise CellOptionsError(
                    f"jaw_pad_modulus: the gripper's jaw geometry {inspector.GetName(g)!r} "
                    "is not compliant-hydroelastic, so it has no modulus to set")
            new = ProximityProperties(old)
            new.UpdateProperty("hydroelastic", "hydroelastic_modulus", float(modulus))
            scene_graph.AssignRole(plant.get_source_id(), g, new, RoleAssign.kReplace)


def inner_planning_gripper(spec: GripperSpec, bore: float = PISTON_ROD.big_end_bore,
                           margin: float = INNER_WALL_MARGIN) -> GripperSpec:
    """``spec`` as Algorithm 1 plans inner grasps into the known part's bore: its
    ``opening_max`` (for inner grasps the reach, opening_max / 2 + jaw_x, within which a
    wall must stand on both sides of the closed jaws) is the opening that grips a bore of
    diameter ``bore`` [m] widened by ``margin`` [m] on each side, at most the gripper's
    own.  (The inner kernel, the footprints and the wall checks use the closed jaws only.)"""
    opening = min(bore - 2.0 * spec.jaw_size[0] + 2.0 * margin, spec.opening_max)
    if not (margin >= 0.0 and opening > spec.opening_min):
        raise CellOptionsError(f"inner planning opening must exceed opening_min = "
                               f"{spec.opening_min} m with a margin >= 0, got {opening} m "
                               f"from bore {bore} m and margin {margin} m")
    return dataclasses.replace(spec, opening_max=opening)


@dataclass
class CellOptions:
    """What to build (the scenario's cell-level choices)."""

    pile: PileConfig = field(default_factory=PileConfig)
    mode: str = "known"  # "known" (rods into the feeder) or "unknown" (into the drop bin)
    cycles: int = 1  # successful picks before the run ends
    user_parts_dir: str | None = None
    kinect: KinectConfig = field(default_factory=KinectConfig)
    estimation: bool = True  # build the inertial chain (known mode needs it)
    # Parts rigid-hydroelastic in the cell: part-part and part-bin contact falls back to
    # point contact (fast), part-jaw contact is a hydroelastic patch against the compliant
    # jaw pads (a stable grasp).  False keeps the parts' own (compliant) properties.
    rigid_parts: bool = True
    # The bins' collision slabs compliant-hydroelastic (the bin's material, 3e6 Pa) instead
    # of rigid, so a rigid part resting on a bin gets a contact patch, not one point: with
    # one point a box lying on the floor has no friction torque about the normal and spins
    # in place (results/u3/README.md, tests/diagrams/test_part_spin.py).  On since session
    # 5 (unknown objects, 105 trials: empty grasps 17 -> 6, results/session5/).
    compliant_bins: bool = True
    # The piston rods touch the bins through one rigid mesh per ring (the outline of its box
    # segments) instead of the 10 + 8 segments: ~150 instead of ~360 contact polygons for a
    # rod lying on the compliant floor, 2.1-2.3x less CPU per step (diagrams.ring_contact,
    # results/session25/README.md).  None (the default since session 26,
    # results/session26/README.md): on with compliant bins, off with rigid ones, where a mesh
    # would touch with its convex hull at one point (so True needs compliant_bins).
    # False: the segments' own contact, as in sessions 1-25.
    ring_meshes: bool | None = None
    # The jaw pads' hydroelastic modulus [Pa]; None: the mode's default,
    # KNOWN_MODE_PAD_MODULUS in known mode, the gripper model's own (10 MPa,
    # models.gripper.generate.JAW_HYDROELASTIC_MODULUS) in unknown mode.  See
    # KNOWN_MODE_PAD_MODULUS for why the two modes differ.
    jaw_pad_modulus: float | None = None
    sleep: SleepConfig = field(default_factory=SleepConfig)  # see diagrams.sleep
    # The Kinect renders a render-only SceneGraph posed only when it renders (see
    # diagrams.render_scene; the same images).  False: one SceneGraph whose renderer is
    # posed at every plant step (~0.8 ms per 2 ms step).
    lazy_render: bool = True
    # The IMU's vectors in the frame of the plant step's start, the frame the plant reports
    # the F/T reaction in (systems.sensors.imu, session 10); False: in the frame at the
    # sample, as Drake's Gyroscope and Accelerometer give them (sessions 1-9).  The cell's
    # estimator takes alpha as the step's own difference, which assumes True
    # (diagrams.inertial_chain.cell_estimator_config; results/session10/run_seeds.py with
    # ALPHA=second IMU_AT_K=1 runs session 9's pair).
    imu_step_start_frame: bool = True
    # Sinusoids in J4..J6 during the transfer (known mode); None: the default excitation
    # scaled to the hand joints' limits (systems.motion.excitation.default_excitation).
    excitation: ExcitationParams | None = None
    faults: FaultConfig | None = None  # fault injection (systems.faults), None: no faults
    # gripper-pose planner: "matched-filter" (Algorithm 1) or "antipodal" (the point-cloud
    # sampler of the manipulation package, outer grasps only; needs the 'bench' extra)
    planner: str = "matched-filter"
    # while no pose is available the arm moves to a standby pose near the bin, out of the
    # view (SupervisorConfig.standby); False: it waits at home (sessions 1-7).  None: on in
    # unknown mode, off in known mode (bin picking, seeds 0-49, the same code: 44 of 50
    # trials seated a rod with it, 48 without; 5 trials found no pose after a failure with
    # it, none without; cause not found: results/session8/README.md)
    standby: bool | None = None
    # known mode: when no inner grasp is valid (the run would end no_valid_pose) while rods
    # are left, up to this many rearrangements (SupervisorConfig.max_rearrangements): an
    # outer grasp planned by a second matched filter lifts a rod and releases it over the
    # bin's centre, turned a quarter turn, and picking goes on.  Ignored in unknown mode.
    # 4: bin picking, seeds 0-99 (session 12): 5 trials rearranged, 4 of them then seated
    # a rod after 1; seed 81 found no pose after 2 (the first one's grasp was empty) and
    # seats its rod after 3 (session 15; 2 with the known mode's 3 MPa pads, session 19,
    # where seeds 0-199 rearrange up to 4 times, seed 160).  A trial that never needs the
    # limit is unchanged.
    rearrangements: int = 4
    # unknown mode (outer grasps): PlannerParams.max_lever, the largest lever of a planned
    # pose (G to the centroid of the object's visible top along G_y) [m]; None: no check
    # (Algorithm 1 as in the paper).  Default diagrams.outer_grasp.MAX_LEVER.
    max_lever: float | None = outer_grasp.MAX_LEVER
    random_seed: int = 0

    @property
    def uses_ring_meshes(self) -> bool:
        """Whether the rods touch the bins through their ring meshes (``ring_meshes``
        resolved: None is on with compliant bins)."""
        return self.compliant_bins if self.ring_meshes is None else bool(self.ring_meshes)

    def validate(self) -> None:
        if not (self.ring_meshes is None or isinstance(self.ring_meshes, bool)):
            raise CellOptionsError(f"ring_meshes must be None, True or False, got "
                                   f"{self.ring_meshes!r}")
        if self.ring_meshes and not self.compliant_bins:
            raise CellOptionsError("ring_meshes needs compliant_bins: against a rigid bin a "
                                   "ring mesh touches with its convex hull at one point "
                                   "(leave ring_meshes None: off with rigid bins)")
        if self.mode not in ("known", "unknown"):
            raise CellOptionsError(f"mode must be 'known' or 'unknown', got {self.mode!r}")
        if not (isinstance(self.cycles, int) and self.cycles >= 1):
            raise CellOptionsError(f"cycles must be an int >= 1, got {self.cycles!r}")
        if self.planner not in PLANNERS:
            raise CellOptionsError(f"planner must be one of {PLANNERS}, got {self.planner!r}")
        if self.planner == "antipodal" and self.mode == "known":
            raise CellOptionsError("planner 'antipodal' plans outer grasps only; the known "
                                   "mode grasps the rods' bores from inside: use mode "
                                   "'unknown'")
        if not (isinstance(self.rearrangements, int) and self.rearrangements >= 0):
            raise CellOptionsError(f"rearrangements must be an int >= 0, got "
                                   f"{self.rearrangements!r}")
        if self.max_lever is not None and not (
                isinstance(self.max_lever, int | float) and not isinstance(self.max_lever, bool)
                and math.isfinite(self.max_lever) and self.max_lever > 0):
            raise CellOptionsError(f"max_lever must be None or a finite number > 0 [m], got "
                                   f"{self.max_lever!r}")
        if self.jaw_pad_modulus is not None and not (
                isinstance(self.jaw_pad_modulus, int | float)
                and not isinstance(self.jaw_pad_modulus, bool)
                and math.isfinite(self.jaw_pad_modulus) and self.jaw_pad_modulus > 0):
            raise CellOptionsError(f"jaw_pad_modulus must be None or a finite number > 0 "
                                   f"[Pa], got {self.jaw_pad_modulus!r}")
        if self.mode == "known":
            check_inner_grasp_fits(GRIPPER)
        self.pile.validate()
        self.kinect.validate()


def check_inner_grasp_fits(gripper: GripperSpec) -> None:
    """Raise CellOptionsError unless ``gripper``'s closed jaws fit the piston rod's big-end
    bore and its open jaws reach the bore's wall (the known mode's inner grasp)."""
    jx, jy, _ = gripper.jaw_size
    closed = math.hypot(gripper.opening_min + 2.0 * jx, jy)
    if closed >= PISTON_ROD.big_end_bore:
        raise CellOptionsError(
            f"the gripper's closed jaws ({1e3 * closed:.1f} mm across the diagonal of "
            f"opening_min + 2 jaw_size[0] by jaw_size[1]) do not fit the rod's "
            f"{1e3 * PISTON_ROD.big_end_bore:.0f} mm big-end bore: the known mode's inner "
            "grasp needs them smaller (or use mode 'unknown')")
    if gripper.opening_max + 2.0 * jx <= PISTON_ROD.big_end_bore:
        raise CellOptionsError(
            f"the gripper's open jaws (opening_max + 2 jaw_size[0] = "
            f"{1e3 * (gripper.opening_max + 2.0 * jx):.1f} mm) do not reach the rod's "
            f"{1e3 * PISTON_ROD.big_end_bore:.0f} mm big-end bore wall (known mode)")


@dataclass
class Cell:
    diagram: Diagram
    plant: MultibodyPlant
    robot: RobotModel
    pile: Pile
    part_instances: list
    kinect: KinectChain
    planner: GripperPosePlanner
    supervisor: CellSupervisor
    otg: object
    arm: object  # ArmController; it owns the control plant InverseDynamics refers to
    meshcat_visualizer: MeshcatVisualizer | None
    options: CellOptions
    estimation: object | None = None
    sleeper: PartSleeper | None = None
    grasp_clue: GraspClue | None = None  # known mode: the image clue for InertialPose


def make_parts_rigid(plant: MultibodyPlant, scene_graph, instances) -> None:
    """Replace each part's compliant-hydroelastic properties by rigid ones (keeping the
    friction and point-contact material), see ``CellOptions.rigid_parts``."""
    inspector = scene_graph.model_inspector()
    for m in instances:
        for g in plant.GetCollisionGeometriesForBody(part_body(plant, m)):
            old = inspector.GetProximityProperties(g)
            new = ProximityProperties()
            if old.HasGroup("material"):
                for key, value in old.GetPropertiesInGroup("material").items():
                    new.AddProperty("material", key, value.get_value())
            hint = 0.005
            if old.HasProperty("hydroelastic", "resolution_hint"):
                hint = old.GetProperty("hydroelastic", "resolution_hint")
            AddRigidHydroelasticProperties(hint, new)
            scene_graph.AssignRole(plant.get_source_id(), g, new, RoleAssign.kReplace)


BIN_INSTANCES = ("bin", "drop_bin")


def make_bins_compliant(plant: MultibodyPlant, scene_graph,
                        modulus: float = 3.0e6) -> None:
    """Give the bins' collision geometry compliant-hydroelastic properties (keeping their
    friction and point-contact material), see ``CellOptions.compliant_bins``."""
    inspector = scene_graph.model_inspector()
    for name in BIN_INSTANCES:
        if not plant.HasModelInstanceNamed(name):
            continue
        for b in plant.GetBodyIndices(plant.GetModelInstanceByName(name)):
            for g in plant.GetCollisionGeometriesForBody(plant.get_body(b)):
                old = inspector.GetProximityProperties(g)
                new = ProximityProperties()
                if old.HasGroup("material"):
                    for key, value in old.GetPropertiesInGroup("material").items():
                        new.AddProperty("material", key, value.get_value())
                AddCompliantHydroelasticProperties(0.01, modulus, new)
                scene_graph.AssignRole(plant.get_source_id(), g, new, RoleAssign.kReplace)


def feeder_seat() -> Seat:
    """The feeder's seat for the sleeper's seat rule (``diagrams.sleep``): a rod whose origin
    is within 30 mm of its defined pose (the accounting's "on the feeder"), the jaw tips
    5 mm above its top face."""
    from models.fixtures.feeder import X_WO_feeder
    from models.specs import PISTON_ROD

    return Seat(tuple(X_WO_feeder().translation()), radius=0.03,
                clearance=PISTON_ROD.ring_thickness / 2 + 0.005)


def cell_excitation(limits) -> ExcitationParams:
    """The estimation trajectory's sinusoids: 1.5 / 2.0 / 2.5 Hz in J4..J6 (the frequencies
    of the inertial benchmark's rig) superposed on the plain transfer, amplitudes fitted
    into the joints' headroom by the OTG (``systems.motion.excitation.estimation_excitation``;
    ``limits`` are the OTG's own, so the fit needs no copy of them)."""
    del limits
    return estimation_excitation()


def build_cell(options: CellOptions, meshcat: Meshcat | None = None,
               pile: Pile | None = None) -> Cell:
    """Build the cell's Diagram (see the module docstring)."""
    options.validate()
    pile = generate_pile(options.pile, options.user_parts_dir) if pile is None else pile
    builder = DiagramBuilder()
    models = add_cell_models(builder, pile)
    plant, scene_graph, robot = models.plant, models.scene_graph, models.robot
    instances = models.part_instances
    for m, X in zip(instances, pile.X_WO):
        plant.SetDefaultFloatingBaseBodyPose(part_body(plant, m), X)
    # a parallel gripper's jaws are mechanically synchronised
    plant.AddCouplerConstraint(robot.jaw_joints[0], robot.jaw_joints[1], 1.0, 0.0)
    prepare_arm_pd(plant, robot)
    rods = [m for m, spec in zip(instances, pile.specs) if spec.name == "piston_rod"]
    if options.uses_ring_meshes:
        add_ring_meshes(plant, scene_graph, rods)
    plant.Finalize()
    if options.rigid_parts:
        make_parts_rigid(plant, scene_graph, instances)
    if options.compliant_bins:
        make_bins_compliant(plant, scene_graph)
    if options.uses_ring_meshes:
        filter_ring_contact(plant, scene_graph, rods,
                            [plant.GetModelInstanceByName(name) for name in BIN_INSTANCES
                             if plant.HasModelInstanceNamed(name)])
    pad_modulus = jaw_pad_modulus(options)
    if pad_modulus is not None:
        set_jaw_pad_modulus(plant, scene_graph, robot, pad_modulus)

    sup_cfg = SupervisorConfig(mode=options.mode,
                               grasp="inner" if options.mode == "known" else "outer",
                               max_cycles=options.cycles,
                               standby=options.mode == "unknown" if options.standby is None
                               else bool(options.standby),
                               known_mass=PART_LIBRARY["piston_rod"].mass
                               if options.mode == "known" and ENTANGLED_CHECK else None,
                               max_rearrangements=options.rearrangements
                               if options.mode == "known" else 0)
    q0 = np.asarray(sup_cfg.home_q)
    for name, qi in zip(robot.arm_joint_names, q0):
        plant.GetJointByName(name, robot.rx60).set_default_angle(qi)
    arm = add_arm_controller(builder, plant, robot, ArmControlConfig(), q0=q0)

    # gripper: pneumatic actuator and its driver
    inner = sup_cfg.grasp == "inner"
    pneu = builder.AddNamedSystem("pneumatic_gripper", PneumaticGripper(initially_closed=inner))
    driver = builder.AddNamedSystem("gripper_driver", GripperDriver(closed_initially=inner))
    jaw_state = plant.get_state_output_port(robot.gripper)
    builder.Connect(jaw_state, pneu.get_jaw_state_input_port())
    builder.Connect(jaw_state, driver.jaw_state_port)
    builder.Connect(pneu.get_jaw_forces_output_port(),
                    plant.get_actuation_input_port(robot.gripper))
    builder.Connect(driver.valve_command_port, pneu.get_command_input_port())
    if inner:
        for j in robot.jaw_joints:
            j.set_default_translation(GRIPPER.opening_min / 2)

    # vision: Kinect chain and Algorithm 1
    render_sg = scene_graph
    if options.lazy_render:
        make_meshes_renderable(scene_graph, plant.get_source_id())
        render_sg = add_render_scene(builder, plant, scene_graph,
                                     options.kinect.renderer_name).scene_graph
    kinect = add_kinect(builder, plant, render_sg, options.kinect)
    intrinsics = CameraIntrinsics(kinect.intrinsics.fx, kinect.intrinsics.fy,
                                  kinect.intrinsics.cx, kinect.intrinsics.cy,
                                  kinect.intrinsics.width, kinect.intrinsics.height)
    params = PlannerParams(mode=GraspMode.INNER if inner else GraspMode.OUTER,
                           epsilon_p=GRIPPER.epsilon_p_inner if inner else GRIPPER.epsilon_p,
                           roi=bin_roi(kinect.X_WC_value, intrinsics),
                           container=tuple(tuple(c) for c in bin_interior_bounds()),
                           inner_rim_depth=inner and INNER_RIM_DEPTH,
                           max_lever=None if inner else options.max_lever,
                           random_seed=options.random_seed)
    if options.planner == "antipodal":
        from systems.planner.antipodal_system import AntipodalParams, AntipodalPlanner

        planner_system = AntipodalPlanner(intrinsics, GRIPPER,
                                          AntipodalParams(random_seed=options.random_seed),
                                          kinect.X_WC_value)
    else:
        # outer grasps are planned with a margin around the jaws (diagrams.outer_grasp),
        # inner ones for the known rod's bore (inner_planning_gripper)
        planning = inner_planning_gripper(GRIPPER) if inner else \
            outer_grasp.planning_gripper(GRIPPER)
        planner_system = GripperPosePlanner(intrinsics, planning, params,
                                            kinect.X_WC_value, keep_debug=False)
    planner = builder.AddNamedSystem("gripper_pose_planner", planner_system)
    builder.Connect(kinect.X_WC, planner.get_X_WC_input_port())

    # supervisor
    X_BG = robot.gripper_frame.GetFixedPoseInBodyFrame()
    truth = PlantTruth({plant.GetModelInstanceName(m): int(part_body(plant, m).index())
                        for m in instances}, int(robot.gripper_frame.body().index()), X_BG)
    excitation = options.excitation or cell_excitation(arm.otg.limits)
    sup = builder.AddNamedSystem("cell_supervisor", CellSupervisor(
        sup_cfg, truth, int(robot.ft_weld.index()), excitation,
        primitive_config=None if inner else outer_grasp.outer_primitive_config()))
    builder.Connect(sup.target_port, arm.target_input)
    builder.Connect(arm.q_desired, sup.q_port)
    builder.Connect(arm.status, sup.otg_port)
    builder.Connect(driver.gripper_state_port, sup.gripper_port)
    builder.Connect(sup.gripper_command_port, driver.command_port)
    builder.Connect(kinect.sequence, sup.kinect_port)
    builder.Connect(sup.acquire_port, kinect.acquire)
    builder.Connect(sup.request_port, planner.get_request_input_port())
    insert_faults(builder, {
        "depth": (kinect.depth_corrected, planner.get_depth_image_input_port()),
        "plan": (planner.get_best_pose_output_port(), sup.plan_port)}, options.faults)
    if sup_cfg.max_rearrangements > 0:
        # the rearrangements' outer grasps: Algorithm 1 on the same image, asked only when
        # no inner grasp was valid
        rearrange_params = dataclasses.replace(params, mode=GraspMode.OUTER,
                                               inner_rim_depth=False, max_lever=None,
                                               thin_wall_width=None,
                                               **REARRANGE_PLANNING)
        rearrange = builder.AddNamedSystem("rearrange_planner", GripperPosePlanner(
            intrinsics, outer_grasp.planning_gripper(GRIPPER), rearrange_params,
            kinect.X_WC_value, keep_debug=False))
        builder.ConnectToSame(planner.get_depth_image_input_port(),
                              rearrange.get_depth_image_input_port())
        builder.Connect(kinect.X_WC, rearrange.get_X_WC_input_port())
        builder.Connect(sup.rearrange_request_port, rearrange.get_request_input_port())
        builder.Connect(rearrange.get_best_pose_output_port(), sup.rearrange_plan_port)
    builder.Connect(plant.get_reaction_forces_output_port(), sup.forces_port)
    builder.Connect(plant.get_body_poses_output_port(), sup.poses_port)

    estimation, grasp_clue = None, None
    if options.estimation and options.mode == "known":
        from diagrams.inertial_chain import add_inertial_chain

        estimation = add_inertial_chain(builder, plant, robot, sup, options.random_seed,
                                        faults=options.faults,
                                        imu_step_start_frame=options.imu_step_start_frame)
        # the depth-image clue of the pose disambiguation: the image the grasp was planned
        # on (the planner's own depth input, faults included), latched at the approach start
        grasp_clue = builder.AddNamedSystem("grasp_clue", GraspClue(intrinsics))
        builder.ConnectToSame(planner.get_depth_image_input_port(), grasp_clue.depth_input)
        builder.Connect(kinect.X_WC, grasp_clue.X_WC_input)
        builder.Connect(sup.grasp_plan_port, grasp_clue.plan_input)
        builder.Connect(grasp_clue.clue_output, estimation.pose.clue_input)

    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat,
            MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1 / 30))
    diagram = builder.Build()
    diagram.set_name("bin_picking_cell")
    static = [plant.world_body()] + [plant.get_body(b) for name in ("bin", "drop_bin", "feeder")
                                     if plant.HasModelInstanceNamed(name)
                                     for b in plant.GetBodyIndices(
                                         plant.GetModelInstanceByName(name))]
    robot_bodies = tuple(plant.get_body(b) for m in (robot.rx60, robot.gripper)
                         for b in plant.GetBodyIndices(m))
    sleeper = PartSleeper(plant, scene_graph, instances, robot.gripper_frame, static,
                          options.sleep, seats=(feeder_seat(),), robot_bodies=robot_bodies)
    return Cell(diagram, plant, robot, pile, instances, kinect, planner, sup, arm.otg, arm,
                visualizer, options, estimation, sleeper, grasp_clue)
