"""Every model of the cell in one plant: RX60 with F/T sensor and gripper, fixtures, bins,
floor and a settled pile (shared by the cell, the capture command and the benchmarks)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from diagrams.pile import Pile, add_parts
from diagrams.plant_config import cell_plant_config
from diagrams.robot_plant import RobotModel, add_fixtures, add_robot
from models.bins import add_bins

FLOOR_SIZE = (3.0, 3.0, 0.02)  # the cell's floor slab, its top face at z = 0 [m]


def add_floor(plant: MultibodyPlant) -> None:
    """A floor slab with its top at z = 0 (visible to the Kinect beyond the bins)."""
    X = RigidTransform([0.0, 0.0, -FLOOR_SIZE[2] / 2])
    props = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(0.5, 0.5), properties=props)
    plant.RegisterCollisionGeometry(plant.world_body(), X, Box(*FLOOR_SIZE), "floor_c", props)
    plant.RegisterVisualGeometry(plant.world_body(), X, Box(*FLOOR_SIZE), "floor_v",
                                 np.array([0.35, 0.36, 0.38, 1.0]))


@dataclass
class CellModels:
    plant: MultibodyPlant  # not finalized
    scene_graph: SceneGraph
    parser: Parser
    robot: RobotModel
    part_instances: list  # in the order of pile.specs


def add_cell_models(builder: DiagramBuilder, pile: Pile) -> CellModels:
    """Add the cell's plant (not finalized) with every model and the pile's parts."""
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    parser = Parser(plant)
    robot = add_robot(plant, parser)
    add_fixtures(plant, parser)
    add_bins(plant, parser)
    add_floor(plant)
    specs = {s.name: s for s in pile.specs}
    instances = add_parts(plant, parser, [s.name for s in pile.specs], specs)
    return CellModels(plant, scene_graph, parser, robot, instances)
