"""The drop into the drop bin puts the held part's centre of mass (from the F/T wrench)
over the bin's centre: a rod held at one end would otherwise land across a wall."""

from __future__ import annotations

import numpy as np
import pytest

from systems.motion.kinematics import fk_gripper, fk_sensor
from systems.supervisor.logic import (
    DROP_MIN_LOAD,
    DROP_SHIFT_MAX,
    SupervisorInputs,
    drop_shift_from_wrench,
    held_load,
)
from systems.supervisor.state import SupervisorConfig

G = 9.81


def _inputs(q, f_S, tau_S):
    return SupervisorInputs(t=0.0, q=q, otg=None, gripper=None, kinect_seq=0, plan=None,
                            estimate=None, f_S=f_S, arm_in_view=lambda: False, truth=None,
                            tau_S=tau_S)


def _static_wrench(q, m, p_WC, f0, tau0):
    """The empty tool's wrench (f0, tau0) plus a part of mass m with its COM at p_WC: the
    sensor carries its weight, +m g up in W, and the torque of that about So."""
    X_WS = fk_sensor(q)
    R_SW = X_WS[:3, :3].T
    dF = R_SW @ np.array([0.0, 0.0, m * G])
    p_SC = R_SW @ (p_WC - X_WS[:3, 3])
    return f0 + dF, tau0 + np.cross(p_SC, dF)


@pytest.mark.parametrize("offset", [(0.06, 0.0), (-0.03, 0.05), (0.0, 0.0)])
def test_the_com_offset_from_g_is_recovered_from_the_wrench(offset):
    q = np.array(SupervisorConfig().home_q)
    X_WG = fk_gripper(q)
    p_WC = X_WG[:3, 3] + np.array([offset[0], offset[1], -0.01])
    rng = np.random.default_rng(0)
    f0, tau0 = rng.normal(size=3), 0.1 * rng.normal(size=3)
    f, tau = _static_wrench(q, 0.389, p_WC, f0, tau0)
    shift = drop_shift_from_wrench(np.concatenate([f0, tau0]), _inputs(q, f, tau))
    np.testing.assert_allclose(shift, offset, atol=1e-9)


def test_the_shift_is_clipped_and_needs_a_load_and_a_reference():
    q = np.array(SupervisorConfig().home_q)
    X_WG = fk_gripper(q)
    ref = np.zeros(6)
    f, tau = _static_wrench(q, 0.3, X_WG[:3, 3] + [0.5, 0.0, 0.0], np.zeros(3), np.zeros(3))
    shift = drop_shift_from_wrench(ref, _inputs(q, f, tau))
    assert np.linalg.norm(shift) == pytest.approx(DROP_SHIFT_MAX) and shift[0] > 0
    light = 0.5 * DROP_MIN_LOAD / G
    f, tau = _static_wrench(q, light, X_WG[:3, 3] + [0.05, 0, 0], np.zeros(3), np.zeros(3))
    assert drop_shift_from_wrench(ref, _inputs(q, f, tau)) is None
    assert drop_shift_from_wrench(None, _inputs(q, f, tau)) is None
    assert drop_shift_from_wrench(ref, _inputs(q, f, None)) is None


def test_the_held_load_is_logged_as_mass_and_unclipped_com_offset():
    """CycleRecord.load_kg / load_offset_mm: what hung from the jaws at the depart's end."""
    q = np.array(SupervisorConfig().home_q)
    X_WG = fk_gripper(q)
    f0, tau0 = np.array([0.3, -0.2, 9.0]), np.array([0.01, 0.02, -0.01])
    ref = np.concatenate([f0, tau0])
    f, tau = _static_wrench(q, 0.389, X_WG[:3, 3] + [0.12, 0.05, -0.02], f0, tau0)
    m, offset = held_load(ref, _inputs(q, f, tau))
    assert m == pytest.approx(0.389, rel=1e-9)
    assert offset == pytest.approx(0.13, rel=1e-9)  # beyond DROP_SHIFT_MAX: not clipped
    m, offset = held_load(ref, _inputs(q, f0, tau0))  # nothing held
    assert m == pytest.approx(0.0, abs=1e-12) and np.isnan(offset)
    assert all(np.isnan(held_load(None, _inputs(q, f, tau))))
