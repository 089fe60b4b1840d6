"""Inertial grasp-pose estimation on the simulated RX60 carrying a piston rod (issue 5).

``python -m benchmarks.inertial [--trials N] [--seed S] [--transfer-time T]`` prints one
JSON object.  Per seeded trial: the rod lies on a pedestal (random yaw, flipped or not,
bore-centre offset, jaw depth); the RX60 (plant PD actuators, real MultibodyPlant
dynamics, hydroelastic contact) holds the gripper still and empty 20 mm above it while
the estimators calibrate the sensor offsets (the cell calibrates at its approach stops),
descends into the big-end bore, the jaws open inside it (the rod is held by contact and
friction only), then an excited transfer (lift and traverse with sinusoids in J4..J6,
``systems.motion.excitation``) starts.  RIV, RLS and RTLS run side by side on the same
F/T, IMU and encoder signals, each with its own SkldSwitch; at each estimator's switch
(or at the end of the window if it never switches) its phi-hat goes through
InertialPose and is compared with the rod's true pose in the gripper (from the plant).

The robot, F/T sensor and gripper are the cell's (``diagrams.robot_plant.add_robot``:
``models/gripper``, 12 x 14 mm jaws, 60 N per jaw, pad friction 0.8, coupled jaws).

Switch times are measured from the transfer start (they include ``estimate_delay``: the
estimators start once the depart has lifted the rod off the pedestal).  A trial's grasp
counts as ``held`` if the rod moved less than 2 deg and 2 mm in the gripper between the
estimation start and the evaluation; ``held_only`` repeats the statistics over those
trials and ``slipped`` lists the others (grasp failures, not estimation errors; they
stay in the top-level statistics).  ``goals_met`` checks the issue's goals (angle error
mean <= 1 deg, a switch within 0.6 s in every held trial).  Run halves in parallel with
``--first/--count/--rows-out`` and combine with ``--merge``; ``--trace-dt`` records the
estimates for ``benchmarks.inertial_tuning`` (the SKLD reference, on seed 0 only).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    MatrixGain,
    Saturation,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from diagrams.plant_config import BIN_CONTACT, cell_plant_config, proximity_properties
from diagrams.robot_plant import add_robot
from models.parts import PART_LIBRARY
from models.specs import GRIPPER
from systems.inertial.consistency import EstimateStatus
from systems.inertial.data_matrix import phi_from_parts
from systems.inertial.estimator_system import (
    EstimatorConfig,
    EstimatorMode,
    InertialParameterEstimator,
)
from systems.inertial.estimators import EstimatorMethod
from systems.inertial.pose import (
    DisambiguationParams,
    GraspType,
    ObjectModel,
    angle_about_approach,
)
from systems.inertial.pose_system import InertialPose
from systems.inertial.reference import rod_solid_points
from systems.inertial.skld import inertial_features
from systems.inertial.skld_system import SkldConfig, SkldSwitch
from systems.motion.arm_control import prepare_arm_pd
from systems.motion.excitation import ExcitationParams, excitation_offset
from systems.motion.ik import solve_ik_or_raise
from systems.motion.kinematics import make_pose, rot_z
from systems.sensors.encoder_kf import EncoderKalmanFilter
from systems.sensors.frame_kinematics import SensorFrameKinematics
from systems.sensors.ft_sensor import ForceTorqueSensor
from systems.sensors.imu import add_imu

METHODS = (EstimatorMethod.RIV, EstimatorMethod.RLS, EstimatorMethod.RTLS)


@dataclass(frozen=True)
class BenchConfig:
    n_trials: int = 50
    # seeds the trial draws and every sensor's noise; seed 0 is for tuning (the SKLD
    # reference and threshold, benchmarks.inertial_tuning), the reported benchmark uses 1
    random_seed: int = 1
    pedestal_top_z: float = 0.05  # [m]
    p_W_pick_xy: tuple = (0.42, 0.05)  # bore centre [m]
    place_offset: tuple = (-0.10, 0.20, 0.20)  # transfer displacement of G [m]
    # still and empty: offset calibration [s] (after the arm's start-up transient)
    # The gripper calibrates above the rod (as the cell does at its approach stops): with
    # the jaws already in the bore, the closed jaws (29 x 14 mm) touch the 36 mm bore's
    # facets when the bore is off the G axis by ~1 mm and the contact force corrupts the
    # offsets (seed 0: 2 of 10 estimates never consistent, mass 12 % off).
    t_calibrate: tuple = (0.08, 0.18)
    approach_height: float = 0.02  # G above the pick pose while calibrating [m]
    t_descend: tuple = (0.18, 0.33)  # straight descent into the bore (min jerk) [s]
    t_grip: float = 0.33  # jaws open inside the bore [s]
    t_transfer: float = 0.48  # transfer (estimation trajectory) starts [s]
    # the estimators start once the depart has lifted the rod off the pedestal: before
    # that the pedestal's contact forces pass through the rod into the F/T sensor, and the
    # rod may still re-seat in its bore (0.1 s, tuning seed 0, 10 trials, the cell's
    # gripper, offsets still calibrated in the bore: consistent ~0.03 s earlier, 8 instead
    # of 9 estimates consistent at all, angle errors alike)
    estimate_delay: float = 0.2  # [s]
    transfer_time: float = 1.2  # duration of the excited transfer [s]
    window: float = 0.8  # simulated time after the transfer start [s]
    close_force: float = 15.0  # jaw force while closed [N]
    excitation: ExcitationParams = field(default_factory=lambda: ExcitationParams(
        amplitude=(0.27, 0.155, 0.16), frequency=(1.5, 2.0, 2.5), phase=(0.0, 2.1, 4.2),
        ramp_time=0.1, min_duration=0.2))  # A (2 pi f)^2 ~ a_max, within j_max of J4..J6
    skld: SkldConfig = field(default_factory=SkldConfig)
    # method: per block; alpha as the plant step's own difference, as in the cell
    # (diagrams.inertial_chain.cell_estimator_config; session 10, 50 trials seed 1: RIV
    # 0.759 -> 0.691 deg, COM 2.03 -> 1.65 mm against "second", results/session10)
    estimator: EstimatorConfig = field(
        default_factory=lambda: EstimatorConfig(alpha_difference="first"))
    bore_offset_max: float = 0.0015  # bore centre off the G axis, uniform in x, y [m]
    # InertialPose: where the grasp leaves the bore centre across the jaws (y_G), 1 sigma:
    # its rms at the switch on the tuning seeds 0 and 2 (22 held trials: 1.2 mm; wider
    # than the drawn offset's bore_offset_max / sqrt(3) = 0.87 mm because the rod slides
    # across the jaws as they open).  With the model fit (ObjectModel with its mass) the
    # angle error mean there is 0.66 deg with 1.2 mm, 0.67 with 0.87 mm.
    pose: DisambiguationParams = field(default_factory=lambda: DisambiguationParams(
        hole_offset_sigma_y=0.0012))


@dataclass(frozen=True)
class Trial:
    seed: int
    theta: float  # rod yaw relative to the gripper's x axis [rad]
    flip: bool  # rod upside down
    offset_G: tuple  # bore centre offset from the G axis in G x, y [m]
    depth: float  # jaw tips below the rod's top face [m]
    pick_yaw: float  # gripper yaw about world z [rad]


def draw_trials(cfg: BenchConfig) -> list[Trial]:
    rng = np.random.default_rng(cfg.random_seed)
    return [Trial(int(rng.integers(2**31)), float(rng.uniform(-np.pi, np.pi)),
                  bool(rng.integers(2)),
                  tuple(rng.uniform(-cfg.bore_offset_max, cfg.bore_offset_max, 2)),
                  float(rng.uniform(0.008, 0.016)), float(rng.uniform(-0.6, 0.6)))
            for _ in range(cfg.n_trials)]


def _min_jerk(x):
    x = np.clip(x, 0.0, 1.0)
    return 10 * x**3 - 15 * x**4 + 6 * x**5


def _transfer_trajectory(cfg: BenchConfig, X_WG_pick: np.ndarray) -> PiecewisePolynomial:
    """Joint trajectory: hold above the pick pose, descend into the bore, hold, then lift +
    traverse with excitation."""
    q_pick = solve_ik_or_raise(X_WG_pick)
    dt = 0.004
    T_end = cfg.t_transfer + cfg.window + 0.1
    ts = np.arange(0.0, T_end + dt, dt)
    d = np.asarray(cfg.place_offset)
    qs, q_prev = [], q_pick
    for t in ts:
        tau = t - cfg.t_transfer
        X = X_WG_pick.copy()
        t0, t1 = cfg.t_descend
        X[2, 3] += cfg.approach_height * (1.0 - _min_jerk((t - t0) / (t1 - t0)))
        if tau > 0.0:
            s = _min_jerk(tau / cfg.transfer_time)
            s_lift = _min_jerk(tau / (0.5 * cfg.transfer_time))
            X[:3, 3] += np.array([d[0] * s, d[1] * s, d[2] * s_lift])
        q = solve_ik_or_raise(X, q_prev)
        q_prev = q
        q = q.copy()
        if tau > 0.0:
            q[3:6] += excitation_offset(cfg.excitation, tau, cfg.transfer_time)[0]
        qs.append(q)
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(ts, np.array(qs).T,
                                                                     np.zeros(6), np.zeros(6))


class _Schedule(LeafSystem):
    """Estimator mode and jaw forces as functions of time.

    """

    def __init__(self, cfg: BenchConfig):
        super().__init__()
        self._cfg = cfg
        self.mode_output = self.DeclareVectorOutputPort("mode", 1, self._mode)
        self.jaw_force_output = self.DeclareVectorOutputPort("jaw_forces", 2, self._force)

    def _mode(self, context, out: BasicVector):
        t, c = context.get_time(), self._cfg
        m = EstimatorMode.IDLE
        if c.t_calibrate[0] <= t < c.t_calibrate[1]:
            m = EstimatorMode.CALIBRATE
        elif t >= c.t_transfer + c.estimate_delay:
            m = EstimatorMode.ESTIMATE
        out.SetFromVector([float(m)])

    def _force(self, context, out: BasicVector):
        f = GRIPPER.grip_force if context.get_time() >= self._cfg.t_grip else \
            -self._cfg.close_force
        out.SetFromVector([f, f])


def build_rig(cfg: BenchConfig, trial: Trial):
    """The diagram and the handles of one trial."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    parser = Parser(plant)
    robot = add_robot(plant, parser)  # the cell's RX60, F/T sensor and gripper model
    rx60, gripper = robot.rx60, robot.gripper
    gspec = GRIPPER
    rod_spec = PART_LIBRARY["piston_rod"]
    (rod_inst,) = parser.AddModels(str(rod_spec.sdf))
    rod = plant.GetBodyByName("piston_rod", rod_inst)
    # pedestal under the bore and the COM (rotated with the rod), top at pedestal_top_z
    yaw_W = trial.pick_yaw + trial.theta
    R_ped = RotationMatrix.MakeZRotation(yaw_W)
    p_bore = np.array([*cfg.p_W_pick_xy, cfg.pedestal_top_z])
    ped_c = p_bore + R_ped @ np.array([0.02, 0.0, -0.02])
    X_WP = RigidTransform(R_ped, ped_c)
    plant.RegisterCollisionGeometry(plant.world_body(), X_WP, Box(0.10, 0.07, 0.04),
                                    "pedestal", proximity_properties(BIN_CONTACT))
    plant.RegisterVisualGeometry(plant.world_body(), X_WP, Box(0.10, 0.07, 0.04),
                                 "pedestal_v", np.array([0.5, 0.5, 0.5, 1.0]))
    prepare_arm_pd(plant, robot)
    # a parallel gripper's jaws are mechanically synchronised: without the coupler the
    # pair and the part float along the jaw axis under inertial loads
    plant.AddCouplerConstraint(robot.jaw_joints[0], robot.jaw_joints[1], 1.0, 0.0)
    plant.Finalize()

    # pick pose: G on the bore axis (with the trial's offset), approach = world -z
    R_WG = rot_z(trial.pick_yaw) @ np.diag([1.0, -1.0, -1.0])
    half_t = float(PART_LIBRARY["piston_rod"].aabb_O[1][2])  # half ring thickness [m]
    ring_top = cfg.pedestal_top_z + 2.0 * half_t
    p_WG = p_bore - R_WG @ np.array([*trial.offset_G, 0.0])
    p_WG[2] = ring_top - trial.depth
    X_WG_pick = make_pose(R_WG, p_WG)
    traj = _transfer_trajectory(cfg, X_WG_pick)
    src = builder.AddSystem(TrajectorySource(traj, output_derivative_order=1))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(rx60))
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(6))).get_output_port(),
                    plant.get_actuation_input_port(rx60))
    sched = builder.AddSystem(_Schedule(cfg))
    builder.Connect(sched.jaw_force_output, plant.get_actuation_input_port(gripper))

    # sensors
    ft = builder.AddSystem(ForceTorqueSensor(robot.ft_weld.index(), random_seed=trial.seed))
    builder.Connect(plant.get_reaction_forces_output_port(), ft.reaction_forces_input)
    imu = add_imu(builder, plant, robot.sensor_frame.body(),
                  robot.sensor_frame.GetFixedPoseInBodyFrame(), random_seed=trial.seed,
                  step_start_frame=True)
    demux = builder.AddSystem(Demultiplexer([6, 6]))
    builder.Connect(plant.get_state_output_port(rx60), demux.get_input_port())
    enc = builder.AddSystem(EncoderKalmanFilter(6))
    builder.Connect(demux.get_output_port(0), enc.q_true_input)
    kin = builder.AddSystem(SensorFrameKinematics(plant, robot.sensor_frame, rx60))
    builder.Connect(enc.q_v_a_output, kin.q_v_a_input)
    opening_raw = builder.AddSystem(MatrixGain(np.array([[1.0, 1.0, 0.0, 0.0]])))
    builder.Connect(plant.get_state_output_port(gripper), opening_raw.get_input_port())
    # as in the cell (diagrams.inertial_chain): the measured opening clipped to the stroke
    opening = builder.AddSystem(Saturation([gspec.opening_min], [gspec.opening_max]))
    builder.Connect(opening_raw.get_output_port(), opening.get_input_port())

    mp = PART_LIBRARY["piston_rod"]
    model = ObjectModel.from_inertia(mp.p_OBcm, mp.I_BBcm_O, rod_solid_points(spacing=0.003),
                                     mass=mp.mass,
                                     point_volume=0.003**3,
                                     hole_centers_O=[(0.0, 0.0, 0.0), (0.110, 0.0, 0.0)],
                                     hole_diameters=[0.036, 0.014])
    est, sw, pose = {}, {}, {}
    for m in METHODS:
        e = builder.AddSystem(InertialParameterEstimator(replace(cfg.estimator, method=m)))
        builder.Connect(ft.wrench_output, e.wrench_input)
        builder.Connect(imu.gyro_output, e.gyro_input)
        builder.Connect(imu.accel_output, e.accel_input)
        builder.Connect(kin.kinematics_output, e.kinematics_input)
        builder.Connect(opening.get_output_port(), e.jaw_opening_input)
        builder.Connect(sched.mode_output, e.mode_input)
        s = builder.AddSystem(SkldSwitch(cfg.skld, f_Q=mp.f_Q))
        builder.Connect(e.phi_output, s.phi_input)
        builder.Connect(e.Sigma_output, s.Sigma_input)
        builder.Connect(e.status_output, s.status_input)
        p = builder.AddSystem(InertialPose(model, GraspType.INNER, gripper=gspec,
                                           X_SG=RigidTransform(gspec.p_SG), params=cfg.pose))
        builder.Connect(e.phi_output, p.phi_input)
        builder.Connect(e.Sigma_output, p.Sigma_input)
        builder.Connect(e.status_output, p.status_input)
        builder.Connect(opening.get_output_port(), p.jaw_opening_input)
        est[m], sw[m], pose[m] = e, s, p
    diagram = builder.Build()

    context = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(pc, rx60, traj.value(0.0).ravel())
    for j in robot.jaw_joints:
        j.set_translation(pc, gspec.opening_min / 2)
    R_WO = R_ped if not trial.flip else R_ped @ RotationMatrix.MakeXRotation(np.pi)
    plant.SetFreeBodyPose(pc, rod, RigidTransform(
        R_WO, p_bore + np.array([0.0, 0.0, half_t + 1e-4])))
    return dict(diagram=diagram, context=context, plant=plant, robot=robot, rod=rod,
                est=est, sw=sw, pose=pose, mass=mp)


