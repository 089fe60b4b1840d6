"""A flat part resting on the bin floor stops spinning about the vertical (Coulomb friction
over its face), with the contact the cell uses for parts.

Found by U3 (results/u3/README.md): in the unknown-objects campaign every ABS-brick empty
grasp re-run with ground truth had the brick spinning in place at ~20 deg/s (0.0 mm
translation) from the moment a neighbour was grasped, so the planner's image, taken in
the transfer ~2.4 s before the grasp, showed it 51-58 deg from where the jaws met it.
With the cell's rigid parts (``CellOptions.rigid_parts``: part-bin contact falls back to
point contact) a box face on the floor touches at one point at a time, which carries no
friction torque about the contact normal (``diagrams/plant_config.py`` documents the
chatter), so the spin does not decay.  A 48 x 19 mm face pressed by its weight with
mu = 0.5 stops a 0.4 rad/s spin within milliseconds: physically it must be ~0 after 0.5 s,
and a brick put down at rest must stay at rest (the rigid one spins up on its own to
~0.65 rad/s within 0.5 s).
"""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.pile import add_parts, part_body
from diagrams.plant_config import cell_plant_config
from diagrams.ring_contact import add_ring_meshes, filter_ring_contact, is_ring_mesh
from diagrams.station import make_bins_compliant, make_parts_rigid
from models.bins import add_bins, bin_interior_bounds
from models.parts import PART_LIBRARY
from models.specs import PISTON_ROD


