"""gripper_spatial_inertia_S against the plant and against hand-computed values."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from diagrams.robot_plant import add_robot, jaw_opening, set_jaw_opening
from models.gripper.inertia import (
    OpeningError,
    gripper_inertial_parameters_S,
    gripper_spatial_inertia_S,
)
from models.specs import GRIPPER


@pytest.fixture(scope="module")
def plant_and_robot():
    plant = MultibodyPlant(0.002)
    robot = add_robot(plant, Parser(plant))
    plant.Finalize()
    return plant, robot


@pytest.mark.parametrize("opening", [GRIPPER.opening_min, 0.031, GRIPPER.opening_max])
def test_matches_the_plant(plant_and_robot, opening):
    plant, robot = plant_and_robot
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(3)
    plant.SetPositions(context, robot.rx60, rng.uniform(-1, 1, 6))  # pose-independent in S
    set_jaw_opening(plant, context, robot, opening)
    assert jaw_opening(plant, context, robot) == pytest.approx(opening)
    bodies = [plant.GetBodyByName(n, robot.gripper).index()
              for n in ("palm", "jaw_left", "jaw_right")]
    M_plant = plant.CalcSpatialInertia(context, robot.sensor_frame, bodies)
    M_spec = gripper_spatial_inertia_S(opening)
    np.testing.assert_allclose(M_spec.CopyToFullMatrix6(), M_plant.CopyToFullMatrix6(),
                               atol=1e-12)


def test_hand_computed_parameters():
    o = 0.04
    phi = gripper_inertial_parameters_S(o)
    m = GRIPPER.palm_mass + 2 * GRIPPER.jaw_mass
    pz, (jx, jy, jz) = GRIPPER.palm_size[2], GRIPPER.jaw_size
    z_jaw = pz + jz / 2
    assert phi[0] == pytest.approx(m)
    # Symmetric jaws: COM on the z axis.
    mcz = GRIPPER.palm_mass * pz / 2 + 2 * GRIPPER.jaw_mass * z_jaw
    np.testing.assert_allclose(phi[1:4], [0.0, 0.0, mcz], atol=1e-15)
    # I_zz about So: palm (x^2 + y^2)/12 plus the jaws' own and their offsets along x.
    px, py, _ = GRIPPER.palm_size
    x_jaw = o / 2 + jx / 2
    izz = (GRIPPER.palm_mass * (px**2 + py**2) / 12
           + 2 * GRIPPER.jaw_mass * ((jx**2 + jy**2) / 12 + x_jaw**2))
    assert phi[9] == pytest.approx(izz, rel=1e-12)
    np.testing.assert_allclose(phi[[5, 6, 8]], 0.0, atol=1e-15)  # no products of inertia
    # Opening the jaws moves mass away from the z axis: I_zz and I_yy grow, I_xx does not.
    wider = gripper_inertial_parameters_S(o + 0.01)
    assert wider[9] > phi[9] and wider[7] > phi[7]
    assert wider[4] == pytest.approx(phi[4], rel=1e-12)


@pytest.mark.parametrize("bad", [0.0, 0.07, float("nan"), -0.01])
def test_opening_out_of_range_raises(bad):
    with pytest.raises(OpeningError, match="opening"):
        gripper_spatial_inertia_S(bad)
