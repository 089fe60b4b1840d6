"""Which part the gripper holds (ground truth for the log and the drop-bin check): the part
that rose with G during the depart, not the part whose origin is nearest G."""

from __future__ import annotations

import numpy as np

from systems.supervisor.truth import (
    CARRIED_FRACTION,
    HELD_RISE_FRACTION,
    HELD_RISE_MAX,
    carried_parts,
    held_part,
)


def test_the_part_lifted_with_the_gripper_is_held_even_if_another_origin_is_nearer():
    # G closes on the small end of rod A (origin 0.12 m away, at its big bore); rod B's
    # bore lies 0.05 m from G.  G rises 0.12 m; A rises with it, B stays.
    p_G = np.array([0.40, 0.00, 0.05])
    before = {"A": p_G + [0.12, 0.0, -0.01], "B": p_G + [0.0, 0.05, -0.02]}
    dp = np.array([0.0, 0.0, 0.12])
    after = {"A": before["A"] + dp + [0.0, 0.0, -0.004], "B": before["B"].copy()}
    nearest = min(before, key=lambda k: np.linalg.norm(before[k] - p_G))
    assert nearest == "B"
    assert held_part(before, after, dp) == "A"


def test_a_part_dragged_a_little_is_not_held():
    before = {"A": np.zeros(3)}
    dp = np.array([0.0, 0.0, 0.12])
    after = {"A": np.array([0.0, 0.0, 0.9 * HELD_RISE_FRACTION * 0.12])}
    assert held_part(before, after, dp) == ""


def test_no_gripper_motion_identifies_nothing():
    before = {"A": np.zeros(3)}
    assert held_part(before, {"A": np.ones(3)}, np.zeros(3)) == ""


def test_a_neighbour_flung_up_further_than_the_gripper_is_not_held():
    """The depart flings rod B 0.19 m up while G rises 0.12 m with rod A hanging 5 mm
    lower in the jaws: A is held (B falls back into the bin later)."""
    before = {"A": np.array([0.40, 0.0, 0.03]), "B": np.array([0.45, 0.03, 0.03])}
    dp = np.array([0.0, 0.0, 0.12])
    after = {"A": before["A"] + dp - [0.0, 0.0, 0.005], "B": before["B"] + [0.02, 0.0, 0.19]}
    assert 0.19 / 0.12 > HELD_RISE_MAX
    assert held_part(before, after, dp) == "A"


def test_a_second_part_carried_through_the_transfer_is_listed_after_the_held_one():
    """Over the drop bin, 0.85 m from the depart's end: rod A in the jaws moved with G, rod
    B hooked on it trails 40 mm behind, rod C was dragged 0.2 m and fell off, rod D stayed
    in the bin."""
    dp = np.array([-0.33, -0.42, 0.05])
    before = {k: np.array([0.40, 0.0, 0.15]) for k in "ABCD"}
    unit = dp / np.linalg.norm(dp)
    after = {"A": before["A"] + dp, "B": before["B"] + dp - 0.04 * unit,
             "C": before["C"] + 0.2 * unit, "D": before["D"] + [0.0, 0.0, -0.002]}
    assert 0.2 / np.linalg.norm(dp) < CARRIED_FRACTION
    assert carried_parts(before, after, dp) == ["A", "B"]
    assert held_part(before, after, dp) == "A"
    assert carried_parts(before, after, np.zeros(3)) == []