def _truth(h, context):
    plant, robot, rod, mp = h["plant"], h["robot"], h["rod"], h["mass"]
    pc = plant.GetMyContextFromRoot(context)
    X_WS = robot.sensor_frame.CalcPoseInWorld(pc)
    X_WG = robot.gripper_frame.CalcPoseInWorld(pc)
    X_WO = rod.EvalPoseInWorld(pc)
    X_SO = X_WS.inverse() @ X_WO
    R = X_SO.rotation().matrix()
    phi = phi_from_parts(mp.mass, X_SO @ mp.p_OBcm, R @ mp.I_BBcm_O @ R.T)
    return phi, X_WG.inverse() @ X_WO


def run_trial(cfg: BenchConfig, trial: Trial, trace_dt: float | None = None) -> dict:
    """Per method the evaluation at its switch (or at the end of the window).

    With ``trace_dt`` [s] the simulation runs to the end of the window and each method's
    row gets a ``trace``: every ``trace_dt`` from the estimation start, the time from the
    transfer start, J_KL, the estimator's status, phi-hat and Sigma-phi, the true grasp
    X_GO and the angle error [deg] (for choosing Sigma_fQ and the threshold on tuning
    trials, ``benchmarks.inertial_tuning``)."""
    h = build_rig(cfg, trial)
    sim = Simulator(h["diagram"], h["context"])
    sim.Initialize()
    ctx = sim.get_context()
    results = {}
    traces = {m: [] for m in METHODS}
    t_end = cfg.t_transfer + cfg.window
    t = cfg.t_transfer + cfg.estimate_delay
    sim.AdvanceTo(t)
    X_GO_start = _truth(h, ctx)[1]  # the grasp when the estimation starts
    step = 0.002
    k_trace = None if trace_dt is None else max(1, int(round(trace_dt / step)))
    k = 0
    while t < t_end - 1e-9 and (len(results) < len(METHODS) or k_trace is not None):
        t = min(t_end, t + step)
        sim.AdvanceTo(t)
        k += 1
        for m in METHODS:
            sctx = h["sw"][m].GetMyContextFromRoot(ctx)
            if k_trace is not None and k % k_trace == 0:
                traces[m].append(_trace_point(h, m, ctx, cfg.t_transfer))
            if m in results:
                continue
            switched = h["sw"][m].switch_output.Eval(sctx)[0] > 0.5
            if switched or t >= t_end - 1e-9:
                results[m] = _evaluate(h, m, ctx, switched,
                                       h["sw"][m].switch_time_output.Eval(sctx)[0]
                                       - cfg.t_transfer, X_GO_start)
    if k_trace is not None:
        for m in METHODS:
            results[m]["trace"] = traces[m]
    return {m.name: r for m, r in results.items()}


