"""The kernel K_G: generated from the gripper geometry, zero mean, scaled by the intercept
theorem."""

import math

import numpy as np
import pytest

from models.specs import GRIPPER
from systems.planner.kernel import (
    kernel_radii,
    kernel_radius_px,
    make_kernel,
    pixel_size,
)
from systems.planner.types import GraspMode, PlannerInputError


def test_radii_follow_jaw_and_palm_geometry():
    jx, jy = GRIPPER.jaw_size[0], GRIPPER.jaw_size[1]
    outer = kernel_radii(GRIPPER, GraspMode.OUTER)
    assert outer.centre == pytest.approx(GRIPPER.opening_max / 2)
    assert outer.annulus_out == pytest.approx(math.hypot(GRIPPER.opening_max / 2 + jx, jy / 2))
    inner = kernel_radii(GRIPPER, GraspMode.INNER)
    assert inner.centre == pytest.approx(math.hypot(GRIPPER.opening_min / 2 + jx, jy / 2))
    assert inner.annulus_out == pytest.approx(inner.centre + jx)
    palm_r = math.hypot(GRIPPER.palm_size[0] / 2, GRIPPER.palm_size[1] / 2)
    assert outer.support == pytest.approx(max(palm_r, outer.annulus_out))


@pytest.mark.parametrize("mode", [GraspMode.OUTER, GraspMode.INNER])
def test_kernel_zero_mean_rotationally_symmetric(mode):
    px = 1.0 / 580.0
    K = make_kernel(GRIPPER, mode, px, px).astype(float)
    assert K.shape[0] == K.shape[1] and K.shape[0] % 2 == 1
    # Centre +1, annulus -1 (pixels straddling the outer grasp's shared boundary mix both).
    assert K[K > 0].sum() == pytest.approx(1.0, rel=0.01)
    assert K[K < 0].sum() == pytest.approx(-1.0, rel=0.01)
    # Symmetric under the square's symmetries (a sampled rotationally symmetric function).
    np.testing.assert_allclose(K, K.T, atol=1e-7)
    np.testing.assert_allclose(K, np.rot90(K), atol=1e-7)
    # The centre is positive, the jaw annulus negative, beyond it zero.
    half = K.shape[0] // 2
    radii = kernel_radii(GRIPPER, mode)
    assert K[half, half] > 0
    r_mid = int(round(0.5 * (radii.annulus_in + radii.annulus_out) / px))
    assert K[half, half + r_mid] < 0
    assert kernel_radius_px(K) == pytest.approx(radii.annulus_out / px, abs=1.5)
    # A flat surface gives C = 0: sum of the weights.
    assert K.sum() == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("M_d", [0.7, 1.0, 1.4])
def test_kernel_scales_with_depth_as_intercept_theorem(M_d):
    """Kernel size in pixels = metric radius * f / M_d: doubling the depth halves it."""
    f = 580.0
    K = make_kernel(GRIPPER, GraspMode.OUTER, *pixel_size(M_d, f, f))
    K2 = make_kernel(GRIPPER, GraspMode.OUTER, *pixel_size(2 * M_d, f, f))
    r_out = kernel_radii(GRIPPER, GraspMode.OUTER).annulus_out
    assert kernel_radius_px(K) == pytest.approx(r_out * f / M_d, abs=1.0)
    assert kernel_radius_px(K2) == pytest.approx(r_out * f / (2 * M_d), abs=1.0)


def test_anisotropic_pixels_give_elliptic_kernel():
    K = make_kernel(GRIPPER, GraspMode.OUTER, 0.002, 0.004)
    half = K.shape[0] // 2
    cols = np.nonzero(np.abs(K[half]) > 1e-9)[0]
    rows = np.nonzero(np.abs(K[:, half]) > 1e-9)[0]
    assert (cols.max() - half) == pytest.approx(2 * (rows.max() - half), abs=2)


def test_kernel_typed_errors():
    with pytest.raises(PlannerInputError, match="pixel size"):
        make_kernel(GRIPPER, GraspMode.OUTER, 0.0, 0.001)
    with pytest.raises(PlannerInputError, match="depth"):
        pixel_size(float("nan"), 580.0, 580.0)
    with pytest.raises(PlannerInputError, match="coarse"):
        make_kernel(GRIPPER, GraspMode.OUTER, 0.5, 0.5)
