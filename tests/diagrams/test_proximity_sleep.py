"""The sleeper's "proximity" wake rule (diagrams.sleep, SleepConfig(wake="proximity")): a
sleeping part wakes when the robot's geometry, or a moving part's, comes within
``wake_margin`` (plus the distance it can travel before the next check) of its own; it
sleeps again only with the robot farther than ``sleep_margin``.  The sphere covers behind it
contain their shapes."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Box, Capsule, Cylinder, ProximityProperties
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from diagrams.pile import part_body
from diagrams.plant_config import cell_plant_config
from diagrams.sleep import PartSleeper, SleepConfig, SleepConfigError, shape_spheres
from models.parts import PART_LIBRARY

PROBE = (0.012, 0.014, 0.06)  # a jaw-sized box [m]


@pytest.mark.parametrize("shape, sample", [
    (Box(0.12, 0.01, 0.008), lambda u: (u - 0.5) * [0.12, 0.01, 0.008]),
    (Cylinder(0.04, 0.035), lambda u: np.c_[0.04 * np.sqrt(u[:, 0]) * np.cos(6.3 * u[:, 1]),
                                           0.04 * np.sqrt(u[:, 0]) * np.sin(6.3 * u[:, 1]),
                                           0.035 * (u[:, 2] - 0.5)]),
    (Capsule(0.06, 0.29), lambda u: np.c_[0.06 * np.sqrt(u[:, 0]) * np.cos(6.3 * u[:, 1]),
                                         0.06 * np.sqrt(u[:, 0]) * np.sin(6.3 * u[:, 1]),
                                         0.41 * (u[:, 2] - 0.5)]),
])
def test_the_sphere_cover_contains_its_shape_and_stays_tight(shape, sample):
    X = RigidTransform(RollPitchYaw(0.3, -0.2, 1.0), [0.1, -0.05, 0.2])
    centres, radii = shape_spheres(shape, X)
    u = np.random.default_rng(0).random((4000, 3))
    p = X.multiply(np.asarray(sample(u)).T).T  # points of the shape (the capsule's hull)
    d = np.linalg.norm(p[:, None, :] - centres[None], axis=2) - radii[None]
    assert d.min(axis=1).max() <= 1e-12  # every point is inside some sphere
    # tight: a long thin shape is cut along its axis, not wrapped in one big sphere
    half = max(np.linalg.norm(np.ptp(p, axis=0)) / 2, 1e-9)
    assert radii.max() < 0.75 * half or len(radii) == 1


def scene(config: SleepConfig, robot: bool = True):
    """Two piston rods lying 0.3 m apart and a free jaw-sized probe body (the "robot",
    carrying the gripper frame G); no gravity needed: only the sleeper's rules are run."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    rods = [parser.AddModels(str(PART_LIBRARY["piston_rod"].sdf))[0] for _ in range(2)]
    probe = plant.AddRigidBody("probe", plant.AddModelInstance("robot"),
                               SpatialInertia.SolidBoxWithMass(0.05, *PROBE))
    plant.RegisterCollisionGeometry(probe, RigidTransform(), Box(*PROBE), "probe_c",
                                    ProximityProperties())
    G = plant.AddFrame(FixedOffsetFrame("G", probe.body_frame(), RigidTransform()))
    plant.Finalize()
    sleeper = PartSleeper(plant, scene_graph, rods, G, [plant.world_body()], config,
                          robot_bodies=(probe,) if robot else ())
    diagram = builder.Build()
    root = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(root)
    bodies = [part_body(plant, m) for m in rods]
    for k, b in enumerate(bodies):
        plant.SetFreeBodyPose(pc, b, RigidTransform([0.3 * k, 0.0, 0.0]))
    return plant, sleeper, root, pc, bodies, probe


def gap(plant, pc, body_a, body_b) -> float:
    """The true least distance [m] between the two bodies' collision geometries."""
    query = plant.get_geometry_query_input_port().Eval(pc)
    return min(query.ComputeSignedDistancePairClosestPoints(a, b).distance
               for a in plant.GetCollisionGeometriesForBody(body_a)
               for b in plant.GetCollisionGeometriesForBody(body_b))


