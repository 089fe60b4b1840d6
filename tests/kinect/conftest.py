"""Fixtures of the Kinect tests: the minimal scene rendered once per session."""

import numpy as np
import pytest
from kinect_scenes import RenderedScene, build_minimal


@pytest.fixture(scope="session")
def rendered() -> RenderedScene:
    diagram, chain, _, _ = build_minimal()
    context = diagram.CreateDefaultContext()
    ideal = np.array(chain.depth_ideal.Eval(chain.noise.GetMyContextFromRoot(context))
                     .data[:, :, 0])
    return RenderedScene(diagram, context, chain, ideal)
