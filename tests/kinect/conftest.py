"""Fixtures of the Kinect tests: the minimal scene rendered once per session."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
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


@pytest.fixture(scope="session")
def rendered() -> RenderedScene:
    diagram, chain, _, _ = build_minimal()
    context = diagram.CreateDefaultContext()
    ideal = np.array(chain.depth_ideal.Eval(chain.noise.GetMyContextFromRoot(context))
                     .data[:, :, 0])
    return RenderedScene(diagram, context, chain, ideal)