def place_at_gap(plant, pc, mover, fixed, target: float, axis: int, reach: float) -> None:
    """Move ``mover`` from ``fixed``'s origin along world ``axis`` (bisecting over
    [0, ``reach``] m) until the gap between them is ``target`` [m]."""
    p0 = plant.EvalBodyPoseInWorld(pc, fixed).translation()
    step = np.eye(3)[axis]
    lo, hi = 0.0, reach
    for _ in range(50):
        x = 0.5 * (lo + hi)
        plant.SetFreeBodyPose(pc, mover, RigidTransform(p0 + x * step))
        lo, hi = (x, hi) if gap(plant, pc, mover, fixed) < target else (lo, x)
    plant.SetFreeBodyPose(pc, mover, RigidTransform(p0 + hi * step))


def place_probe_at_gap(plant, pc, rod, probe, target: float) -> None:
    """Put the probe above the rod's origin, lowered until its gap to the rod is ``target``."""
    place_at_gap(plant, pc, probe, rod, target, axis=2, reach=0.2)


def test_the_robot_wakes_only_the_part_it_comes_near():
    config = SleepConfig(wake="proximity")
    plant, sleeper, root, pc, (rod, far), probe = scene(config)
    sleeper.sleep_all(root)
    place_probe_at_gap(plant, pc, rod, probe, 0.05)  # 5 cm: both stay asleep
    root.SetTime(0.02)
    sleeper.update(root)
    assert sleeper.asleep.tolist() == [True, True]
    # the sphere covers are conservative: a true gap of half the margin always wakes
    place_probe_at_gap(plant, pc, rod, probe, 0.5 * config.wake_margin)
    root.SetTime(0.04)
    sleeper.update(root)
    assert sleeper.asleep.tolist() == [False, True]  # the rod 0.3 m away sleeps on


def test_a_fast_robot_wakes_a_part_from_farther_away():
    config = SleepConfig(wake="proximity")
    plant, sleeper, root, pc, (rod, _), probe = scene(config)
    sleeper.sleep_all(root)
    # 2 cm gap: outside the 1 cm margin at rest ...
    place_probe_at_gap(plant, pc, rod, probe, 0.02)
    root.SetTime(0.02)
    sleeper.update(root)
    assert sleeper.asleep[0]
    # ... inside it when the probe descends at 1 m/s: 1.5 periods of travel = 3 cm
    plant.SetFreeBodySpatialVelocity(pc, probe, SpatialVelocity(np.zeros(3), [0, 0, -1.0]))
    root.SetTime(0.04)
    sleeper.update(root)
    assert not sleeper.asleep[0]


def test_a_moving_part_wakes_its_neighbour_a_resting_one_does_not():
    config = SleepConfig(wake="proximity")
    plant, sleeper, root, pc, (rod, other), probe = scene(config)
    plant.SetFreeBodyPose(pc, probe, RigidTransform([0.0, 0.0, 1.0]))  # far away
    # the other rod 5 mm beside the first one (along y: the rods' width direction)
    place_at_gap(plant, pc, other, rod, 0.005, axis=1, reach=0.4)
    sleeper.sleep_all(root)
    sleeper.wake(root, [rod.model_instance()])
    root.SetTime(0.02)
    sleeper.update(root)  # the awake rod rests: its neighbour sleeps on
    assert sleeper.asleep.tolist() == [False, True]
    plant.SetFreeBodySpatialVelocity(pc, rod, SpatialVelocity(np.zeros(3), [0, 0.05, 0]))
    root.SetTime(0.04)
    sleeper.update(root)
    assert sleeper.asleep.tolist() == [False, False]


@pytest.mark.parametrize("gap, sleeps", [(0.1, True), (0.015, False)])
def test_a_resting_part_sleeps_only_with_the_robot_beyond_the_sleep_margin(gap, sleeps):
    config = SleepConfig(wake="proximity")
    plant, sleeper, root, pc, (rod, _), probe = scene(config)
    place_probe_at_gap(plant, pc, rod, probe, gap)
    t = 0.0
    while t < config.rest_time + 0.1:
        t += config.period
        root.SetTime(t)
        sleeper.update(root)
    assert bool(sleeper.asleep[0]) is sleeps


@pytest.mark.parametrize("kwargs, match", [
    (dict(wake="nearby"), "sleep.wake must be one of"),
    (dict(wake_margin=0.0), "sleep.wake_margin must be > 0"),
    (dict(wake_margin=0.05, sleep_margin=0.02), "sleep_margin must be >= sleep.wake_margin"),
])
def test_bad_proximity_settings_name_the_field(kwargs, match):
    with pytest.raises(SleepConfigError, match=match):
        SleepConfig(**kwargs).validate()


def test_the_proximity_rule_needs_the_robot_bodies():
    with pytest.raises(SleepConfigError, match="robot_bodies"):
        scene(SleepConfig(wake="proximity"), robot=False)
