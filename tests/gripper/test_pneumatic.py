"""PneumaticGripper against the physics of the spec: stroke lag, stall force, friction hold."""

import math

import numpy as np
import pytest

from diagrams.plant_config import PART_CONTACT
from models.specs import GRIPPER, PISTON_ROD
from systems.gripper.pneumatic import PneumaticGripper
from systems.gripper.pneumatic_model import (
    PneumaticParameterError,
    PneumaticParams,
    PneumaticTypeError,
    jaw_force,
    stable,
    step_reference,
    target,
)

STROKE = GRIPPER.opening_max - GRIPPER.opening_min


def crossing_time(t, y, level):
    """First time y crosses ``level`` (linear interpolation between samples)."""
    s = np.sign(y - level)
    i = int(np.argmax(s != s[0]))
    assert i > 0, "no crossing"
    return t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1])


@pytest.mark.parametrize("close", [True, False])
def test_free_stroke_time_constant_within_20_percent(rig_builder, close):
    rig = rig_builder(1.0 if close else 0.0, initially_closed=not close)
    rig.simulator.AdvanceTo(0.4)
    t, opening = rig.opening_trace()
    start = GRIPPER.opening_max if close else GRIPPER.opening_min
    level = start + (-1 if close else 1) * (1 - math.exp(-1)) * STROKE
    t63 = crossing_time(t, opening, level)
    assert t63 == pytest.approx(GRIPPER.stroke_time, rel=0.2)
    end = GRIPPER.opening_min if close else GRIPPER.opening_max
    assert opening[-1] == pytest.approx(end, abs=1e-4)  # at the end stop


def test_closed_on_nothing_ends_at_min_opening(rig_builder):
    rig = rig_builder(1.0)
    rig.simulator.AdvanceTo(0.5)
    _, opening = rig.opening_trace()
    assert opening[-1] == pytest.approx(GRIPPER.opening_min, abs=1e-4)
    assert np.all(opening >= GRIPPER.opening_min - 1e-4)


def sink_bound(force: float, depth_scale: float, area: float) -> float:
    """Upper bound (2x the estimate) of how far a jaw sinks into a compliant-hydroelastic
    part: pressure E x / depth_scale over the contact area balances ``force`` [m]."""
    return 2.0 * force * depth_scale / (PART_CONTACT.hydroelastic_modulus * area)


def jaw_normal_forces(rig):
    """|x-force| the left and right jaws exert on the box, from the contact results
    (hydroelastic patches and point pairs) [N]."""
    plant, context = rig.plant, rig.plant_context
    results = plant.get_contact_results_output_port().Eval(context)
    inspector = plant.EvalSceneGraphInspector(context)
    jaws = {plant.GetBodyByName(n, rig.gripper_instance).index(): n
            for n in ("jaw_left", "jaw_right")}
    total = {"jaw_left": 0.0, "jaw_right": 0.0}
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        for body in (info.bodyA_index(), info.bodyB_index()):
            if body in jaws:
                total[jaws[body]] += abs(info.contact_force()[0])
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        for geometry in (surface.id_M(), surface.id_N()):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(geometry)).index()
            if body in jaws:
                total[jaws[body]] += abs(info.F_Ac_W().translational()[0])
    return total


def test_stall_force_equals_grip_force(rig_builder):
    width = 0.030
    rig = rig_builder(1.0, box_size=(width, 0.03, 0.04), box_fixed=True)
    rig.simulator.AdvanceTo(0.4)
    forces = jaw_normal_forces(rig)
    for name in ("jaw_left", "jaw_right"):
        assert forces[name] == pytest.approx(GRIPPER.grip_force, rel=0.05), name
    # The compliant pads and box sink in a little under 60 N, never open up.
    _, opening = rig.opening_trace()
    sink = 2 * sink_bound(GRIPPER.grip_force, 0.03 / 2, GRIPPER.jaw_size[1] * 0.03)
    assert width - sink < opening[-1] < width


@pytest.mark.parametrize("mass, held", [(0.3, True), (15.0, False)])
def test_box_held_by_friction_against_gravity(rig_builder, mass, held):
    """0.3 kg is held (capacity 2 mu F = 96 N); 15 kg (147 N) slips and stays down."""
    size, lift = (0.03, 0.03, 0.04), 0.10
    rig = rig_builder(1.0, box_size=size, box_mass=mass, table=True, box_depth=0.03,
                      lift_profile=([0, 0.3, 0.8, 1.1], [0, 0, -lift, -lift]))
    z0, zg0 = rig.box_pose().translation()[2], rig.G_pose().translation()[2]
    rig.simulator.AdvanceTo(1.1)
    rise = rig.box_pose().translation()[2] - z0
    g_rise = rig.G_pose().translation()[2] - zg0
    assert g_rise == pytest.approx(lift, abs=0.001)  # the lift did its job
    if held:
        assert rise == pytest.approx(g_rise, abs=0.001)
        p_GB = rig.G_pose().inverse() @ rig.box_pose()
        np.testing.assert_allclose(p_GB.translation()[:2], 0.0, atol=0.002)
    else:
        assert abs(rise) < 0.005
        assert rig.G_pose().translation()[2] > rig.z_g0 + lift - 0.002


