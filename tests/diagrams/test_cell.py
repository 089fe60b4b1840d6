"""The whole cell: the Diagram holds every named system; one pick through the CLI; the
full known-part cycle (slow)."""

from __future__ import annotations

import json

import pytest

from diagrams.cell import main
from diagrams.pile import PileConfig
from diagrams.station import CellOptions, CellOptionsError, build_cell

EXPECTED_SYSTEMS = {
    "plant": "MultibodyPlant", "kinect_sensor": "RgbdSensor", "kinect_noise": "KinectNoise",
    "kinect_averager": "FrameAverager", "kinect_correction": "MarkerDepthCorrection",
    "gripper_pose_planner": "GripperPosePlanner", "cell_supervisor": "CellSupervisor",
    "otg": "OtgController", "pneumatic_gripper": "PneumaticGripper",
    "gripper_driver": "GripperDriver", "ft_sensor": "ForceTorqueSensor",
    "encoder_kalman_filter": "EncoderKalmanFilter",
    "inertial_parameter_estimator": "InertialParameterEstimator",
    "skld_switch": "SkldSwitch", "inertial_pose": "InertialPose",
    "grasp_clue": "GraspClue",
}


def test_diagram_contains_every_named_system():
    cell = build_cell(CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=2)))
    systems = {s.get_name(): type(s).__name__ for s in cell.diagram.GetSystems()}
    for name, kind in EXPECTED_SYSTEMS.items():
        assert name in systems, f"no system named {name!r}"
        assert kind in systems[name] or kind == "MultibodyPlant", (name, systems[name])
    assert "MultibodyPlant" in systems["plant"]
    # the depth-image clue feeds InertialPose (known mode)
    assert cell.grasp_clue is not None
    pose = cell.estimation.pose
    assert cell.diagram.connection_map()[(pose, pose.clue_input.get_index())] == \
        (cell.grasp_clue, cell.grasp_clue.clue_output.get_index())
    # the contact-modelled gripper: two prismatic jaws driven by the pneumatic model
    assert [j.name() for j in cell.robot.jaw_joints] == ["jaw_left_joint", "jaw_right_joint"]
    # the IMU reads in the frame of the plant step's start: it takes the plant's body poses
    imu = cell.diagram.GetSubsystemByName("imu_noise")
    assert cell.diagram.connection_map()[(imu, imu.body_poses_input.get_index())] == \
        (cell.plant, cell.plant.get_body_poses_output_port().get_index())
    # ... and the estimator takes alpha as that step's own difference
    assert cell.estimation.estimator._cfg.alpha_difference == "first"


def test_bad_cell_options_name_the_field():
    with pytest.raises(CellOptionsError, match="mode"):
        build_cell(CellOptions(mode="sometimes"))
    with pytest.raises(CellOptionsError, match="cycles"):
        build_cell(CellOptions(cycles=0))
    for bad in (0.0, -0.04, float("nan"), "4 cm"):
        with pytest.raises(CellOptionsError, match="max_lever"):
            build_cell(CellOptions(max_lever=bad))


def test_cli_rejects_bad_arguments(capsys):
    with pytest.raises(SystemExit):
        main(["--parts", "-3"])
    assert "whole number >= 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--pile", "sand"])


def test_cli_no_standby_keeps_the_arm_at_home_while_it_waits():
    """The standby is on in unknown mode and off in known mode by default (bin picking
    seated fewer rods with it, results/session8); --no-standby turns it off everywhere."""
    from diagrams.campaign_trial import TrialSettings, cell_options_for
    from diagrams.cell import make_parser
    from diagrams.cell_run import options_from_args

    assert options_from_args(make_parser().parse_args([])).standby is None
    assert options_from_args(make_parser().parse_args(["--no-standby"])).standby is False
    assert cell_options_for("unknown-objects", 0, TrialSettings()).standby is None
    assert not cell_options_for("unknown-objects", 0, TrialSettings(standby=False)).standby
    rods = PileConfig(pile_type="piston_rods", n_parts=2)
    assert build_cell(CellOptions(pile=rods)).supervisor._logic.standby_q is None
    assert build_cell(CellOptions(pile=rods, mode="unknown")).supervisor._logic.standby_q \
        is not None
    assert build_cell(CellOptions(pile=rods, mode="unknown", standby=False)) \
        .supervisor._logic.standby_q is None