def _trace_point(h, m, ctx, t_transfer) -> dict:
    sw, e = h["sw"][m], h["est"][m]
    sctx, ectx = sw.GetMyContextFromRoot(ctx), e.GetMyContextFromRoot(ctx)
    res = h["pose"][m].pose_result_output.Eval(h["pose"][m].GetMyContextFromRoot(ctx))
    X_GO_true = _truth(h, ctx)[1]
    ang = None
    if res.status.name in ("UNIQUE", "RESOLVED_BY_IMAGE", "AMBIGUOUS"):
        ang = float(abs(np.degrees(angle_about_approach(res.X_GO, X_GO_true))))
    return dict(t=float(ctx.get_time() - t_transfer), J=float(sw.J_output.Eval(sctx)[0]),
                status=int(e.status_output.Eval(ectx)[0]),
                phi=[float(v) for v in e.phi_output.Eval(ectx)],
                Sigma_phi=[float(v) for v in e.Sigma_output.Eval(ectx)],
                X_GO_true=X_GO_true.GetAsMatrix4().tolist(), angle_error_deg=ang)


def _evaluate(h, m, ctx, switched, t_switch, X_GO_start):
    phi_true, X_GO_true = _truth(h, ctx)
    dX = X_GO_start.inverse() @ X_GO_true
    slip_deg = float(np.degrees(dX.rotation().ToAngleAxis().angle()))
    slip_mm = float(1e3 * np.linalg.norm(dX.translation()))
    e = h["est"][m]
    ectx = e.GetMyContextFromRoot(ctx)
    phi = e.phi_output.Eval(ectx)
    status = EstimateStatus(int(e.status_output.Eval(ectx)[0]))
    res = h["pose"][m].pose_result_output.Eval(h["pose"][m].GetMyContextFromRoot(ctx))
    f, f_true = inertial_features(phi), inertial_features(phi_true)
    out = dict(switched=bool(switched), switch_time_s=float(t_switch) if switched else None,
               status=status.name, pose_status=res.status.name,
               mass_error_pct=float(100 * abs(phi[0] - phi_true[0]) / phi_true[0]),
               com_error_mm=float(1e3 * np.linalg.norm(phi[1:4] / phi[0]
                                                       - phi_true[1:4] / phi_true[0])),
               moment_error_pct=[float(x) for x in 100 * np.abs(f[1:] - f_true[1:])
                                 / f_true[1:]],
               angle_error_deg=None, slip_deg=slip_deg, slip_mm=slip_mm,
               held=bool(slip_deg < 2.0 and slip_mm < 2.0))
    if res.status.name in ("UNIQUE", "RESOLVED_BY_IMAGE", "AMBIGUOUS"):
        out["angle_error_deg"] = float(abs(np.degrees(angle_about_approach(res.X_GO,
                                                                           X_GO_true))))
        out["confidence"] = float(res.confidence)
    return out