@pytest.mark.parametrize("x_com", [0.0, 0.035])
def test_inner_grasp_opens_against_a_bore_and_holds_it(rig_builder, x_com):
    """Closed jaws in the 36 mm big-end bore of a 0.39 kg steel ring open against its wall
    (60 N each) and lift it by friction, also with the COM 35 mm off the bore axis
    (a piston rod's), i.e. off the line through the two contacts."""
    ring = (PISTON_ROD.big_end_bore / 2, PISTON_ROD.big_end_od / 2,
            PISTON_ROD.ring_thickness, 0.39, x_com)
    lift = 0.08
    rig = rig_builder(0.0, ring=ring, initially_closed=True, table=True, box_depth=0.018,
                      lift_profile=([0, 0.3, 0.8, 1.1], [0, 0, -lift, -lift]))
    z0 = rig.box_pose().translation()[2]
    rig.simulator.AdvanceTo(0.3)
    _, opening = rig.opening_trace()
    # The jaws' outer faces at the wall: inner-face opening = bore - 2 jaw thicknesses,
    # plus the sink of the jaws into the compliant wall; the 16-gon bore's neighbouring
    # facets meet the jaw's corners (half width w) a little earlier, at x_corner.
    r_in, a = PISTON_ROD.big_end_bore / 2, 2 * np.pi / 16
    x_corner = (r_in - GRIPPER.jaw_size[1] / 2 * np.sin(a)) / np.cos(a)
    wall = (PISTON_ROD.big_end_od - PISTON_ROD.big_end_bore) / 4  # half the wall [m]
    sink = 2 * sink_bound(GRIPPER.grip_force, wall, GRIPPER.jaw_size[1] * 0.018)
    low = 2 * (x_corner - GRIPPER.jaw_size[0])
    high = PISTON_ROD.big_end_bore - 2 * GRIPPER.jaw_size[0] + sink
    assert low < opening[-1] < high
    rig.simulator.AdvanceTo(1.1)
    assert rig.box_pose().translation()[2] - z0 == pytest.approx(lift, abs=0.002)
    R_WB = rig.box_pose().rotation()
    assert R_WB.col(2)[2] > np.cos(np.radians(2.0))  # still level: no swing about x_G


def test_model_functions_known_answers():
    p = PneumaticParams()
    assert target(p, True) == pytest.approx(p.x_closed - p.overdrive)
    assert target(p, False) == pytest.approx(p.x_open + p.overdrive)
    # Stalled far from the target: saturates at +-F.
    assert jaw_force(p, target(p, True), True, 0.015) == pytest.approx(-p.grip_force)
    assert jaw_force(p, target(p, False), False, 0.010) == pytest.approx(p.grip_force)
    # Tracking: x = x_ref gives just the damping feed-forward c v_ref.
    x_ref = 0.02
    v_ref = (target(p, True) - x_ref) / p.tau_ref
    assert jaw_force(p, x_ref, True, x_ref) == pytest.approx(p.jaw_damping * v_ref)
    # The lag is exact: after tau_ref, 1/e of the distance to the target remains.
    x, n = p.x_open, round(p.tau_ref / p.time_step)
    for _ in range(n):
        x = step_reference(p, x, True)
    remaining = (x - target(p, True)) / (p.x_open - target(p, True))
    assert remaining == pytest.approx(math.exp(-n * p.time_step / p.tau_ref), rel=1e-12)
    assert stable(p)


@pytest.mark.parametrize("field, value, error", [
    ("grip_force", -1.0, PneumaticParameterError),
    ("stroke_time", 0.0, PneumaticParameterError),
    ("jaw_damping", float("nan"), PneumaticParameterError),
    ("overdrive", "2 mm", PneumaticTypeError),
    ("jaw_mass", True, PneumaticTypeError),
    ("opening_min", 0.07, PneumaticParameterError),
    ("time_step", 0.02, PneumaticParameterError),
    ("time_step", 0.006, PneumaticParameterError),  # unstable jaw loop
])
def test_typed_errors(field, value, error):
    with pytest.raises(error, match=field if field != "opening_min" else "opening_min"):
        PneumaticParams(**{field: value})
    assert issubclass(error, ValueError | TypeError)


def test_system_constructor_errors_and_ports():
    with pytest.raises(PneumaticTypeError, match="params"):
        PneumaticGripper(params={"grip_force": 60.0})
    with pytest.raises(PneumaticTypeError, match="initially_closed"):
        PneumaticGripper(initially_closed="yes")
    system = PneumaticGripper()
    context = system.CreateDefaultContext()
    system.get_command_input_port().FixValue(context, [1.0])
    system.get_jaw_state_input_port().FixValue(context, [0.01, 0.02, 0.0, 0.0])
    forces = system.get_jaw_forces_output_port().Eval(context)
    np.testing.assert_allclose(forces, [GRIPPER.grip_force] * 2)  # x_ref still open
    assert system.get_opening_output_port().Eval(context)[0] == pytest.approx(0.03)