def test_one_pick_through_the_cli(tmp_path):
    """Unknown mode, a small mixed pile: one part picked by friction and dropped into the
    drop bin, with the recording, the summary and the plots written."""
    out = tmp_path / "run"
    rc = main(["--mode", "unknown", "--pile", "mix", "--parts", "4", "--cycles", "1",
               "--seed", "3", "--out", str(out), "--max-time", "15"])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    cycles, totals = summary["cycles"], summary["totals"]
    assert cycles and {"success", "retries", "cycle_s", "dead_time_s"} <= set(cycles[0])
    assert totals["picks"] == 1 and totals["end"] == "cycles_done"
    assert totals["calibrations_refused"] == 0  # (unknown mode: no estimator)
    assert summary["environment"]["cpu"] and summary["environment"]["packages"]["drake"]
    picked = cycles[-1]["part"]
    acct = totals["parts_accounted"]
    assert acct["total"] == 4 and not acct["lost"]
    assert picked in acct["drop_bin"]
    assert len(acct["bin"]) + len(acct["drop_bin"]) + len(acct["gripper"]) == 4
    # the robot waited only while vision worked (the first images of the run)
    c = cycles[-1]
    vision_s = sum(p["t_end"] - p["t_start"] for p in c["phases"] if p["resource"] == "vision")
    assert c["dead_time_s"] <= vision_s + 0.01
    html = (out / "recording.html").read_text()
    assert "meshcat" in html.lower() and len(html) > 100_000
    for name in ("timeline.png", "jkl.png", "convergence.png", "placement.png"):
        assert (out / name).stat().st_size > 1000


@pytest.mark.slow
def test_full_known_cycle_places_the_rod_in_the_feeder(tmp_path):
    out = tmp_path / "known"
    rc = main(["--mode", "known", "--pile", "rods", "--parts", "4", "--cycles", "1",
               "--seed", "0", "--out", str(out), "--max-time", "40", "--no-recording"])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    ok = [c for c in summary["cycles"] if c["success"]]
    assert ok, summary["cycles"]
    c = ok[0]
    assert c["destination"] == "feeder"
    assert c["placement_error_mm"] < 3.0 and c["placement_angle_error_deg"] < 3.0
    assert c["angle_error_deg"] < 3.0


@pytest.mark.slow
def test_every_rod_that_reaches_the_feeder_within_its_lead_ins_is_seated(tmp_path):
    """Known mode, 4 rods, seed 1, 3 picks: every rod that hangs within the feeder's
    lead-ins at the top of the place descent (x-y within 2 mm, yaw within 2 deg: ground
    truth, logged as ``preplace_offset_mm`` / ``preplace_yaw_error_deg``) is seated within
    the placement tolerance.  At feeder modulus 5e7 Pa such rods (estimates within 1 deg)
    were rejected as ``misplaced``: released 3-6 mm above the seat they rebounded off its
    pads.  Rods that arrive farther off (a yaw estimate several degrees off, or the rod
    turned in the jaws in the transfer) cannot be seated by the feeder and are rejected."""
    out = tmp_path / "known3"
    rc = main(["--mode", "known", "--pile", "rods", "--parts", "4", "--cycles", "3",
               "--seed", "1", "--out", str(out), "--max-time", "40", "--no-recording"])
    assert rc == 0
    cycles = json.loads((out / "summary.json").read_text())["cycles"]
    within = [c for c in cycles if c["destination"] == "feeder"
              and c["preplace_offset_mm"] is not None and c["placement_error_mm"] is not None
              and c["preplace_offset_mm"] < 2.0 and c["preplace_yaw_error_deg"] < 2.0]
    assert within, cycles
    for c in within:
        assert c["success"], c
        assert c["placement_error_mm"] < 3.0 and c["placement_angle_error_deg"] < 3.0


