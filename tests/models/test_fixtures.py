"""Fixtures: files current, marker tops and Kinect frame where the layout says, and the
feeder self-centres a piston rod dropped a few mm / degrees off its defined pose."""

import math

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.multibody.tree import PlanarJoint, PrismaticJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.plant_config import PART_CONTACT, proximity_properties
from diagrams.robot_plant import add_fixtures, default_plant_config
from models.fixtures import generate
from models.fixtures.feeder import FEEDER, X_WD, X_WO_feeder
from models.specs import LAYOUT, PISTON_ROD, CellLayout

SINK = 0.002  # allowed settling of a compliant rod on the feeder [m]


def add_test_rod(plant):
    """A piston rod from PISTON_ROD (frame O): rings of box segments with open bores and an
    I-shank box, compliant-hydroelastic like the cell's parts.  Built here so that this
    test depends only on the spec, not on the parts library's current tessellation."""
    rod = PISTON_ROD
    solids = []  # (size, X_OB)
    for centre, r_in, r_out, n in ((0.0, rod.big_end_bore / 2, rod.big_end_od / 2, 16),
                                   (rod.center_distance, rod.small_end_bore / 2,
                                    rod.small_end_od / 2, 12)):
        r_mid, width = (r_in + r_out) / 2, 2 * r_out * math.tan(math.pi / n)
        for k in range(n):
            a = 2 * math.pi * k / n
            solids.append(((r_out - r_in, width, rod.ring_thickness), RigidTransform(
                RollPitchYaw(0, 0, a), [centre + r_mid * math.cos(a), r_mid * math.sin(a), 0])))
    x0, x1 = rod.big_end_od / 2 - 0.002, rod.center_distance - rod.small_end_od / 2 + 0.002
    solids.append(((x1 - x0, rod.shank_width, rod.shank_thickness),
                   RigidTransform([(x0 + x1) / 2, 0, 0])))
    M = SpatialInertia.Zero()
    for size, X_OB in solids:
        m = rod.density * np.prod(size)
        M += SpatialInertia.SolidBoxWithMass(m, *size).ReExpress(X_OB.rotation()).Shift(
            -X_OB.translation())
    body = plant.AddRigidBody("piston_rod", plant.AddModelInstance("piston_rod"), M)
    for i, (size, X_OB) in enumerate(solids):
        plant.RegisterCollisionGeometry(body, X_OB, Box(*size), f"c{i}",
                                        proximity_properties(PART_CONTACT))
    return body


def test_committed_fixture_files_equal_a_fresh_generation(same_text):
    for name, text in generate.default_files().items():
        assert same_text((generate.FIXTURES_DIR / name).read_text(), text), name


def test_generated_text_comparison_sees_a_changed_number_or_word(same_text):
    assert same_text("v 0.1 0.2\nf 1 2 3", "v 0.1000000000000001 0.2\nf 1 2 3")
    assert same_text("<pose>0 0 0.5</pose>", "<pose>-2.35580991e-19 0 0.5</pose>")
    assert not same_text("v 0.1 0.2", "v 0.1001 0.2")
    assert not same_text("v 0.1 0.2", "vn 0.1 0.2")
    assert not same_text("v 0.1 0.2", "v 0.1 0.2 0.3")
    assert not same_text("<mass>1</mass>", "<mass>1</masses>")


def top_of_geometry_in_world(plant, inspector, context, instance, name):
    body = plant.GetBodyByName(name, instance)
    top = -np.inf
    for g in plant.GetCollisionGeometriesForBody(body):
        X_BG = inspector.GetPoseInFrame(g)
        shape = inspector.GetShape(g)
        z = (body.EvalPoseInWorld(context) @ X_BG).translation()[2]
        top = max(top, z + shape.length() / 2)
    return top


@pytest.mark.parametrize("layout", [LAYOUT, CellLayout(
    markers=((0.15, 0.25, 0.03), (0.6, 0.25, 0.1), (0.6, -0.25, 0.25)),
    feeder_xyz=(0.0, 0.45, 0.06), feeder_yaw=0.3)])
