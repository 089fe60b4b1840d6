"""Scenes of the Kinect tests (imported by conftest.py and the tests)."""

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from diagrams.kinect import KinectChain, KinectConfig, add_kinect, add_minimal_scene


@dataclass
class RenderedScene:
    diagram: object
    context: object
    chain: KinectChain
    ideal: np.ndarray  # the range-limited rendered depth [m], NaN invalid


def build_minimal(config: KinectConfig | None = None):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
    add_minimal_scene(plant, Parser(plant))
    plant.Finalize()
    chain = add_kinect(builder, plant, scene_graph, config or KinectConfig())
    diagram = builder.Build()
    return diagram, chain, plant, scene_graph
