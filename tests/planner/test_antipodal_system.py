"""AntipodalPlanner: the antipodal baseline as a cell planner with GripperPosePlanner's
ports and BestPose output; the cell built with it plans on a real pile frame."""

import importlib.util
import re

import numpy as np
import pytest
from pydrake.systems.sensors import ImageDepth32F

from diagrams.cell import main
from diagrams.pile import PileConfig
from diagrams.station import CellOptions, CellOptionsError, build_cell
from systems.planner.antipodal_system import (
    AntipodalParams,
    AntipodalPlanner,
    PlannerDependencyError,
    require_manipulation,
)
from systems.planner.planner_system import GripperPosePlanner
from systems.planner.synthetic import LyingCylinder, render
from systems.planner.types import BestPose, PlannerInputError, PlanStatus
from tests.planner.helpers import Z_FLOOR

needs_manipulation = pytest.mark.skipif(importlib.util.find_spec("manipulation") is None,
                                        reason="needs the 'bench' extra (manipulation)")


def _image(intrinsics, depth):
    image = ImageDepth32F(intrinsics.width, intrinsics.height)
    image.mutable_data[:, :, 0] = depth
    return image


def test_missing_package_names_the_extra(monkeypatch, capsys):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "manipulation" else real(name, *a))
    with pytest.raises(PlannerDependencyError, match=r"pip install -e '\.\[bench\]'"):
        require_manipulation()
    assert main(["--mode", "unknown", "--planner", "antipodal", "--parts", "1"]) == 2
    assert ".[bench]" in capsys.readouterr().err


def test_options_refuse_antipodal_inner_grasps_and_bad_values(capsys):
    with pytest.raises(CellOptionsError, match="outer grasps only"):
        CellOptions(mode="known", planner="antipodal").validate()
    with pytest.raises(CellOptionsError, match="planner must be one of"):
        CellOptions(mode="unknown", planner="dexnet").validate()
    assert main(["--planner", "antipodal"]) == 2  # the default scenario is the known mode
    assert "mode 'unknown'" in capsys.readouterr().err
    with pytest.raises(PlannerInputError, match="max_samples"):
        AntipodalParams(max_samples=0)


@needs_manipulation
def test_same_ports_and_output_type_as_the_matched_filter(intrinsics, X_WC):
    planner = AntipodalPlanner(intrinsics, params=AntipodalParams(random_seed=0))
    reference = GripperPosePlanner(intrinsics)
    for a, b in ((planner, reference),):
        assert [a.get_input_port(i).get_name() for i in range(a.num_input_ports())] == [
            b.get_input_port(i).get_name() for i in range(b.num_input_ports())]
        assert [a.get_output_port(i).get_name() for i in range(a.num_output_ports())] == [
            b.get_output_port(i).get_name() for i in range(b.num_output_ports())]
    context = planner.CreateDefaultContext()
    # A thick cylinder lying on the bin floor: its flanks give horizontal normals that the
    # jaws can reach without touching the floor (the bin is collision geometry there).
    depth = render([LyingCylinder(0.0, 0.0, 0.03, 0.08, 0.3, Z_FLOOR - 0.03)], intrinsics,
                   Z_FLOOR)
    planner.get_depth_image_input_port().FixValue(context, _image(intrinsics, depth))
    assert planner.get_best_pose_output_port().Eval(context).status is PlanStatus.NOT_REQUESTED
    planner.ExecuteForcedEvents(context)
    best = planner.get_best_pose_output_port().Eval(context)
    assert isinstance(best, BestPose) and best.status is PlanStatus.FOUND, best.message
    assert best.request_seq == 1 and best.cpu_s > 0 and best.total_s >= best.correlation_s
    # the latency the simulation uses: the modelled time of its work, from its counts
    from systems.planner.antipodal_system import work_model_s

    valid, samples = (int(x) for x in re.match(r"(\d+) valid of (\d+)", best.message).groups())
    assert 1 <= valid <= samples
    assert best.work_model_s > work_model_s(0, samples) > 0.0  # and the cloud's points
    pose = best.pose
    # X_WG_grasp (the candidate) = X_WG moved by approach_depth along the approach G_z
    moved = pose.X_WG.translation() + pose.approach_depth * pose.X_WG.rotation().col(2)
    np.testing.assert_allclose(moved, pose.X_WG_grasp.translation(), atol=1e-9)
    assert 0.0 <= pose.approach_depth <= 0.06 and pose.d_a == pose.approach_depth
    # The grasp is at the cylinder: its axis 30 mm above the floor, under the camera.
    p_axis = X_WC.multiply([0.0, 0.0, Z_FLOOR - 0.03])
    assert np.linalg.norm(pose.X_WG_grasp.translation() - p_axis) < 0.06
    # The approach points downwards (the package keeps it within 60 deg of vertical).
    assert pose.X_WG.rotation().col(2)[2] < -0.4
    # The pixel is the projection of the reference point.
    np.testing.assert_allclose([pose.u, pose.v], [
        intrinsics.fx * pose.p_CG[0] / pose.p_CG[2] + intrinsics.cx,
        intrinsics.fy * pose.p_CG[1] / pose.p_CG[2] + intrinsics.cy], atol=1e-6)
    # An empty bin (floor only, cropped away): no candidate, not an exception.
    planner.get_depth_image_input_port().FixValue(
        context, _image(intrinsics, np.full_like(depth, Z_FLOOR)))
    planner.ExecuteForcedEvents(context)
    best = planner.get_best_pose_output_port().Eval(context)
    assert best.status is PlanStatus.NO_CANDIDATE and best.pose is None and best.request_seq == 2


@needs_manipulation
def test_cell_builds_with_the_antipodal_planner_and_it_plans_on_a_real_pile_frame():
    # (On piles of only low parts the package's fixed WSG-50 sample offset puts our jaw
    # tips into the bin floor and it finds nothing: seed 0 has parts tall enough.)
    options = CellOptions(pile=PileConfig(pile_type="mix", n_parts=6, random_seed=0),
                          mode="unknown", planner="antipodal", random_seed=0)
    cell = build_cell(options)
    planner = cell.diagram.GetSubsystemByName("gripper_pose_planner")
    assert type(planner).__name__ == "AntipodalPlanner" and planner is cell.planner
    # One noisy Kinect frame of the settled pile, through the cell's own depth chain.
    root = cell.diagram.CreateDefaultContext()
    frame = cell.kinect.depth_noisy.Eval(cell.kinect.noise.GetMyContextFromRoot(root))
    context = planner.CreateDefaultContext()
    planner.get_depth_image_input_port().FixValue(context, frame)
    planner.get_X_WC_input_port().FixValue(context, cell.kinect.X_WC_value)
    planner.ExecuteForcedEvents(context)
    best = planner.get_best_pose_output_port().Eval(context)
    assert best.status is PlanStatus.FOUND, best.message
    # The grasp lies in the bin, among the parts' true positions.
    from models.bins import bin_interior_bounds

    lo, hi = bin_interior_bounds()
    p = best.pose.X_WG_grasp.translation()
    assert np.all(p[:2] > lo[:2]) and np.all(p[:2] < hi[:2]) and lo[2] < p[2] < hi[2] + 0.05
    nearest = min(np.linalg.norm(X.translation()[:2] - p[:2]) for X in cell.pile.X_WO)
    assert nearest < 0.08