def test_markers_kinect_and_feeder_where_the_layout_says(layout):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(default_plant_config(), builder)
    fixtures = add_fixtures(plant, Parser(plant), layout)
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    for instance, p in zip(fixtures.markers, layout.markers):
        X_WM = plant.GetFrameByName("marker", instance).CalcPoseInWorld(context)
        np.testing.assert_allclose(X_WM.translation(), p, atol=1e-12)
        assert top_of_geometry_in_world(plant, inspector, context, instance,
                                        "marker") == pytest.approx(
            p[2], abs=1e-12)
    X_WC = fixtures.kinect_frame.CalcPoseInWorld(context)
    np.testing.assert_allclose(X_WC.translation(), layout.p_WC, atol=1e-12)
    assert X_WC.rotation().IsNearlyEqualTo(RotationMatrix.MakeXRotation(math.pi), 1e-12)
    X_WD_plant = plant.GetFrameByName("feeder", fixtures.feeder).CalcPoseInWorld(context)
    assert X_WD_plant.IsNearlyEqualTo(X_WD(layout), 1e-12)
    X_WO = X_WO_feeder(layout)
    # The rod's bottom face rests rest_height above the feeder's top; x along the yaw.
    assert X_WO.translation()[2] - PISTON_ROD.ring_thickness / 2 == pytest.approx(
        layout.feeder_xyz[2] + FEEDER.rest_height)
    np.testing.assert_allclose(X_WO.rotation().col(0),
                               [math.cos(layout.feeder_yaw), math.sin(layout.feeder_yaw), 0],
                               atol=1e-12)


def drop_rod(X_WO0: RigidTransform, t_end: float = 0.6, level: bool = False
             ) -> RigidTransform:
    """Release the rod at X_WO0 onto the feeder; return its pose at ``t_end`` (at rest).

    level=True models the robot's placement: the rod is kept level (as by the gripper)
    but free in x, y, yaw and z (the grasp's and the arm's compliance): a light carrier
    on a vertical prismatic joint, the rod on a planar joint below it.
    """
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(default_plant_config(), builder)
    add_fixtures(plant, Parser(plant))
    body = add_test_rod(plant)
    if level:
        carrier = plant.AddRigidBody("carrier", body.model_instance(),
                                     SpatialInertia.SolidSphereWithMass(0.05, 0.02))
        lift = plant.AddJoint(PrismaticJoint("lift", plant.world_frame(),
                                             carrier.body_frame(), [0, 0, 1]))
        planar = plant.AddJoint(PlanarJoint("planar", carrier.body_frame(), body.body_frame()))
    plant.Finalize()
    if level:
        p = X_WO0.translation()
        lift.set_default_translation(p[2])
        planar.set_default_pose(p[:2], RollPitchYaw(X_WO0.rotation()).yaw_angle())
    else:
        plant.SetDefaultFloatingBaseBodyPose(body, X_WO0)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(t_end)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    assert np.linalg.norm(plant.GetVelocities(context, body.model_instance())) < 0.01  # rest
    return body.EvalPoseInWorld(context)


def pose_error(X_a: RigidTransform, X_b: RigidTransform) -> tuple[np.ndarray, float]:
    dp = X_b.translation() - X_a.translation()
    angle = (X_a.rotation().inverse() @ X_b.rotation()).ToAngleAxis().angle()
    return dp, angle


def test_rod_placed_exactly_stays():
    X = X_WO_feeder()
    dp, angle = pose_error(X, drop_rod(X @ RigidTransform([0, 0, 0.001]), 0.3))
    # Resting on pads (faces) at both ends, the compliant rod hardly sinks or pitches.
    assert np.linalg.norm(dp[:2]) < 5e-4 and abs(dp[2]) < SINK / 4
    assert angle < math.radians(0.3)


@pytest.mark.parametrize("seed", [0, 1] + [pytest.param(s, marks=pytest.mark.slow)
                                           for s in range(2, 10)])