def test_max_lever_reaches_the_outer_planner_only():
    """--max-lever MM (CellOptions.max_lever [m]) sets the unknown mode's outer planner;
    the known mode's inner planner and its rearrangement planner never check it."""
    from diagrams.cell import make_parser
    from diagrams.cell_run import options_from_args
    from diagrams.outer_grasp import MAX_LEVER

    assert options_from_args(make_parser().parse_args([])).max_lever == MAX_LEVER
    assert options_from_args(make_parser().parse_args(["--max-lever", "25"])).max_lever \
        == pytest.approx(0.025)
    assert options_from_args(make_parser().parse_args(["--max-lever", "0"])).max_lever is None
    rods = PileConfig(pile_type="piston_rods", n_parts=2)
    unknown = build_cell(CellOptions(pile=rods, mode="unknown", max_lever=0.03))
    assert unknown.planner._params.max_lever == pytest.approx(0.03)
    known = build_cell(CellOptions(pile=rods))
    assert known.planner._params.max_lever is None
    rearrange = known.diagram.GetSubsystemByName("rearrange_planner")
    assert rearrange._params.max_lever is None
    assert rearrange._params.thin_wall_width is None  # (known mode as in session 13)
    assert unknown.planner._params.thin_wall_width == pytest.approx(0.016)


def _jaw_moduli(cell) -> list[float]:
    inspector = cell.diagram.GetSubsystemByName("scene_graph").model_inspector()
    return [inspector.GetProximityProperties(g).GetProperty("hydroelastic",
                                                            "hydroelastic_modulus")
            for joint in cell.robot.jaw_joints
            for g in cell.plant.GetCollisionGeometriesForBody(joint.child_body())]


def test_jaw_pads_are_softer_in_known_mode_and_can_be_set():
    """CellOptions.jaw_pad_modulus: None gives 3 MPa pads in known mode (the bores' inner
    grasps) and the gripper model's 10 MPa in unknown mode; a value sets both jaws; the CLI
    takes it in MPa; a bad value names the option."""
    from diagrams.cell import make_parser
    from diagrams.cell_run import options_from_args
    from diagrams.station import KNOWN_MODE_PAD_MODULUS
    from models.gripper.generate import JAW_HYDROELASTIC_MODULUS

    rods = PileConfig(pile_type="piston_rods", n_parts=2)
    assert _jaw_moduli(build_cell(CellOptions(pile=rods))) == [KNOWN_MODE_PAD_MODULUS] * 2
    assert _jaw_moduli(build_cell(CellOptions(pile=rods, mode="unknown"))) \
        == [JAW_HYDROELASTIC_MODULUS] * 2
    assert _jaw_moduli(build_cell(CellOptions(pile=rods, mode="unknown",
                                              jaw_pad_modulus=5.0e6))) == [5.0e6] * 2
    args = make_parser().parse_args(["--pad-modulus", "7.5"])
    assert options_from_args(args).jaw_pad_modulus == pytest.approx(7.5e6)
    for bad in (0.0, -1.0, float("inf"), "soft"):
        with pytest.raises(CellOptionsError, match="jaw_pad_modulus"):
            build_cell(CellOptions(pile=rods, jaw_pad_modulus=bad))
    with pytest.raises(SystemExit):
        make_parser().parse_args(["--pad-modulus", "0"])