def _angles(rows):
    return np.array([r["angle_error_deg"] for r in rows if r["angle_error_deg"] is not None])


def _summary(rows: list[dict], goal_switch_s: float = 0.6) -> dict:
    ang = _angles(rows)
    sw = np.array([r["switch_time_s"] for r in rows if r["switched"]])

    def med(key, rs=rows):
        return float(np.median([r[key] for r in rs])) if rs else None

    mom = np.array([r["moment_error_pct"] for r in rows])
    held = [r for r in rows if r.get("held", True)]
    slipped = [r for r in rows if not r.get("held", True)]
    ang_h = _angles(held)
    sw_h = np.array([r["switch_time_s"] for r in held if r["switched"]])
    return dict(
        angle_error_deg_mean=float(ang.mean()) if ang.size else None,
        angle_error_deg_max=float(ang.max()) if ang.size else None,
        angle_error_deg_median=float(np.median(ang)) if ang.size else None,
        angle_error_deg_p90=float(np.percentile(ang, 90)) if ang.size else None,
        wrong_hypothesis_count=int(np.sum(ang > 90.0)),
        pose_available=int(ang.size),
        switch_time_s_median=float(np.median(sw)) if sw.size else None,
        switch_time_s_max=float(sw.max()) if sw.size else None,
        switched=int(sw.size),
        switched_within_goal=int(np.sum(sw <= goal_switch_s + 1e-9)),
        mass_error_pct_median=med("mass_error_pct"),
        com_error_mm_median=med("com_error_mm"),
        com_error_mm_max=float(max(r["com_error_mm"] for r in rows)),
        principal_moment_error_pct_median=[float(x) for x in np.median(mom, axis=0)],
        trials=len(rows),
        grasp_held=len(held),  # rod moved < 2 deg and < 2 mm in the gripper while estimating
        # the estimation statistics over the held grasps: a rod that turns in the jaws is
        # a grasp failure, not an estimation error (those trials stay in the rows above)
        held_only=dict(
            angle_error_deg_mean=float(ang_h.mean()) if ang_h.size else None,
            angle_error_deg_median=float(np.median(ang_h)) if ang_h.size else None,
            angle_error_deg_max=float(ang_h.max()) if ang_h.size else None,
            pose_available=int(ang_h.size),
            mass_error_pct_median=med("mass_error_pct", held),
            com_error_mm_median=med("com_error_mm", held),
            switched=int(sw_h.size),
            switched_within_goal=int(np.sum(sw_h <= goal_switch_s + 1e-9)),
            switch_time_s_median=float(np.median(sw_h)) if sw_h.size else None,
            switch_time_s_max=float(sw_h.max()) if sw_h.size else None,
        ),
        slipped=dict(
            count=len(slipped),
            slip_deg=[round(float(r["slip_deg"]), 2) for r in slipped],
            slip_mm=[round(float(r["slip_mm"]), 2) for r in slipped],
            angle_error_deg=[None if r["angle_error_deg"] is None
                             else round(float(r["angle_error_deg"]), 2) for r in slipped],
        ),
        never_switched=int(len(rows) - sw.size),
        slip_deg_max=float(max(r.get("slip_deg", 0.0) for r in rows)),
    )