def test_feeder_self_centres_a_rod_placed_a_few_mm_and_degrees_off(seed):
    """Placed level (as the gripper holds it), 1.5-3 deg and up to 3 mm off: the pin's
    cone and the V-block bring it to the defined pose within the fixture's play."""
    rng = np.random.default_rng(seed)
    dx, dy = rng.uniform(-0.003, 0.003, 2)
    dyaw = math.radians(rng.choice([-1, 1]) * rng.uniform(1.5, 3.0))
    # Start just above where the small bore's lower edge meets the pin's cone.
    r_pin = PISTON_ROD.small_end_bore / 2 - FEEDER.pin_clearance
    slope = r_pin * (1 - FEEDER.pin_tip_ratio) / FEEDER.pin_tip  # radius lost per height
    e = math.hypot(dx, dy)
    z0 = FEEDER.pin_shaft + (e - FEEDER.pin_clearance) / slope + 0.001 - FEEDER.rest_height
    X_off = RigidTransform(RollPitchYaw(0, 0, dyaw), [dx, dy, z0])
    # Perturb about the small-end bore (the pin): the rod lands on the chamfers.
    X_OP = RigidTransform([PISTON_ROD.center_distance, 0, 0])
    X0 = X_WO_feeder() @ X_OP @ X_off @ X_OP.inverse()
    X_end = drop_rod(X0, t_end=0.35, level=True)
    dp, angle = pose_error(X_WO_feeder(), X_end)
    dp0, angle0 = pose_error(X_WO_feeder(), X0)
    assert np.linalg.norm(dp[:2]) < 1.5e-3, (dp0, dp)
    assert abs(dp[2]) < SINK
    assert angle < math.radians(0.8) < angle0


def drop_cell_rod(h: float, roll_deg: float, dy: float, t_end: float = 0.4):
    """The cell's own rod model (the parts library's SDF, rigid-hydroelastic as
    ``CellOptions.rigid_parts`` makes it) released at rest ``h`` above its seat, rolled
    about its long axis and shifted across it; returns (the rebound after the lowest point
    [m], the final pose)."""
    from diagrams.pile import part_body
    from diagrams.station import make_parts_rigid
    from models.parts import PART_LIBRARY

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(default_plant_config(), builder)
    add_fixtures(plant, Parser(plant))
    (m,) = Parser(plant).AddModels(str(PART_LIBRARY["piston_rod"].sdf))
    plant.Finalize()
    make_parts_rigid(plant, scene_graph, [m])
    body = part_body(plant, m)
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetFreeBodyPose(context, body, X_WO_feeder() @ RigidTransform(
        RollPitchYaw(math.radians(roll_deg), 0, 0), [0, dy, h]))
    z, t = [], 0.0
    while t < t_end - 1e-9:
        t += 0.002
        simulator.AdvanceTo(t)
        z.append(body.EvalPoseInWorld(context).translation()[2])
    z = np.array(z)
    i = int(np.argmin(z))
    return float(z[i:].max() - z[i]), body.EvalPoseInWorld(context)


@pytest.mark.parametrize("h, roll_deg, dy", [(0.003, -0.9, 0.0), (0.006, -0.9, 0.0005)])
def test_a_rod_released_above_the_seat_lands_without_a_super_elastic_rebound(h, roll_deg, dy):
    """The robot releases the rod a few mm above its seat, slightly rolled in the jaws.  It
    must land, not bounce higher than it fell (restitution < 1) and be thrown off: at a
    feeder modulus of 5e7 Pa these drops rebounded 9 and 24 mm and ended 0.8 and 39 mm off."""
    rebound, X_end = drop_cell_rod(h, roll_deg, dy)
    dp, angle = pose_error(X_WO_feeder(), X_end)
    assert rebound < 0.5 * h, rebound
    assert np.linalg.norm(dp) < 1.5e-3, dp
    assert angle < math.radians(1.0)
