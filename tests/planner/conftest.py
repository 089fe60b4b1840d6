"""Fixtures of the planner tests: the cell's Kinect intrinsics and pose."""

import pytest

from systems.planner.roi import kinect_X_WC
from systems.planner.types import CameraIntrinsics


@pytest.fixture
def intrinsics() -> CameraIntrinsics:
    return CameraIntrinsics.kinect()


@pytest.fixture
def X_WC():
    return kinect_X_WC()