def _part_on_the_floor(rigid: bool, compliant_bins: bool, part: str,
                       ring_meshes: bool = False):
    """(plant, simulator, plant context, body) of ``part`` lying flat (z_O up) a hair
    above the middle of the bin floor, 0.3 s after it was put down; ``ring_meshes``: the
    rod touches the bin through its ring meshes (``CellOptions.ring_meshes``)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    parser = Parser(plant)
    bins = add_bins(plant, parser)
    spec = PART_LIBRARY[part]
    (m,) = add_parts(plant, parser, [spec.name], {spec.name: spec})
    if ring_meshes:
        add_ring_meshes(plant, scene_graph, [m])
    plant.Finalize()
    if rigid:
        make_parts_rigid(plant, scene_graph, [m])
    if compliant_bins:
        make_bins_compliant(plant, scene_graph)
    if ring_meshes:
        filter_ring_contact(plant, scene_graph, [m], [bins.bin, bins.drop_bin])
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    body = part_body(plant, m)
    lo, hi = bin_interior_bounds()
    centre = 0.5 * (lo + hi)
    # the brick's origin at its centre (19 mm tall), the rod's at mid-thickness of its
    # 20 mm rings, 50 mm off centre so that its 150 mm fit the floor
    half = {"brick_abs": (0.0, 0.0095), "piston_rod": (-0.05, PISTON_ROD.ring_thickness / 2)}
    dx, dz = half[part]
    p = np.array([centre[0] + dx, centre[1], lo[2] + dz + 1e-4])
    plant.SetFreeBodyPose(pc, body, RigidTransform(RollPitchYaw(0, 0, 0.3), p))
    sim.AdvanceTo(0.3)  # settle
    return plant, sim, pc, body


def _spin_after(rigid: bool, spin: float, duration: float = 0.5,
                compliant_bins: bool = False, part: str = "brick_abs",
                ring_meshes: bool = False) -> tuple[float, float]:
    """(yaw rate [rad/s], yaw turned [deg]) of an ABS brick lying on its 48 x 24 face (or
    ``part``) on the bin floor, ``duration`` after it was given ``spin`` [rad/s] about the
    vertical."""
    plant, sim, pc, body = _part_on_the_floor(rigid, compliant_bins, part, ring_meshes)
    plant.SetFreeBodySpatialVelocity(pc, body, SpatialVelocity([0, 0, spin], [0, 0, 0]))
    yaw0 = RollPitchYaw(plant.EvalBodyPoseInWorld(pc, body).rotation()).yaw_angle()
    sim.AdvanceTo(0.3 + duration)
    w = plant.EvalBodySpatialVelocityInWorld(pc, body).rotational()[2]
    yaw1 = RollPitchYaw(plant.EvalBodyPoseInWorld(pc, body).rotation()).yaw_angle()
    return float(w), math.degrees(abs(math.remainder(yaw1 - yaw0, 2 * math.pi)))


@pytest.mark.parametrize("rigid", [
    False,
    pytest.param(True, marks=pytest.mark.xfail(
        strict=True, reason="known artefact (results/u3/README.md): rigid parts rest on one "
        "point contact, no friction torque about the normal; the spin does not decay")),
])
@pytest.mark.parametrize("spin", [0.0, 0.4])  # at rest; the campaign's bricks' ~0.37 rad/s
def test_a_brick_on_the_floor_does_not_spin(rigid, spin):
    w, turned = _spin_after(rigid, spin)
    assert abs(w) < 0.02  # [rad/s]
    assert turned < 5.0  # [deg]


@pytest.mark.parametrize("spin", [0.0, 0.4])
def test_compliant_bins_stop_a_rigid_brick_spinning(spin):
    """``CellOptions.compliant_bins``: the cell's rigid part on a compliant bin floor rests
    on a contact patch, whose friction torque stops the spin as Coulomb friction must."""
    w, turned = _spin_after(True, spin, compliant_bins=True)
    assert abs(w) < 0.02  # [rad/s]
    assert turned < 5.0  # [deg]


# Rigid bins for the rods (``CellOptions.compliant_bins = False``, bin picking's faster
# option, results/session24/README.md): the rigid rod touches a rigid floor at one point per
# ring segment (18), which together carry the friction torque a single point cannot.
@pytest.mark.parametrize("compliant_bins", [False, True])
@pytest.mark.parametrize("spin", [0.0, 0.4])
def test_a_rigid_rod_on_either_floor_does_not_spin(compliant_bins, spin):
    w, turned = _spin_after(True, spin, compliant_bins=compliant_bins, part="piston_rod")
    assert abs(w) < 0.02  # [rad/s]
    assert turned < 0.5  # [deg]: 0.4 rad/s stopped within ~20 ms (0.46 deg) at the most


@pytest.mark.parametrize("compliant_bins, ring_meshes", [(False, False), (True, False),
                                                         (True, True)])
def test_a_rigid_rod_pushed_on_either_floor_slides_as_coulomb_friction_says(compliant_bins,
                                                                            ring_meshes):
    """Pushed at 50 mm/s, the rod stops after v^2 / (2 mu g): mu = 2 * 0.5 * 0.6 / 1.1
    (rod steel 0.5, bin 0.6, Drake's combination) gives 0.234 mm; SAP's regularised
    friction lets it stop a little sooner.  It must not creep on: at rest 0.5 s later.
    The same through the ring meshes (``CellOptions.ring_meshes``)."""
    plant, sim, pc, body = _part_on_the_floor(True, compliant_bins, "piston_rod",
                                              ring_meshes)
    p0 = plant.EvalBodyPoseInWorld(pc, body).translation()
    plant.SetFreeBodySpatialVelocity(pc, body, SpatialVelocity([0, 0, 0], [0.05, 0, 0]))
    sim.AdvanceTo(sim.get_context().get_time() + 0.5)
    slid = np.linalg.norm(plant.EvalBodyPoseInWorld(pc, body).translation() - p0)
    mu = 2 * 0.5 * 0.6 / (0.5 + 0.6)
    coulomb = 0.05 ** 2 / (2 * mu * 9.81)
    assert 0.7 * coulomb < slid < 1.05 * coulomb
    assert np.linalg.norm(plant.EvalBodySpatialVelocityInWorld(pc, body).translational()) < 1e-3


@pytest.mark.parametrize("spin", [0.0, 0.4])
def test_a_rod_on_its_ring_meshes_does_not_spin(spin):
    """``CellOptions.ring_meshes``: the rod's two ring meshes on the compliant floor carry
    the friction torque as its 18 segments did."""
    w, turned = _spin_after(True, spin, compliant_bins=True, part="piston_rod",
                            ring_meshes=True)
    assert abs(w) < 0.02  # [rad/s]
    assert turned < 0.5  # [deg]


def test_a_rod_on_its_ring_meshes_touches_the_floor_through_them_only():
    """One patch a ring mesh and no segment patch (the segments' patches without the
    meshes); the rod rests as high as on its segments (the meshes are their outline)."""
    got = {}
    for ring_meshes in (False, True):
        plant, sim, pc, body = _part_on_the_floor(True, True, "piston_rod", ring_meshes)
        inspector = plant.get_geometry_query_input_port().Eval(pc).inspector()
        res = plant.get_contact_results_output_port().Eval(pc)
        rod = set(plant.GetCollisionGeometriesForBody(body))
        touching = []
        for i in range(res.num_hydroelastic_contacts()):
            cs = res.hydroelastic_contact_info(i).contact_surface()
            (g,) = {cs.id_M(), cs.id_N()} & rod
            touching.append(is_ring_mesh(inspector.GetName(g)))
        got[ring_meshes] = (plant.EvalBodyPoseInWorld(pc, body).translation()[2], touching)
    (z_boxes, by_boxes), (z_rings, by_rings) = got[False], got[True]
    assert len(by_boxes) >= 10 and not any(by_boxes)  # a patch per segment on the floor
    assert by_rings == [True, True]
    assert abs(z_rings - z_boxes) < 1e-5  # [m]