def _report(cfg: BenchConfig, rows: dict, wall: float, n_trials: int) -> dict:
    blocks = {k: _summary(v) for k, v in rows.items()}
    out = dict(blocks["RIV"])
    out.update(
        estimators=blocks,
        plant="RX60 (models/rx60) + the cell's gripper (models/gripper, 12 x 14 mm jaws, "
              "60 N per jaw, friction 0.8) + piston rod held in its big-end bore by "
              "hydroelastic contact and friction; plant PD arm control",
        goals=dict(angle_error_deg_mean=1.0, switch_time_s=0.6, paper_angle_error_deg=2.7),
        n_trials=n_trials, random_seed=cfg.random_seed, transfer_time_s=cfg.transfer_time,
        estimate_delay_s=cfg.estimate_delay,
        prefilter_cutoff_hz=cfg.estimator.prefilter_cutoff_hz,
        hole_offset_sigma_y=cfg.pose.hole_offset_sigma_y, skld_threshold=cfg.skld.threshold,
        skld_reference=dict(rel_sigma_mass=cfg.skld.rel_sigma_mass,
                            rel_sigma_inertia=cfg.skld.rel_sigma_inertia,
                            abs_sigma_inertia=cfg.skld.abs_sigma_inertia,
                            floor_estimate=cfg.skld.floor_estimate),
        # the goals over the held grasps (slipped grasps are reported under "slipped")
        goals_met={k: dict(
            angle_error_deg_mean=(b["held_only"]["angle_error_deg_mean"] is not None
                                  and b["held_only"]["angle_error_deg_mean"] <= 1.0),
            switch_within_0p6_s_every_trial=(b["held_only"]["switched_within_goal"]
                                             == b["grasp_held"]))
            for k, b in blocks.items()},
        wall_time_s=round(wall, 1),
    )
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=BenchConfig.n_trials)
    ap.add_argument("--seed", type=int, default=BenchConfig.random_seed)
    ap.add_argument("--transfer-time", type=float, default=BenchConfig.transfer_time)
    ap.add_argument("--estimate-delay", type=float, default=BenchConfig.estimate_delay,
                    help="estimators start this long after the transfer start [s]")
    ap.add_argument("--prefilter-cutoff", type=float,
                    default=EstimatorConfig().prefilter_cutoff_hz,
                    help="the estimators' both-sides low-pass cutoff [Hz]")
    ap.add_argument("--hole-offset-sigma-y", type=float, default=None,
                    help="InertialPose: the grasp's placement tolerance of the bore across "
                         "the jaws, 1 sigma [m] (default: the rig's; <= 0: not used)")
    ap.add_argument("--first", type=int, default=0, help="run trials [first, first+count)")
    ap.add_argument("--count", type=int, default=None)
    ap.add_argument("--rows-out", default=None, help="also write the per-trial rows (JSON)")
    ap.add_argument("--trace-dt", type=float, default=None,
                    help="record each estimator's J_KL, feature sigmas and angle error "
                         "every this many s into the rows (for benchmarks.inertial_tuning)")
    ap.add_argument("--merge", nargs="+", default=None,
                    help="summarise rows files written by --rows-out instead of running")
    args = ap.parse_args(argv)
    cfg = BenchConfig(n_trials=args.trials, random_seed=args.seed,
                      transfer_time=args.transfer_time, estimate_delay=args.estimate_delay,
                      estimator=EstimatorConfig(prefilter_cutoff_hz=args.prefilter_cutoff,
                                                alpha_difference="first"),
                      **({} if args.hole_offset_sigma_y is None else dict(
                          pose=DisambiguationParams(hole_offset_sigma_y=(
                              args.hole_offset_sigma_y if args.hole_offset_sigma_y > 0.0
                              else None)))))
    t0 = time.perf_counter()
    rows = {m.name: [] for m in METHODS}
    wall = 0.0
    if args.merge:
        for path in args.merge:
            with open(path) as f:
                part = json.load(f)
            wall += part["wall_time_s"]
            for k in rows:
                rows[k].extend(part["rows"][k])
    else:
        trials = draw_trials(cfg)
        count = len(trials) - args.first if args.count is None else args.count
        for trial in trials[args.first:args.first + count]:
            for k, r in run_trial(cfg, trial, args.trace_dt).items():
                r["trial"] = dict(seed=trial.seed, theta_deg=float(np.degrees(trial.theta)),
                                  flip=trial.flip, depth_mm=1e3 * trial.depth,
                                  offset_mm=[1e3 * v for v in trial.offset_G])
                rows[k].append(r)
        wall = time.perf_counter() - t0
        if args.rows_out:
            with open(args.rows_out, "w") as f:
                json.dump(dict(rows=rows, wall_time_s=wall), f)
    print(json.dumps(_report(cfg, rows, wall, len(rows["RIV"]))))


if __name__ == "__main__":
    main()