def _bin_moduli(cell) -> list:
    """The hydroelastic modulus of each of the pick bin's collision slabs (None: rigid)."""
    plant = cell.plant
    inspector = cell.diagram.GetSubsystemByName("scene_graph").model_inspector()
    (b,) = plant.GetBodyIndices(plant.GetModelInstanceByName("bin"))
    out = []
    for g in plant.GetCollisionGeometriesForBody(plant.get_body(b)):
        props = inspector.GetProximityProperties(g)
        out.append(props.GetProperty("hydroelastic", "hydroelastic_modulus")
                   if props.HasProperty("hydroelastic", "hydroelastic_modulus") else None)
    return out


def test_the_bins_are_compliant_unless_set_rigid():
    """CellOptions.compliant_bins: the bins' slabs are compliant (3 MPa) in either mode by
    default; False leaves them rigid (the rods then rest on one point per ring segment,
    tests/diagrams/test_part_spin.py; results/session24/README.md for its cost)."""
    rods = PileConfig(pile_type="piston_rods", n_parts=2)
    assert _bin_moduli(build_cell(CellOptions(pile=rods))) == [3.0e6] * 5
    assert _bin_moduli(build_cell(CellOptions(pile=rods, mode="unknown"))) == [3.0e6] * 5
    assert _bin_moduli(build_cell(CellOptions(pile=rods, compliant_bins=False))) == [None] * 5
    from diagrams.cell import make_parser
    from diagrams.cell_run import options_from_args

    assert options_from_args(make_parser().parse_args([])).compliant_bins is True
    assert options_from_args(make_parser().parse_args(["--rigid-bins"])).compliant_bins is False


def test_ring_meshes_are_on_with_compliant_bins_unless_turned_off():
    """CellOptions.ring_meshes (diagrams.ring_contact): None, the default, is on with
    compliant bins and off with rigid ones; ``--no-ring-meshes`` turns it off, and
    ``--ring-meshes`` with rigid bins is refused by name."""
    from diagrams.cell import make_parser
    from diagrams.cell_run import options_from_args

    def options(*argv):
        return options_from_args(make_parser().parse_args(list(argv)))

    assert options().ring_meshes is None and options().uses_ring_meshes is True
    assert options("--rigid-bins").uses_ring_meshes is False
    assert options("--no-ring-meshes").uses_ring_meshes is False
    assert options("--ring-meshes").uses_ring_meshes is True
    with pytest.raises(CellOptionsError, match="ring_meshes needs compliant_bins"):
        options("--ring-meshes", "--rigid-bins")
    with pytest.raises(SystemExit):
        make_parser().parse_args(["--ring-meshes", "--no-ring-meshes"])
    with pytest.raises(CellOptionsError, match="ring_meshes must be None, True or False"):
        CellOptions(ring_meshes=1).validate()


def test_progress_into_a_log_redraws_on_a_new_phase_or_pick_or_after_the_interval():
    from types import SimpleNamespace

    from diagrams.cell import phase_progress

    class Bar:
        n = 0
        redraws = 0

        def set_postfix_str(self, text, refresh=True):
            self.text = text
            self.redraws += bool(refresh)

    def state(successes, phase):
        return SimpleNamespace(successes=successes, phase=SimpleNamespace(value=phase),
                               vision=SimpleNamespace(value="idle"))

    clock = {"now": 0.0}
    log, terminal = Bar(), Bar()
    to_log = phase_progress(log, 30.0, clock=lambda: clock["now"])
    to_terminal = phase_progress(terminal, 0.0, clock=lambda: clock["now"])
    calls = [(0, "approach")] * 50 + [(0, "transfer")] * 50 + [(1, "transfer")] * 160
    for i, (picks, phase) in enumerate(calls):  # 260 calls, 0.2 s of wall time apart
        clock["now"] = 0.2 * i
        for progress in (to_log, to_terminal):
            progress(0.1 * i, state(picks, phase))
    assert terminal.redraws == 260
    # the first call (0 s), the phase change (10 s), the pick (20 s), then nothing new
    # until 30 s of wall time have passed (50 s); the last call is at 51.8 s
    assert log.redraws == 4
    assert log.n == 1 and log.text.startswith("t= 25.9s transfer/idle")
