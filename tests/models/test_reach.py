"""Reachability of the cell's pick and place poses with pydrake's InverseKinematics.

G at the target, the gripper's z axis pointing straight down (the Kinect's view axis),
any rotation Phi about it, joint limits enforced.  ``python -m pytest -s`` prints the
joint-limit margin of each solution.
"""

import numpy as np
import pytest
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import Solve

from diagrams.robot_plant import add_robot
from models.bins import bin_interior_bounds, drop_bin_interior_bounds
from models.fixtures.feeder import X_WO_feeder
from models.specs import GRIPPER, LAYOUT, PISTON_ROD, RX60

MIN_MARGIN = np.radians(3.0)  # required distance of every joint from its limits [rad]
POSITION_TOL = 1e-4  # [m]
ANGLE_TOL = 1e-3  # [rad]


def pick_targets():
    lo, hi = bin_interior_bounds(LAYOUT)
    targets = {}
    for dz in (0.01, 0.08):  # pick heights above the bin floor's top face
        for x in (lo[0], hi[0]):
            for y in (lo[1], hi[1]):
                targets[f"bin corner ({x:.2f}, {y:.2f}) +{dz * 100:.0f} cm"] = np.array(
                    [x, y, LAYOUT.bin_floor_top_z + dz])
    return targets


def place_targets():
    p_WO = X_WO_feeder().translation()
    top = p_WO[2] + PISTON_ROD.ring_thickness / 2
    lo, hi = drop_bin_interior_bounds(LAYOUT)
    centre = (lo + hi) / 2
    return {
        # Inner grasp in the big-end bore, jaws in by epsilon_p or the whole thickness.
        "feeder, d_a = epsilon_p": np.array([p_WO[0], p_WO[1], top - GRIPPER.epsilon_p]),
        "feeder, d_a = rod thickness": np.array([p_WO[0], p_WO[1],
                                                 top - PISTON_ROD.ring_thickness]),
        "drop bin centre, release above the rim": np.array([centre[0], centre[1],
                                                             hi[2] + 0.05]),
        "drop bin centre, low": np.array([centre[0], centre[1], lo[2] + 0.08]),
    }


@pytest.fixture(scope="module")
def ik_plant():
    plant = MultibodyPlant(0.0)
    robot = add_robot(plant, Parser(plant))
    plant.Finalize()
    return plant, robot


def solve_top_down(plant, robot, p_WG):
    """Best IK solution (largest joint-limit margin) over a few seeded initial guesses."""
    rng = np.random.default_rng(11)
    q_mid = (RX60.q_lower_array + RX60.q_upper_array) / 2
    best = None
    for trial in range(6):
        ik = InverseKinematics(plant)
        q = ik.q()
        ik.AddPositionConstraint(robot.gripper_frame, np.zeros(3), plant.world_frame(),
                                 p_WG, p_WG)
        ik.AddAngleBetweenVectorsConstraint(plant.world_frame(), [0, 0, -1],
                                            robot.gripper_frame, [0, 0, 1], 0.0, 1e-4)
        prog = ik.get_mutable_prog()
        jaw = [j.position_start() for j in robot.jaw_joints]
        for i in jaw:
            prog.AddBoundingBoxConstraint(GRIPPER.opening_max / 2, GRIPPER.opening_max / 2,
                                          q[i])
        arm = [plant.GetJointByName(n, robot.rx60).position_start()
               for n in robot.arm_joint_names]
        prog.AddQuadraticErrorCost(np.eye(6), q_mid, q[arm])  # stay away from the limits
        guess = np.zeros(plant.num_positions())
        guess[arm] = [np.arctan2(p_WG[1], p_WG[0]), 0.4, 1.5, 0.0, 1.2, 0.0]
        if trial:
            guess[arm] += rng.normal(0, 0.5, 6)
        guess[jaw] = GRIPPER.opening_max / 2
        result = Solve(prog, guess)
        if not result.is_success():
            continue
        q_sol = result.GetSolution(q)[arm]
        margin = np.min(np.minimum(q_sol - RX60.q_lower_array, RX60.q_upper_array - q_sol))
        if best is None or margin > best[1]:
            best = (result.GetSolution(q), margin)
    return best


@pytest.mark.parametrize("name, p_WG", list(pick_targets().items())
                         + list(place_targets().items()))
def test_reachable_top_down_within_limits(ik_plant, name, p_WG):
    plant, robot = ik_plant
    best = solve_top_down(plant, robot, p_WG)
    assert best is not None, f"{name}: no IK solution"
    q, margin = best
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    X_WG = robot.gripper_frame.CalcPoseInWorld(context)
    assert np.linalg.norm(X_WG.translation() - p_WG) < POSITION_TOL
    z_G = X_WG.rotation().col(2)
    assert np.arccos(np.clip(-z_G[2], -1, 1)) < ANGLE_TOL
    arm = plant.GetPositions(context, robot.rx60)
    assert np.all(arm >= RX60.q_lower_array) and np.all(arm <= RX60.q_upper_array)
    print(f"\n{name}: min joint-limit margin {np.degrees(margin):.1f} deg, "
          f"q = {np.round(np.degrees(arm), 1)} deg")
    assert margin > MIN_MARGIN
