"""A rearrangement on a real cell: bin-picking seed 43's six rods show no valid inner grasp
in the first images (session 11: 3 bores too shallow, 1 open hole, 2 palm collisions), so
without rearrangements the trial ends no_valid_pose with every rod in the bin.  With them
an outer grasp lifts a rod and releases it over the bin's centre (held by friction, not
welded), and a rod is then seated in the feeder.  (~30 s of CPU.)"""

import pytest

from diagrams.campaign_stats import aggregate, seated_in_feeder
from diagrams.campaign_trial import TrialSettings, cell_options_for, run_trial
from diagrams.station import build_cell


def test_without_rearrangements_seed_43_ends_with_no_valid_pose():
    t = run_trial("bin-picking", 43, TrialSettings(rearrangements=0))
    assert t["status"] == "ok" and t["end"] == "no_valid_pose"
    assert t["attempts"] == 0 and t["rearrangements"] == []
    assert len(t["accounting"]["bin"]) == 6


def test_a_rearrangement_lets_seed_43_seat_a_rod():
    options = cell_options_for("bin-picking", 43, TrialSettings(rearrangements=2))
    cell = build_cell(options)  # the second planner is in the diagram, wired
    assert cell.diagram.HasSubsystemNamed("rearrange_planner")
    ctx = cell.diagram.CreateDefaultContext()
    assert cell.supervisor.rearrange_plan_port.HasValue(cell.supervisor.GetMyContextFromRoot(ctx))
    t = run_trial("bin-picking", 43, TrialSettings(rearrangements=2))
    assert t["status"] == "ok" and t["end"] == "cycles_done", t["error"]
    assert 1 <= len(t["rearrangements"]) <= 2
    assert seated_in_feeder(t)
    acc = t["accounting"]
    # the other five in the bin, or set aside after a misplaced attempt (with the known
    # mode's 3 MPa pads the first pick after the rearrangement is misplaced, then retried)
    assert len(acc["feeder"]) == 1 and len(acc["bin"]) + len(acc["rejected"]) == 5
    assert not acc["lost"] and acc["total"] == 6
    assert len(acc["rejected"]) <= t["failure"].count("misplaced")
    # a rearrangement is not a grasp attempt: the attempts are the picks
    assert t["attempts"] == len(t["success"]) == len(t["failure"])
    report = aggregate([t], "bin-picking")
    assert report["rearrangements"]["total"] == len(t["rearrangements"])
    assert report["all_seated"]


def test_the_default_rearrangements_are_four():
    """CellOptions and the scenario default agree (seed 81 below needs two)."""
    from diagrams.scenario import load_scenario
    from diagrams.station import CellOptions

    assert CellOptions().rearrangements == 4
    assert load_scenario("default").rearrangements == 4


@pytest.mark.slow
def test_seed_81_needs_a_second_rearrangement():
    """Held-out seed 81 (session 12): no valid inner grasp in the pile, and the first
    rearrangement's outer grasp closes on nothing.  With 1 allowed the trial ends
    no_valid_pose with every rod in the bin; with the default a second rearrangement moves a
    rod and the next pick seats one (~1 min of CPU).  With the 10 MPa pads before session 19
    it took three rearrangements, a collision and two entangled attempts, and a rod was
    knocked out of the bin.  Since the ring meshes (session 26) the second and a third
    rearrangement each lift a rod before the pick (sessions 19-25: the second alone)."""
    one = run_trial("bin-picking", 81, TrialSettings(rearrangements=1))
    assert one["status"] == "ok" and one["end"] == "no_valid_pose", one["error"]
    assert [r["failure"] for r in one["rearrangements"]] == ["empty_grasp"]
    assert one["attempts"] == 0 and len(one["accounting"]["bin"]) == 6

    t = run_trial("bin-picking", 81, TrialSettings())
    assert t["status"] == "ok" and t["end"] == "cycles_done", t["error"]
    moves = t["rearrangements"]
    assert 2 <= len(moves) <= 4  # the default allows 4
    assert moves[0]["failure"] == "empty_grasp"
    assert all(r["failure"] == "" and r["part"] for r in moves[1:])  # each later one lifted a rod
    assert seated_in_feeder(t)
    acc = t["accounting"]
    assert acc["total"] == 6 and len(acc["feeder"]) == 1
    assert len(acc["bin"]) + len(acc["rejected"]) + len(acc["lost"]) == 5
    assert not acc["gripper"]
    assert all(len(p["where"]) == 3 for p in acc["lost"])
